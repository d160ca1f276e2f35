#include "salsa/rl/episode_record.hpp"

#include <algorithm>
#include <cmath>

#include "salsa/rl/reward_terms.hpp"

namespace salsa {

double RewardTotals::total() const {
  // Summed left to right from the first term, as a hand-written a + b + ... would.
  const auto& terms = reward_terms();
  double sum = this->*terms[0].total;
  for (std::size_t k = 1; k < terms.size(); ++k) sum += this->*terms[k].total;
  return sum;
}

RewardTotals& RewardTotals::operator+=(const RewardTotals& o) {
  for (const RewardTerm& term : reward_terms()) this->*term.total += o.*term.total;
  return *this;
}

RewardTotals& RewardTotals::operator/=(double n) {
  for (const RewardTerm& term : reward_terms()) this->*term.total /= n;
  return *this;
}

void InteractionTracker::observe(const Body& a, const Body& b, bool both_walking) {
  if (both_walking) min_distance_m = std::min(min_distance_m, std::hypot(a.x - b.x, a.y - b.y));
  if (!passed && a.y > b.y) {
    passed = true;
    lateral_distance_at_pass_m = std::abs(a.x - b.x);
    lateral_difference_at_pass_m = a.x - b.x;
  }
}

void accumulate_cei_step(const CeiState& state, const PedestrianInput& u, double dt_s, CeiMetrics& m) {
  m.max_norm_risk = std::max(m.max_norm_risk, state.risk_before.risk / m.threshold);
  m.steer_input += std::abs(u.u_omega) * dt_s;
  m.sidestep_input += std::abs(u.u_lat) * dt_s;
  m.replans = state.replans;
  m.solver_failures = state.solver_failures;
  m.switches = state.switches;
}

}  // namespace salsa
