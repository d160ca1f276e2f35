// Perception, belief and collision probability of the CEI pedestrian (MODEL 3.1-3.3).
#pragma once

#include <random>
#include <vector>

#include "salsa/agents/cei_params.hpp"
#include "salsa/world/body.hpp"

namespace salsa {

// The CEI agent's filtered observation of the other agent (MODEL 3.1).
struct Observation {
  double x = 0.0;        // [m] observed position = true position
  double y = 0.0;        // [m]
  double v_lon = 0.0;    // [m/s] filtered body-frame longitudinal velocity, >= 0
  double v_lat = 0.0;    // [m/s] filtered body-frame lateral velocity
  double heading = 0.0;  // [rad] filtered heading
};

// One belief point: a three-component Gaussian mixture over the other's x at t_k.
// Component 0 passes on my left, 1 on my right, 2 keeps its heading (MODEL 3.2).
struct BeliefPoint {
  double mu[3] = {0.0, 0.0, 0.0};      // [m] component means
  double sigma[3] = {1.0, 1.0, 1.0};   // [m] component sds; may be negative (MODEL 3.2)
  double weight[3] = {0.0, 0.0, 0.0};  // [-] component weights
  double y = 0.0;                      // [m] predicted y of the other
};

// Initial observation: own initial velocities and minus own heading (MODEL 3.1).
Observation initial_observation(double own_v_lon, double own_v_lat, double own_heading);

// One filter update of the observation from the other's true body (MODEL 3.1);
// the noise is drawn lon, lat, heading in that order when params enable it.
void update_perception(const CeiParams& params, double dt_s, const Body& other, Observation& observed,
                       std::mt19937_64& rng);

// Rebuilds all belief points from the ego position and the observation (MODEL 3.2).
void update_belief(const CeiParams& params, double width_m, double ego_x, double ego_y,
                   const Observation& observed, std::vector<BeliefPoint>& belief);

// Collision probability of a plan point against a belief point (MODEL 3.3).
double collision_probability(const BeliefPoint& b, double px, double py, double c);

// The same with its gradient d/dpx, d/dpy.
double collision_probability_grad(const BeliefPoint& b, double px, double py, double c, double* d_px,
                                  double* d_py);

// The same with its gradient (d/dpx, d/dpy) and Hessian (d2/dpx2, d2/dpx dpy, d2/dpy2).
double collision_probability_hessian(const BeliefPoint& b, double px, double py, double c, double grad[2],
                                     double hess[3]);

}  // namespace salsa
