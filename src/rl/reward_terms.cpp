// The reward-term table of MODEL 6: one line per term.
#include "salsa/rl/reward_terms.hpp"

#include <stdexcept>

namespace salsa {

namespace {

using W = RewardWeights;
using T = RewardTotals;

// clang-format off
constexpr std::array<RewardTerm, kRewardTermCount> kTerms = {{
    // name             weight                 total                terminal  RewardWeights field
    {"progress",        &W::progress_per_m,    &T::progress,        false,    "progress_per_m"},
    {"speed",           &W::speed_deviation,   &T::speed,           false,    "speed_deviation"},
    {"heading",         &W::heading_deviation, &T::heading,         false,    "heading_deviation"},
    {"input",           &W::input_magnitude,   &T::input,           false,    "input_magnitude"},
    {"input_change",    &W::input_change,      &T::input_change,    false,    "input_change"},
    {"collision",       &W::collision,         &T::collision,       true,     "collision"},
    {"out_of_bounds",   &W::out_of_bounds,     &T::out_of_bounds,   true,     "out_of_bounds"},
    {"finish",          &W::finish,            &T::finish,          true,     "finish"},
    {"timeout",         &W::timeout,           &T::timeout,         true,     "timeout"},
    {"perceived_risk",  &W::perceived_risk,    &T::perceived_risk,  false,    "perceived_risk"},
}};
// clang-format on

}  // namespace

const std::array<RewardTerm, kRewardTermCount>& reward_terms() { return kTerms; }

const RewardTerm* find_reward_term(std::string_view name) {
  for (const RewardTerm& t : kTerms)
    if (t.name == name) return &t;
  return nullptr;
}

const RewardTerm& reward_term(std::string_view name) {
  const RewardTerm* t = find_reward_term(name);
  if (t == nullptr)
    throw std::invalid_argument("'" + std::string(name) +
                                "' is not a reward term; valid: " + reward_term_list());
  return *t;
}

std::string reward_term_list() {
  std::string s;
  for (const RewardTerm& t : kTerms) {
    if (!s.empty()) s += ", ";
    s += t.name;
  }
  return s;
}

}  // namespace salsa
