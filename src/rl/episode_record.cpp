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

double CeiMetrics::mean_norm_risk_until_pass() const {
  return steps_until_pass > 0 ? norm_risk_sum_until_pass / steps_until_pass : kNotApplicable;
}

void accumulate_cei_step(const CeiState& state, const PedestrianInput& u, double dt_s, double t_s,
                         bool passed, CeiMetrics& m) {
  const double before = state.risk_before.risk / m.threshold;
  m.max_norm_risk = std::max(m.max_norm_risk, before);
  if (t_s >= kRiskFloorWindow_s - 1e-9)
    m.max_norm_risk_after_1s =
        std::isnan(m.max_norm_risk_after_1s) ? before : std::max(m.max_norm_risk_after_1s, before);
  if (!passed) {
    m.norm_risk_sum_until_pass += before;
    m.steps_until_pass += 1;
  }
  const double recorded = (state.replanned ? state.risk_after.risk : state.risk_before.risk) / m.threshold;
  m.max_norm_risk_recorded = std::max(m.max_norm_risk_recorded, recorded);
  m.steer_input += std::abs(u.u_omega) * dt_s;
  m.sidestep_input += std::abs(u.u_lat) * dt_s;
  m.replans = state.replans;
  m.solver_failures = state.solver_failures;
  m.switches = state.switches;
}

}  // namespace salsa
