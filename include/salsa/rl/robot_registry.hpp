// The one place robots are chosen by name (`salsa evaluate --robot NAME`).
#pragma once

#include <string>
#include <vector>

#include "salsa/rl/robot_episodes.hpp"

namespace salsa {

// What a robot may need to be built.
struct RobotOptions {
  std::string policy_path;  // checkpoint of a policy-driven robot; "" for others
};

// The names make_robot_driver accepts.
std::vector<std::string> robot_names();

// The robot called `name`; throws std::invalid_argument listing the valid
// names, or naming the missing/unreadable policy file.
RobotDriver make_robot_driver(const std::string& name, const RobotOptions& options);

}  // namespace salsa
