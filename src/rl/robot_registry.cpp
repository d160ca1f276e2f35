#include "salsa/rl/robot_registry.hpp"

#include <stdexcept>

namespace salsa {

std::vector<std::string> robot_names() { return {"social-forces"}; }

RobotDriver make_robot_driver(const std::string& name, const RobotOptions& options) {
  (void)options;
  if (name == "social-forces") {
    RobotDriver d;
    d.name = name;
    d.kind = RobotKind::social_forces;
    return d;
  }
  std::string valid;
  for (const auto& n : robot_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown robot '" + name + "'; valid: " + valid);
}

}  // namespace salsa
