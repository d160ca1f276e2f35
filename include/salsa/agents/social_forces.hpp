// The social forces robot after Helbing & Molnar 1995 (MODEL 5.2).
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "salsa/world/body.hpp"
#include "salsa/world/sidewalk.hpp"

namespace salsa {

// Every number of the social forces robot; defaults are MODEL 5.2. No noise,
// no view-angle weighting, no attraction (as in the paper). The last two
// fields are numerical guards, not part of the model (docs/robots.md).
struct SocialForcesParams {
  double desired_speed_mps = 1.3;     // [m/s] v0, desired speed (MODEL 5.2)
  double relaxation_time_s = 0.5;     // [s] tau, relaxation time of the driving term (MODEL 5.2)
  double speed_cap_factor = 1.3;      // [-] |w| is capped at this * v0 (MODEL 5.2)
  double ped_strength_m2ps2 = 2.1;    // [m^2/s^2] V0, pedestrian potential at b = 0 (MODEL 5.2)
  double ped_range_m = 0.3;           // [m] sigma, decay length of the pedestrian potential (MODEL 5.2)
  double ped_step_s = 2.0;            // [s] Dt, look-ahead of the pedestrian's elliptic potential (MODEL 5.2)
  double wall_strength_m2ps2 = 10.0;  // [m^2/s^2] U0, wall potential at the edge (MODEL 5.2)
  double wall_range_m = 0.2;          // [m] R, decay length of the wall potential (MODEL 5.2)
  double desired_dir_x = 0.0;         // [-] desired direction e, x part; normalised before use (MODEL 5.2)
  double desired_dir_y = -1.0;        // [-] desired direction e, y part; (0, -1): towards -y (MODEL 5.2)
  double guard_m =
      1e-9;  // [m] |r|, |r - v_p Dt e_p|, b or |r_B| at or below this count as 0 (guard, not MODEL)
  double standing_speed_mps =
      1e-9;  // [m/s] pedestrian speed below which e_p is its heading (guard, not MODEL)

  // Ceres-style validation: false and a message naming field, value and rule.
  bool is_valid(std::string* error) const;
};

// Per-episode state: a point mass and its velocity w (MODEL 5.2). The default
// velocity is the start velocity of the default parameters, v0 towards -y.
struct SocialForcesState {
  double x = 0.0;    // [m] lateral world position
  double y = 0.0;    // [m] longitudinal world position
  double wx = 0.0;   // [m/s] world velocity, x part
  double wy = -1.3;  // [m/s] world velocity, y part
};

// How the pedestrian walks as the repulsion sees it: speed v_p and unit direction e_p.
struct PedestrianWalk {
  double speed_mps = 0.0;                                 // [m/s] v_p = |world velocity|
  Eigen::Vector2d direction = Eigen::Vector2d(0.0, 1.0);  // [-] e_p, unit vector
};

// The parts of dw/dt, each in [m/s^2]; total = driving + pedestrian + walls.
struct SocialForces {
  Eigen::Vector2d driving = Eigen::Vector2d::Zero();     // (v0 e - w)/tau
  Eigen::Vector2d pedestrian = Eigen::Vector2d::Zero();  // -grad_r V(b); zero without a pedestrian
  Eigen::Vector2d walls = Eigen::Vector2d::Zero();       // -grad U(|r_B|) summed over both edges
  Eigen::Vector2d total = Eigen::Vector2d::Zero();       // dw/dt
};

// The robot's start state: (0, L) with velocity v0 e (MODEL 1, 5.2).
SocialForcesState start_social_forces(const SocialForcesParams& params, const SidewalkParams& world);

// The desired direction e as a unit vector.
Eigen::Vector2d desired_direction(const SocialForcesParams& params);

// World velocity of a body from its body-frame (v_lon, v_lat) and heading, as
// speed and direction; a body slower than standing_speed_mps gets its heading.
PedestrianWalk walking_of(const Body& pedestrian, const SocialForcesParams& params);

// Semi-minor axis b of the pedestrian's ellipse through r (r = robot - pedestrian):
// 2b = sqrt((|r| + |r - v_p Dt e_p|)^2 - (v_p Dt)^2) [m].
double ellipse_semi_minor_m(const SocialForcesParams& params, const Eigen::Vector2d& r,
                            const PedestrianWalk& walk);

// Pedestrian potential V(b) = V0 exp(-b/sigma) [m^2/s^2] at r = robot - pedestrian.
double pedestrian_potential(const SocialForcesParams& params, const Eigen::Vector2d& r,
                            const PedestrianWalk& walk);

// Pedestrian repulsion -grad_r V(b) [m/s^2], analytic; zero where the gradient
// does not exist (r on the segment from 0 to v_p Dt e_p, within guard_m).
Eigen::Vector2d pedestrian_repulsion(const SocialForcesParams& params, const Eigen::Vector2d& r,
                                     const PedestrianWalk& walk);

// Wall potential U0 exp(-|r_B|/R) summed over the edges x = +-half_width_m [m^2/s^2].
double wall_potential(const SocialForcesParams& params, double x, double half_width_m);

// Wall repulsion -grad U(|r_B|) summed over both edges [m/s^2]; on an edge it points inwards.
Eigen::Vector2d wall_repulsion(const SocialForcesParams& params, double x, double half_width_m);

// All terms of dw/dt for the robot state; no pedestrian (curriculum `none`): std::nullopt.
SocialForces social_forces(const SocialForcesParams& params, const SocialForcesState& state,
                           const std::optional<Body>& pedestrian, double half_width_m);

// dw/dt = (v0 e - w)/tau + f_ped + f_walls [m/s^2] (MODEL 5.2).
Eigen::Vector2d social_forces_acceleration(const SocialForcesParams& params, const SocialForcesState& state,
                                           const std::optional<Body>& pedestrian, double half_width_m);

// One semi-implicit Euler step: w' = w + dt dw/dt, |w'| capped at cap * v0,
// then position with the new velocity, x' = x + dt w'.
SocialForcesState step_social_forces(const SocialForcesParams& params, const SocialForcesState& state,
                                     const std::optional<Body>& pedestrian, double half_width_m, double dt_s);

// The observable body: heading atan2(wy, wx) (the desired direction's heading
// when w = 0), body velocity (|w|, 0), omega 0 (heading is not tracked).
Body body_of(const SocialForcesState& state, const SocialForcesParams& params);

// body_of with the default parameters (desired direction (0, -1) for w = 0).
Body body_of(const SocialForcesState& state);

}  // namespace salsa
