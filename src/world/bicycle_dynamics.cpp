#include "salsa/world/bicycle_dynamics.hpp"

#include <algorithm>
#include <cmath>

#include "salsa/core/validate.hpp"

namespace salsa {

namespace {

constexpr double kHalfPi = 1.5707963267948966;  // [rad] pi/2: tan(delta) must stay finite

// Clips a normalised input component to [-1, 1].
double clip_unit(double u) { return std::clamp(u, -1.0, 1.0); }

}  // namespace

bool BicycleParams::is_valid(std::string* error) const {
  SALSA_OPTION_GT(BicycleParams, wheelbase_m, 0.0);
  SALSA_OPTION_GT(BicycleParams, max_acc_mps2, 0.0);
  SALSA_OPTION_GE(BicycleParams, max_steering_rad, 0.0);
  if (!(max_steering_rad < kHalfPi)) {
    return detail::option_fails(error, "BicycleParams::max_steering_rad", max_steering_rad,
                                "< pi/2 (tan of the steering angle must stay finite)");
  }
  SALSA_OPTION_GE(BicycleParams, initial_speed_mps, 0.0);
  return true;
}

BicycleState start_bicycle(const BicycleParams& params, const SidewalkParams& world) {
  return BicycleState{0.0, world.length_m, params.initial_speed_mps, -kHalfPi};
}

double slip_angle_rad(const BicycleParams& params, const BicycleInput& input) {
  const double delta = params.max_steering_rad * clip_unit(input.u_delta);
  return std::atan(0.5 * std::tan(delta));
}

BicycleState step_bicycle(const BicycleParams& params, const BicycleState& s, const BicycleInput& input,
                          double dt) {
  const double a = params.max_acc_mps2 * clip_unit(input.u_a);
  const double beta = slip_angle_rad(params, input);
  const double c = std::cos(s.psi + beta);
  const double sn = std::sin(s.psi + beta);
  const double travel = s.v * dt + 0.5 * a * dt * dt;  // [m] along psi + beta (MODEL 5.1)
  BicycleState next;
  next.x = s.x + travel * c;
  next.y = s.y + travel * sn;
  next.psi = s.psi + (s.v / (0.5 * params.wheelbase_m)) * std::sin(beta) * dt;
  next.v = std::max(0.0, s.v + a * dt);
  return next;
}

Body body_of(const BicycleState& s, const BicycleInput& last_input, const BicycleParams& params) {
  const double beta = slip_angle_rad(params, last_input);
  Body b;
  b.x = s.x;
  b.y = s.y;
  b.heading = s.psi;
  b.v_lon = s.v * std::cos(beta);
  b.v_lat = s.v * std::sin(beta);
  b.omega = (s.v / (0.5 * params.wheelbase_m)) * std::sin(beta);
  return b;
}

}  // namespace salsa
