// Reward-term scaling for ablations (`--reward-scale TERM=FACTOR,...`): every
// trainer multiplies the MODEL 6 reward weights (RewardWeights) by the factors
// before training. Term names are those of episodes.csv's reward_* columns.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "salsa/rl/robot_env.hpp"

namespace salsa {

// (term, factor) pairs in the order given.
using RewardScale = std::vector<std::pair<std::string, double>>;

// The valid term names, those of reward_terms() in table order: progress, speed,
// heading, input, input_change, collision, out_of_bounds, finish, timeout, perceived_risk.
const std::vector<std::string>& reward_term_names();

// Parses "collision=2,perceived_risk=0" ("" gives none); throws std::invalid_argument
// naming the bad item and listing the valid terms (an unknown or repeated term, a
// factor that is not a finite number).
RewardScale parse_reward_scale(std::string_view text);

// The weights with each named term multiplied by its factor.
RewardWeights scale_reward_weights(RewardWeights weights, const RewardScale& scale);

}  // namespace salsa
