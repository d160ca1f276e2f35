#include "salsa/agents/social_forces.hpp"

#include <algorithm>
#include <cmath>

#include "salsa/core/validate.hpp"

namespace salsa {

namespace {

// Distances of r to the foci 0 and s of the pedestrian's ellipse, and b.
struct Ellipse {
  double a = 0.0;                                      // [m] |r|
  double c = 0.0;                                      // [m] |r - s|
  Eigen::Vector2d unit_sum = Eigen::Vector2d::Zero();  // [-] r/a + (r - s)/c; zero at a focus
  double b = 0.0;                                      // [m] semi-minor axis
};

// b of MODEL 5.2 in a cancellation-free form: (a + c)^2 - |s|^2 = a c |r/a + (r - s)/c|^2,
// so b = sqrt(a c) |r/a + (r - s)/c| / 2; at a focus (a or c <= guard) the literal form.
Ellipse ellipse_through(const SocialForcesParams& p, const Eigen::Vector2d& r, const PedestrianWalk& walk) {
  const Eigen::Vector2d s = (p.ped_step_s * walk.speed_mps) * walk.direction;
  const Eigen::Vector2d rs = r - s;
  Ellipse e;
  e.a = r.norm();
  e.c = rs.norm();
  if (e.a <= p.guard_m || e.c <= p.guard_m) {
    const double sum = e.a + e.c;
    const double s_len = s.norm();
    e.b = 0.5 * std::sqrt(std::max(0.0, (sum - s_len) * (sum + s_len)));
    return e;
  }
  e.unit_sum = r / e.a + rs / e.c;
  e.b = 0.5 * std::sqrt(e.a * e.c) * e.unit_sum.norm();
  return e;
}

// Repulsion of one edge at x = edge_x: (U0/R) exp(-|r_B|/R) r_B/|r_B|, r_B = (x - edge_x, 0).
double edge_force_x(const SocialForcesParams& p, double x, double edge_x, double inward) {
  const double rb = x - edge_x;
  const double dist = std::abs(rb);
  const double dir = dist <= p.guard_m ? inward : (rb > 0.0 ? 1.0 : -1.0);
  return (p.wall_strength_m2ps2 / p.wall_range_m) * std::exp(-dist / p.wall_range_m) * dir;
}

}  // namespace

bool SocialForcesParams::is_valid(std::string* error) const {
  SALSA_OPTION_GT(SocialForcesParams, desired_speed_mps, 0.0);
  SALSA_OPTION_GT(SocialForcesParams, relaxation_time_s, 0.0);
  SALSA_OPTION_GE(SocialForcesParams, speed_cap_factor, 1.0);
  SALSA_OPTION_GE(SocialForcesParams, ped_strength_m2ps2, 0.0);
  SALSA_OPTION_GT(SocialForcesParams, ped_range_m, 0.0);
  SALSA_OPTION_GE(SocialForcesParams, ped_step_s, 0.0);
  SALSA_OPTION_GE(SocialForcesParams, wall_strength_m2ps2, 0.0);
  SALSA_OPTION_GT(SocialForcesParams, wall_range_m, 0.0);
  SALSA_OPTION_FINITE(SocialForcesParams, desired_dir_x);
  SALSA_OPTION_FINITE(SocialForcesParams, desired_dir_y);
  if (!(std::hypot(desired_dir_x, desired_dir_y) > 0.0)) {
    return detail::option_fails(error, "SocialForcesParams::desired_dir_x/desired_dir_y", "(0, 0)",
                                "a non-zero direction, e.g. (0, -1)");
  }
  SALSA_OPTION_GT(SocialForcesParams, guard_m, 0.0);
  SALSA_OPTION_GT(SocialForcesParams, standing_speed_mps, 0.0);
  return true;
}

SocialForcesState start_social_forces(const SocialForcesParams& params, const SidewalkParams& world) {
  const Eigen::Vector2d w = params.desired_speed_mps * desired_direction(params);
  return SocialForcesState{0.0, world.length_m, w.x(), w.y()};
}

Eigen::Vector2d desired_direction(const SocialForcesParams& params) {
  return Eigen::Vector2d(params.desired_dir_x, params.desired_dir_y).normalized();
}

PedestrianWalk walking_of(const Body& ped, const SocialForcesParams& params) {
  const double c = std::cos(ped.heading);
  const double s = std::sin(ped.heading);
  const Eigen::Vector2d v(ped.v_lon * c - ped.v_lat * s, ped.v_lon * s + ped.v_lat * c);
  PedestrianWalk walk;
  walk.speed_mps = v.norm();
  walk.direction = walk.speed_mps < params.standing_speed_mps ? Eigen::Vector2d(c, s)
                                                              : Eigen::Vector2d(v / walk.speed_mps);
  return walk;
}

double ellipse_semi_minor_m(const SocialForcesParams& params, const Eigen::Vector2d& r,
                            const PedestrianWalk& walk) {
  return ellipse_through(params, r, walk).b;
}

double pedestrian_potential(const SocialForcesParams& params, const Eigen::Vector2d& r,
                            const PedestrianWalk& walk) {
  const double b = ellipse_semi_minor_m(params, r, walk);
  return params.ped_strength_m2ps2 * std::exp(-b / params.ped_range_m);
}

Eigen::Vector2d pedestrian_repulsion(const SocialForcesParams& params, const Eigen::Vector2d& r,
                                     const PedestrianWalk& walk) {
  // -grad V = (V0/sigma) exp(-b/sigma) grad b,
  // grad b = (a + c)/(4 b) (r/a + (r - s)/c), a = |r|, c = |r - s| (docs/robots.md).
  const Ellipse e = ellipse_through(params, r, walk);
  const double g = params.guard_m;
  if (e.a <= g || e.c <= g || e.b <= g) return Eigen::Vector2d::Zero();  // on the segment [0, s]
  const double v = params.ped_strength_m2ps2 * std::exp(-e.b / params.ped_range_m);
  const double scale = (v / params.ped_range_m) * (e.a + e.c) / (4.0 * e.b);
  return scale * e.unit_sum;
}

double wall_potential(const SocialForcesParams& params, double x, double half_width_m) {
  const double u0 = params.wall_strength_m2ps2;
  const double range = params.wall_range_m;
  return u0 * std::exp(-std::abs(x - half_width_m) / range) +
         u0 * std::exp(-std::abs(x + half_width_m) / range);
}

Eigen::Vector2d wall_repulsion(const SocialForcesParams& params, double x, double half_width_m) {
  // Edges are the lines x = +-W/2; the closest edge point is (edge, y), so r_B has no y part.
  const double fx = edge_force_x(params, x, half_width_m, -1.0) + edge_force_x(params, x, -half_width_m, 1.0);
  return Eigen::Vector2d(fx, 0.0);
}

SocialForces social_forces(const SocialForcesParams& params, const SocialForcesState& state,
                           const std::optional<Body>& pedestrian, double half_width_m) {
  const Eigen::Vector2d w(state.wx, state.wy);
  SocialForces f;
  f.driving = (params.desired_speed_mps * desired_direction(params) - w) / params.relaxation_time_s;
  if (pedestrian.has_value()) {
    const Eigen::Vector2d r(state.x - pedestrian->x, state.y - pedestrian->y);
    f.pedestrian = pedestrian_repulsion(params, r, walking_of(*pedestrian, params));
  }
  f.walls = wall_repulsion(params, state.x, half_width_m);
  f.total = f.driving + f.pedestrian + f.walls;
  return f;
}

Eigen::Vector2d social_forces_acceleration(const SocialForcesParams& params, const SocialForcesState& state,
                                           const std::optional<Body>& pedestrian, double half_width_m) {
  return social_forces(params, state, pedestrian, half_width_m).total;
}

SocialForcesState step_social_forces(const SocialForcesParams& params, const SocialForcesState& state,
                                     const std::optional<Body>& pedestrian, double half_width_m,
                                     double dt_s) {
  const Eigen::Vector2d acc = social_forces_acceleration(params, state, pedestrian, half_width_m);
  Eigen::Vector2d w = Eigen::Vector2d(state.wx, state.wy) + dt_s * acc;
  const double cap = params.speed_cap_factor * params.desired_speed_mps;
  const double speed = w.norm();
  if (speed > cap) w *= cap / speed;
  return SocialForcesState{state.x + dt_s * w.x(), state.y + dt_s * w.y(), w.x(), w.y()};
}

Body body_of(const SocialForcesState& state, const SocialForcesParams& params) {
  Body b;
  b.x = state.x;
  b.y = state.y;
  if (state.wx == 0.0 && state.wy == 0.0) {
    const Eigen::Vector2d e = desired_direction(params);
    b.heading = std::atan2(e.y(), e.x());
  } else {
    b.heading = std::atan2(state.wy, state.wx);
  }
  b.v_lon = std::hypot(state.wx, state.wy);
  b.v_lat = 0.0;
  b.omega = 0.0;
  return b;
}

Body body_of(const SocialForcesState& state) { return body_of(state, SocialForcesParams{}); }

}  // namespace salsa
