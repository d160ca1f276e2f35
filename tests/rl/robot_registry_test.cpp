// The robot registry: the names `salsa evaluate --robot` accepts, what each
// builds, and the errors for unknown names and bad policy files.
#include "salsa/rl/robot_registry.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "salsa/nn/checkpoint.hpp"
#include "salsa/nn/policy.hpp"
#include "test_util.hpp"

using namespace salsa;

namespace {

// A small policy of the robot's shape (13 -> 2).
PolicyOptions small_options(int obs_size = kObservationSize) {
  PolicyOptions o;
  o.obs_size = obs_size;
  o.hidden_sizes = {8, 8};
  return o;
}

// Saves a freshly initialised policy of `options` and returns the path.
std::string save_small_policy(const std::filesystem::path& dir, const PolicyOptions& options,
                              std::uint64_t seed) {
  const Policy policy(options);
  const Eigen::VectorXf params = init_params<float>(policy, seed);
  const std::string path = (dir / ("policy-" + std::to_string(seed) + ".bin")).string();
  save_policy(path, policy, params);
  return path;
}

}  // namespace

TEST_CASE("robot_names lists social-forces and policy, each accepted by make_robot_driver") {
  CHECK(robot_names() == std::vector<std::string>{"social-forces", "policy"});
  const std::string path = save_small_policy(test::fresh_dir("robot_registry/names"), small_options(), 1);
  for (const std::string& name : robot_names()) {
    const RobotDriver d = make_robot_driver(name, {path});
    CHECK(d.name == name);
  }
}

TEST_CASE("social-forces moves by itself: no decision rule, the policy path is ignored") {
  const RobotDriver d = make_robot_driver("social-forces", {});
  CHECK(d.name == "social-forces");
  CHECK(d.kind == RobotKind::social_forces);
  CHECK_FALSE(d.make_policy);
  CHECK(make_robot_driver("social-forces", {"/no/such/file.bin"}).kind == RobotKind::social_forces);
}

TEST_CASE("policy drives the bicycle with the saved policy's mean action") {
  const PolicyOptions options = small_options();
  const std::string path = save_small_policy(test::fresh_dir("robot_registry/mean"), options, 7);
  const RobotDriver d = make_robot_driver("policy", {path});
  CHECK(d.name == "policy");
  CHECK(d.kind == RobotKind::bicycle);
  REQUIRE(d.make_policy);
  const Policy policy(options);
  const Eigen::VectorXf params = init_params<float>(policy, 7);
  PolicyWorkspace<float> ws(policy);
  Eigen::VectorXf action(2);
  // Two decision rules of one driver (one per episode) answer alike and independently.
  RobotPolicy first = d.make_policy(), second = d.make_policy();
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXf obs(kObservationSize);
    for (int i = 0; i < kObservationSize; ++i) obs(i) = 0.1f * static_cast<float>(i - trial) + 0.3f * trial;
    mean_action<float>(policy, params, obs, ws, action);
    const BicycleInput a = first(obs.data());
    INFO("trial " << trial);
    CHECK(a.u_a == doctest::Approx(action(0)).epsilon(1e-6));
    CHECK(a.u_delta == doctest::Approx(action(1)).epsilon(1e-6));
    const BicycleInput b = second(obs.data());
    CHECK(b.u_a == a.u_a);
    CHECK(b.u_delta == a.u_delta);
  }
  // Another seed is another policy: the driver reads the file, not a default.
  const RobotDriver other =
      make_robot_driver("policy", {save_small_policy(test::fresh_dir("robot_registry/mean2"), options, 8)});
  Eigen::VectorXf obs = Eigen::VectorXf::Constant(kObservationSize, 0.5f);
  CHECK(other.make_policy()(obs.data()).u_a != d.make_policy()(obs.data()).u_a);
}

TEST_CASE("an unknown robot name lists the valid ones") {
  CHECK(test::error_of([] { make_robot_driver("cei", {}); }) ==
        "unknown robot 'cei'; valid: social-forces, policy");
  CHECK(test::error_of([] { make_robot_driver("", {}); }).find("unknown robot ''") == 0);
}

TEST_CASE("policy without a usable file is refused, naming the file and the fix") {
  CHECK(test::error_of([] { make_robot_driver("policy", {}); }).find("needs --policy FILE") !=
        std::string::npos);
  const std::filesystem::path dir = test::fresh_dir("robot_registry/bad");
  const std::string missing = (dir / "missing.bin").string();
  CHECK(test::error_of([&] { make_robot_driver("policy", {missing}); }) ==
        "policy file '" + missing + "' does not exist");
  const std::string junk = (dir / "junk.bin").string();
  std::ofstream(junk) << "not a policy";
  const std::string junk_error = test::error_of([&] { make_robot_driver("policy", {junk}); });
  CHECK(junk_error.find("policy file '" + junk + "': ") == 0);
  CHECK(junk_error.size() > ("policy file '" + junk + "': ").size());  // the reader's reason follows
}

TEST_CASE("a policy of another shape is refused with both shapes") {
  const std::filesystem::path dir = test::fresh_dir("robot_registry/shape");
  const std::string wrong_obs = save_small_policy(dir, small_options(5), 1);
  CHECK(test::error_of([&] { make_robot_driver("policy", {wrong_obs}); }) ==
        "policy file '" + wrong_obs + "' maps 5 observations to 2 actions; the robot needs 13 -> 2");
  PolicyOptions three = small_options();
  three.action_size = 3;
  const std::string wrong_actions = save_small_policy(dir, three, 2);
  CHECK(test::error_of([&] {
          make_robot_driver("policy", {wrong_actions});
        }).find("maps 13 observations to 3 actions") != std::string::npos);
}
