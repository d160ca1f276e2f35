#include "salsa/rl/robot_registry.hpp"

#include <filesystem>
#include <memory>
#include <stdexcept>

#include "salsa/nn/checkpoint.hpp"
#include "salsa/nn/policy.hpp"

namespace salsa {

namespace {

// A bicycle driven by the mean action of a saved policy (MODEL 7).
RobotDriver policy_driver(const std::string& path) {
  if (path.empty())
    throw std::invalid_argument("robot 'policy' needs --policy FILE (a checkpoint written by salsa train)");
  if (!std::filesystem::exists(path))
    throw std::invalid_argument("policy file '" + path + "' does not exist");
  if (std::filesystem::is_directory(path))
    throw std::invalid_argument("policy file '" + path +
                                "' is a folder; give the policy.bin a salsa train run wrote into it");
  PolicyCheckpoint<float> ckpt;
  try {
    ckpt = load_policy<float>(path);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("policy file '") + path + "': " + e.what());
  }
  if (ckpt.options.obs_size != kObservationSize || ckpt.options.action_size != 2)
    throw std::invalid_argument("policy file '" + path + "' maps " + std::to_string(ckpt.options.obs_size) +
                                " observations to " + std::to_string(ckpt.options.action_size) +
                                " actions; the robot needs " + std::to_string(kObservationSize) + " -> 2");
  auto policy = std::make_shared<const Policy>(ckpt.options);
  auto params = std::make_shared<const Eigen::VectorXf>(std::move(ckpt.params));
  RobotDriver d;
  d.name = "policy";
  d.kind = RobotKind::bicycle;
  d.make_policy = [policy, params]() -> RobotPolicy {
    auto ws = std::make_shared<PolicyWorkspace<float>>(*policy);
    auto action = std::make_shared<Eigen::VectorXf>(2);
    return [policy, params, ws, action](const float* obs) {
      const Eigen::Map<const Eigen::VectorXf> o(obs, kObservationSize);
      mean_action<float>(*policy, *params, o, *ws, *action);
      return BicycleInput{(*action)(0), (*action)(1)};
    };
  };
  return d;
}

}  // namespace

std::vector<std::string> robot_names() { return {"social-forces", "policy"}; }

RobotDriver make_robot_driver(const std::string& name, const RobotOptions& options) {
  if (name == "social-forces") {
    RobotDriver d;
    d.name = name;
    d.kind = RobotKind::social_forces;
    return d;
  }
  if (name == "policy") return policy_driver(options.policy_path);
  std::string valid;
  for (const auto& n : robot_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown robot '" + name + "'; valid: " + valid);
}

}  // namespace salsa
