// Dynamic bicycle model of the RL robot (MODEL 5.1).
#pragma once

#include <string>

#include "salsa/world/body.hpp"
#include "salsa/world/sidewalk.hpp"

namespace salsa {

// Geometry, input scaling and start speed of the bicycle robot (MODEL 5.1).
// The paper gives no robot parameters; these defaults are ours.
struct BicycleParams {
  double wheelbase_m = 0.5;   // [m] wheelbase l; centre of mass at l/2 (MODEL 5.1)
  double max_acc_mps2 = 2.0;  // [m/s^2] a = this * u_a (MODEL 5.1)
  double max_steering_rad =
      0.78539816339744830962;      // [rad] steering delta = this * u_delta, pi/4; must be < pi/2 (MODEL 5.1)
  double initial_speed_mps = 1.3;  // [m/s] speed v at the episode start (MODEL 5.1)

  // Ceres-style validation: false and a message naming field, value and rule.
  bool is_valid(std::string* error) const;
};

// State of the bicycle robot (MODEL 5.1). The defaults are the start state
// of MODEL 1 except the position (see `start_bicycle`).
struct BicycleState {
  double x = 0.0;                    // [m] lateral world position of the centre of mass
  double y = 0.0;                    // [m] longitudinal world position of the centre of mass
  double v = 1.3;                    // [m/s] speed of the centre of mass, >= 0
  double psi = -1.5707963267948966;  // [rad] world heading of the body axis; -pi/2 drives towards -y
};

// Normalised input (MODEL 5.1). The caller clips to [-1, 1]^2; the step
// clips again, so values outside act as the nearest bound.
struct BicycleInput {
  double u_a = 0.0;  // [-] acceleration / max_acc_mps2, in [-1, 1]
  double u_delta =
      0.0;  // [-] steering angle / max_steering_rad, in [-1, 1]; > 0 steers left (counter-clockwise)
};

// The robot's start state: (0, L), heading -pi/2, initial speed (MODEL 1, 5.1).
BicycleState start_bicycle(const BicycleParams& params, const SidewalkParams& world);

// Slip angle beta = atan(tan(delta)/2) of the centre of mass for an input (clipped to [-1, 1]).
double slip_angle_rad(const BicycleParams& params, const BicycleInput& input);

// One step of length dt_s exactly as MODEL 5.1: position second order along
// psi + beta, heading with the speed at the start of the step, v' = max(0, v + a dt).
BicycleState step_bicycle(const BicycleParams& params, const BicycleState& state, const BicycleInput& input,
                          double dt_s);

// The observable body: heading psi, body-frame velocity of the centre
// (v cos beta, v sin beta), angular velocity (v/(l/2)) sin beta, where beta
// comes from the input applied in the last step (MODEL 5).
Body body_of(const BicycleState& state, const BicycleInput& last_input, const BicycleParams& params);

}  // namespace salsa
