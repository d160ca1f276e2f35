#include "salsa/rl/episode_record.hpp"

#include <algorithm>
#include <cmath>

namespace salsa {

double RewardTotals::total() const {
  return progress + speed + heading + input + input_change + collision + out_of_bounds + finish +
         timeout + perceived_risk;
}

RewardTotals& RewardTotals::operator+=(const RewardTotals& o) {
  progress += o.progress;
  speed += o.speed;
  heading += o.heading;
  input += o.input;
  input_change += o.input_change;
  collision += o.collision;
  out_of_bounds += o.out_of_bounds;
  finish += o.finish;
  timeout += o.timeout;
  perceived_risk += o.perceived_risk;
  return *this;
}

RewardTotals& RewardTotals::operator/=(double n) {
  for (double* v : {&progress, &speed, &heading, &input, &input_change, &collision, &out_of_bounds, &finish,
                    &timeout, &perceived_risk})
    *v /= n;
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

void accumulate_cei_step(const CeiState& state, const PedestrianInput& u, double dt_s,
                         CeiMetrics& m) {
  m.max_norm_risk = std::max(m.max_norm_risk, state.risk_before.risk / m.threshold);
  m.steer_input += std::abs(u.u_omega) * dt_s;
  m.sidestep_input += std::abs(u.u_lat) * dt_s;
  m.replans = state.replans;
  m.solver_failures = state.solver_failures;
  m.switches = state.switches;
}

}  // namespace salsa
