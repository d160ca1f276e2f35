// Pedestrian trunk dynamics after Mombaur et al. 2008 (MODEL 2).
#pragma once

#include <string>

#include "salsa/world/body.hpp"

namespace salsa {

// State of a pedestrian trunk (MODEL 2).
struct PedestrianState {
  double x = 0.0;      // [m] lateral world position
  double y = 0.0;      // [m] longitudinal world position
  double v_lon = 0.0;  // [m/s] body-frame longitudinal velocity
  double v_lat = 0.0;  // [m/s] body-frame lateral velocity (positive to the own left)
  double omega = 0.0;  // [rad/s] angular velocity
  double psi = 0.0;    // [rad] world heading
};

// Normalised input in [-1, 1]^3 (values outside are allowed: the braking
// plan exceeds them, MODEL 3.4).
struct PedestrianInput {
  double u_lon = 0.0;    // [-] longitudinal acceleration / max_lon_acc_mps2
  double u_lat = 0.0;    // [-] lateral acceleration / max_lat_acc_mps2
  double u_omega = 0.0;  // [-] angular acceleration / max_angular_acc_radps2
};

// Input scaling of the trunk model (MODEL 2).
struct PedestrianLimits {
  double max_lon_acc_mps2 = 2.0;                           // [m/s^2] a_lon = this * u_lon
  double max_lat_acc_mps2 = 1.0;                           // [m/s^2] a_lat = this * u_lat
  double max_angular_acc_radps2 = 3.14159265358979323846;  // [rad/s^2] alpha = this * u_omega

  bool is_valid(std::string* error) const;
};

// One second-order step of length h with physical accelerations; the heading
// inside the step is the heading at its start (MODEL 2).
PedestrianState step_pedestrian_physical(const PedestrianState& s, double a_lon_mps2, double a_lat_mps2,
                                         double alpha_radps2, double h_s);

// One step of length h with a normalised input scaled by `limits`.
PedestrianState step_pedestrian(const PedestrianState& s, const PedestrianInput& u,
                                const PedestrianLimits& limits, double h_s);

// The observable body of a pedestrian state.
Body body_of(const PedestrianState& s);

}  // namespace salsa
