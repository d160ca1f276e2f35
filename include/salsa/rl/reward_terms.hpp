// The reward terms of MODEL 6 as one table: each entry names a term and points
// at its weight in RewardWeights and its slot in RewardTotals. The table drives
// the totals, RewardWeights::is_valid, --reward-scale, the reward_* columns of
// episodes.csv (eval/result_files: reward_columns, append_reward_fields) and the
// reward weights' JSON (to_json(RewardWeights), reward_weights_from_json); curve.csv
// and the state files' log rows are to read it the same way (issue 10 item 1).
// Adding a term: a field in RewardWeights and in RewardTotals, one line in the
// table (src/rl/reward_terms.cpp), and its computation in robot_env.cpp.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "salsa/rl/episode_record.hpp"
#include "salsa/rl/robot_env.hpp"

namespace salsa {

// One reward term of MODEL 6.
struct RewardTerm {
  std::string_view name;          // "progress" ...: CSV column reward_<name>, --reward-scale key
  double RewardWeights::*weight;  // its weight in RewardWeights (MODEL 6)
  double RewardTotals::*total;    // its slot in the per-episode totals
  bool terminal;                  // paid once when the episode ends
  std::string_view weight_name;   // the RewardWeights field: config.json key, is_valid message
};

inline constexpr int kRewardTermCount = 10;

// The terms in MODEL 6 order: progress, speed, heading, input, input_change,
// collision, out_of_bounds, finish, timeout, perceived_risk.
const std::array<RewardTerm, kRewardTermCount>& reward_terms();

// The term called `name`, or nullptr.
const RewardTerm* find_reward_term(std::string_view name);

// The term called `name`; throws std::invalid_argument naming it and listing the valid names.
const RewardTerm& reward_term(std::string_view name);

// "progress, speed, heading, ..." (the valid names, for messages and --help).
std::string reward_term_list();

}  // namespace salsa
