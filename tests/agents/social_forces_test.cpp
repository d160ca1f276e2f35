#include "salsa/agents/social_forces.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

using namespace salsa;

namespace {

// A pedestrian body walking with body-frame velocity (v_lon, v_lat) at a heading.
Body walker(double x, double y, double heading, double v_lon, double v_lat = 0.0) {
  Body b;
  b.x = x;
  b.y = y;
  b.heading = heading;
  b.v_lon = v_lon;
  b.v_lat = v_lat;
  return b;
}

// Central finite-difference gradient of the pedestrian potential in r.
Eigen::Vector2d fd_gradient(const SocialForcesParams& p, const Eigen::Vector2d& r, const PedestrianWalk& walk,
                            double h) {
  const Eigen::Vector2d ex(h, 0.0), ey(0.0, h);
  return Eigen::Vector2d(
      (pedestrian_potential(p, r + ex, walk) - pedestrian_potential(p, r - ex, walk)) / (2 * h),
      (pedestrian_potential(p, r + ey, walk) - pedestrian_potential(p, r - ey, walk)) / (2 * h));
}

}  // namespace

TEST_CASE("social forces: analytic repulsion equals -grad V by central differences") {
  const SocialForcesParams p;
  const std::vector<Body> peds = {
      walker(0.0, 0.0, M_PI / 2, 1.3),        // walking towards +y at v*
      walker(0.0, 0.0, 0.3, 1.0, 0.2),        // oblique, with lateral velocity
      walker(0.0, 0.0, -2.0, 0.1),            // slow
      walker(0.0, 0.0, M_PI / 2, 0.0),        // at rest
      walker(0.0, 0.0, -M_PI / 2, 1.3, -0.4)  // towards -y, sliding
  };
  const std::vector<Eigen::Vector2d> rs = {{0.5, 1.0},   {-0.7, 0.3},  {1.2, -0.8}, {0.0, 3.5}, {0.3, 1.3},
                                           {-0.2, -0.5}, {0.05, 2.62}, {0.9, 0.05}, {-1.5, 4.0}};
  int checked = 0;
  for (const Body& ped : peds) {
    const PedestrianWalk walk = walking_of(ped, p);
    for (const Eigen::Vector2d& r : rs) {
      // The stable form of b agrees with the literal 2b = sqrt((|r| + |r - s|)^2 - |s|^2).
      const Eigen::Vector2d s = p.ped_step_s * walk.speed_mps * walk.direction;
      const double sum = r.norm() + (r - s).norm();
      const double literal = 0.5 * std::sqrt(sum * sum - s.squaredNorm());
      CHECK(ellipse_semi_minor_m(p, r, walk) == doctest::Approx(literal).epsilon(1e-12));
      const Eigen::Vector2d f = pedestrian_repulsion(p, r, walk);
      const Eigen::Vector2d g = fd_gradient(p, r, walk, 1e-6);
      INFO("r = (" << r.x() << ", " << r.y() << "), heading " << ped.heading << ", v_lon " << ped.v_lon
                   << ": analytic (" << f.x() << ", " << f.y() << "), fd (" << -g.x() << ", " << -g.y()
                   << ")");
      CHECK((f + g).norm() <= 1e-6 * (1.0 + g.norm()));
      ++checked;
    }
  }
  CHECK(checked == 45);
}

TEST_CASE("social forces: a pedestrian at rest has the circular potential, b = |r|") {
  const SocialForcesParams p;
  const PedestrianWalk rest = walking_of(walker(0.0, 0.0, 0.7, 0.0), p);
  CHECK(rest.speed_mps == 0.0);
  CHECK(rest.direction.x() == doctest::Approx(std::cos(0.7)));  // heading fallback
  CHECK(rest.direction.y() == doctest::Approx(std::sin(0.7)));
  const Eigen::Vector2d r(0.3, -0.4);  // |r| = 0.5
  CHECK(ellipse_semi_minor_m(p, r, rest) == doctest::Approx(0.5).epsilon(1e-14));
  const Eigen::Vector2d f = pedestrian_repulsion(p, r, rest);
  const double mag = 2.1 / 0.3 * std::exp(-0.5 / 0.3);
  CHECK(f.x() == doctest::Approx(mag * 0.6).epsilon(1e-13));
  CHECK(f.y() == doctest::Approx(mag * -0.8).epsilon(1e-13));
  // Point symmetry of the circular potential.
  const Eigen::Vector2d g = pedestrian_repulsion(p, -r, rest);
  CHECK((f + g).norm() < 1e-14);
}

TEST_CASE("social forces: walking_of turns body-frame velocity into world velocity") {
  const SocialForcesParams p;
  const PedestrianWalk up = walking_of(walker(0.0, 0.0, M_PI / 2, 1.3), p);
  CHECK(up.speed_mps == doctest::Approx(1.3));
  CHECK(std::abs(up.direction.x()) < 1e-15);
  CHECK(up.direction.y() == doctest::Approx(1.0));
  // Facing +x and sliding to its own left moves towards +y.
  const PedestrianWalk left = walking_of(walker(0.0, 0.0, 0.0, 0.0, 1.0), p);
  CHECK(left.speed_mps == doctest::Approx(1.0));
  CHECK(std::abs(left.direction.x()) < 1e-15);
  CHECK(left.direction.y() == doctest::Approx(1.0));
  const PedestrianWalk both = walking_of(walker(0.0, 0.0, 0.0, 0.3, -0.4), p);
  CHECK(both.speed_mps == doctest::Approx(0.5));
  CHECK(both.direction.x() == doctest::Approx(0.6));
  CHECK(both.direction.y() == doctest::Approx(-0.8));
}

TEST_CASE("social forces: guards where the gradient of b does not exist") {
  const SocialForcesParams p;
  const PedestrianWalk walk = walking_of(walker(0.0, 0.0, M_PI / 2, 1.3), p);  // s = (0, 2.6)
  // r = 0 (at the pedestrian), r = s (at its look-ahead point), r inside the segment.
  for (const Eigen::Vector2d& r :
       {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.0, 2.6), Eigen::Vector2d(0.0, 1.3)}) {
    const Eigen::Vector2d f = pedestrian_repulsion(p, r, walk);
    CHECK(f.allFinite());
    CHECK(f.norm() == 0.0);
    CHECK(pedestrian_potential(p, r, walk) == doctest::Approx(2.1).epsilon(1e-6));  // b = 0
  }
  // Just beside the middle of the segment b ~ |d| and grad b -> (+-1, 0): f -> +-(V0/sigma, 0).
  const Eigen::Vector2d right = pedestrian_repulsion(p, {1e-6, 1.3}, walk);
  const Eigen::Vector2d left = pedestrian_repulsion(p, {-1e-6, 1.3}, walk);
  CHECK(right.x() == doctest::Approx(2.1 / 0.3).epsilon(1e-4));
  CHECK(left.x() == doctest::Approx(-2.1 / 0.3).epsilon(1e-4));
  CHECK(std::abs(right.y()) < 1e-3);
  // Look-ahead Dt = 0 makes the potential circular whatever the speed.
  SocialForcesParams p0;
  p0.ped_step_s = 0.0;
  CHECK(ellipse_semi_minor_m(p0, {0.3, 0.4}, walk) == doctest::Approx(0.5).epsilon(1e-14));
}

TEST_CASE("social forces: wall force direction and magnitude follow U0 exp(-|r_B|/R)") {
  const SocialForcesParams p;
  const double hw = 1.25;
  const double k = 10.0 / 0.2;                           // U0/R
  const Eigen::Vector2d f = wall_repulsion(p, 0.5, hw);  // 0.75 m from the right edge, 1.75 from the left
  CHECK(f.x() == doctest::Approx(k * (-std::exp(-0.75 / 0.2) + std::exp(-1.75 / 0.2))).epsilon(1e-14));
  CHECK(f.x() < 0.0);  // pushed towards the middle
  CHECK(f.y() == 0.0);
  const Eigen::Vector2d g = wall_repulsion(p, -0.9, hw);
  CHECK(g.x() == doctest::Approx(k * (std::exp(-0.35 / 0.2) - std::exp(-2.15 / 0.2))).epsilon(1e-14));
  CHECK(g.x() > 0.0);
  // On the edge the force points inwards with magnitude U0/R (plus the far edge).
  CHECK(wall_repulsion(p, hw, hw).x() == doctest::Approx(-k + k * std::exp(-2.5 / 0.2)).epsilon(1e-14));
  CHECK(wall_repulsion(p, -hw, hw).x() == doctest::Approx(k - k * std::exp(-2.5 / 0.2)).epsilon(1e-14));
  // -dU/dx by central differences, both edges together.
  for (double x : {-1.1, -0.4, 0.0, 0.2, 0.8, 1.2}) {
    const double h = 1e-6;
    const double fd = -(wall_potential(p, x + h, hw) - wall_potential(p, x - h, hw)) / (2 * h);
    INFO("x = " << x);
    CHECK(wall_repulsion(p, x, hw).x() == doctest::Approx(fd).epsilon(1e-6));
  }
  CHECK(wall_repulsion(p, 0.0, hw).x() == 0.0);  // the middle: both edges cancel exactly
}

TEST_CASE("social forces: one step by hand (semi-implicit Euler)") {
  const SocialForcesParams p;
  const SocialForcesState s{0.2, 7.0, 0.1, -1.0};
  const SocialForces f = social_forces(p, s, std::nullopt, 100.0);  // walls far away
  CHECK(f.driving.x() == doctest::Approx(-0.2).epsilon(1e-14));     // (0 - 0.1)/0.5
  CHECK(f.driving.y() == doctest::Approx(-0.6).epsilon(1e-14));     // (-1.3 + 1.0)/0.5
  CHECK(f.pedestrian.norm() == 0.0);
  CHECK(f.walls.norm() == 0.0);
  CHECK((f.total - f.driving).norm() == 0.0);
  const SocialForcesState q = step_social_forces(p, s, std::nullopt, 100.0, 0.05);
  CHECK(q.wx == doctest::Approx(0.09).epsilon(1e-14));
  CHECK(q.wy == doctest::Approx(-1.03).epsilon(1e-14));
  CHECK(q.x == doctest::Approx(0.2 + 0.05 * 0.09).epsilon(1e-14));  // new velocity
  CHECK(q.y == doctest::Approx(7.0 - 0.05 * 1.03).epsilon(1e-14));
}

TEST_CASE("social forces: without pedestrian and walls it relaxes to v0 towards -y") {
  const SocialForcesParams p;
  SocialForcesState s{0.0, 20.0, 0.8, 0.4};
  for (int i = 0; i < 400; ++i) s = step_social_forces(p, s, std::nullopt, 100.0, 0.05);
  CHECK(std::abs(s.wx) < 1e-9);
  CHECK(s.wy == doctest::Approx(-1.3).epsilon(1e-9));
  const Body b = body_of(s);
  CHECK(b.heading == doctest::Approx(-M_PI / 2).epsilon(1e-9));
  CHECK(b.v_lon == doctest::Approx(1.3).epsilon(1e-9));
  // In the middle of the real sidewalk the walls cancel: the start state is an equilibrium.
  const SocialForcesState start = start_social_forces(p, SidewalkParams{});
  CHECK(start.y == 15.0);
  CHECK(social_forces_acceleration(p, start, std::nullopt, 1.25).norm() == 0.0);
}

TEST_CASE("social forces: the speed cap holds") {
  const SocialForcesParams p;
  const double cap = 1.3 * 1.3;
  const SocialForcesState fast{0.0, 10.0, 0.0, -5.0};
  const SocialForcesState q = step_social_forces(p, fast, std::nullopt, 100.0, 0.05);
  CHECK(std::hypot(q.wx, q.wy) == doctest::Approx(cap).epsilon(1e-14));
  CHECK(q.wy < 0.0);
  CHECK(q.y == doctest::Approx(10.0 - 0.05 * cap).epsilon(1e-14));
  // Pushed hard by a pedestrian right behind and by the walls, it never exceeds the cap.
  SocialForcesState s{1.0, 5.0, 0.0, -1.3};
  const Body ped = walker(0.95, 4.8, M_PI / 2, 1.3);
  for (int i = 0; i < 100; ++i) {
    s = step_social_forces(p, s, ped, 1.25, 0.05);
    CHECK(std::hypot(s.wx, s.wy) <= cap * (1.0 + 1e-12));
  }
}

TEST_CASE("social forces: mirrored situations give mirrored forces") {
  const SocialForcesParams p;
  const SocialForcesState s{0.4, 8.0, 0.2, -1.1};
  const Body ped = walker(-0.1, 6.5, 1.2, 1.1, 0.15);
  const SocialForcesState sm{-0.4, 8.0, -0.2, -1.1};
  const Body pedm = walker(0.1, 6.5, M_PI - 1.2, 1.1, -0.15);  // mirror x -> -x
  const SocialForces f = social_forces(p, s, ped, 1.25);
  const SocialForces g = social_forces(p, sm, pedm, 1.25);
  CHECK(f.pedestrian.norm() > 1e-3);
  CHECK(g.pedestrian.x() == doctest::Approx(-f.pedestrian.x()).epsilon(1e-12));
  CHECK(g.pedestrian.y() == doctest::Approx(f.pedestrian.y()).epsilon(1e-12));
  CHECK(g.walls.x() == doctest::Approx(-f.walls.x()).epsilon(1e-12));
  CHECK(g.total.x() == doctest::Approx(-f.total.x()).epsilon(1e-12));
  CHECK(g.total.y() == doctest::Approx(f.total.y()).epsilon(1e-12));
  // Head-on on the centre line: no lateral force at all, only braking along +y.
  const SocialForcesState c{0.0, 10.0, 0.0, -1.3};
  const SocialForces h = social_forces(p, c, walker(0.0, 6.0, M_PI / 2, 1.3), 1.25);
  CHECK(std::abs(h.pedestrian.x()) < 1e-12);
  CHECK(h.pedestrian.y() > 0.0);
}

TEST_CASE("social forces: body_of shows heading of w and body velocity (|w|, 0)") {
  const SocialForcesState s{0.1, 3.0, 0.3, -1.2};
  const Body b = body_of(s);
  CHECK(b.x == 0.1);
  CHECK(b.y == 3.0);
  CHECK(b.heading == doctest::Approx(std::atan2(-1.2, 0.3)));
  CHECK(b.v_lon == doctest::Approx(std::hypot(0.3, 1.2)));
  CHECK(b.v_lat == 0.0);
  CHECK(b.omega == 0.0);
  const Body still = body_of(SocialForcesState{0.0, 0.0, 0.0, 0.0});
  CHECK(still.heading == doctest::Approx(-M_PI / 2));  // the desired direction
  CHECK(still.v_lon == 0.0);
  SocialForcesParams p;
  p.desired_dir_x = 3.0;
  p.desired_dir_y = 4.0;  // normalised before use
  CHECK(body_of(SocialForcesState{0.0, 0.0, 0.0, 0.0}, p).heading == doctest::Approx(std::atan2(4.0, 3.0)));
  const SocialForcesState start = start_social_forces(p, SidewalkParams{});
  CHECK(start.wx == doctest::Approx(1.3 * 0.6));
  CHECK(start.wy == doctest::Approx(1.3 * 0.8));
}

TEST_CASE("social forces: is_valid names the broken field") {
  std::string err;
  CHECK(SocialForcesParams{}.is_valid(&err));
  CHECK(SocialForcesParams{}.is_valid(nullptr));
  auto fails = [&](SocialForcesParams p, const char* name) {
    INFO(name);
    CHECK_FALSE(p.is_valid(&err));
    CHECK(err.find(name) != std::string::npos);
  };
  SocialForcesParams p;
  p = {};
  p.desired_speed_mps = 0.0;
  fails(p, "SocialForcesParams::desired_speed_mps");
  p = {};
  p.relaxation_time_s = -1.0;
  fails(p, "SocialForcesParams::relaxation_time_s");
  p = {};
  p.speed_cap_factor = 0.9;
  fails(p, "SocialForcesParams::speed_cap_factor");
  p = {};
  p.ped_strength_m2ps2 = -0.1;
  fails(p, "SocialForcesParams::ped_strength_m2ps2");
  p = {};
  p.ped_range_m = 0.0;
  fails(p, "SocialForcesParams::ped_range_m");
  p = {};
  p.ped_step_s = -2.0;
  fails(p, "SocialForcesParams::ped_step_s");
  p = {};
  p.wall_strength_m2ps2 = NAN;
  fails(p, "SocialForcesParams::wall_strength_m2ps2");
  p = {};
  p.wall_range_m = 0.0;
  fails(p, "SocialForcesParams::wall_range_m");
  p = {};
  p.desired_dir_x = INFINITY;
  fails(p, "SocialForcesParams::desired_dir_x");
  p = {};
  p.desired_dir_y = NAN;
  fails(p, "SocialForcesParams::desired_dir_y");
  p = {};
  p.desired_dir_y = 0.0;
  fails(p, "SocialForcesParams::desired_dir_x/desired_dir_y");
  p = {};
  p.guard_m = 0.0;
  fails(p, "SocialForcesParams::guard_m");
  p = {};
  p.standing_speed_mps = -1.0;
  fails(p, "SocialForcesParams::standing_speed_mps");
}
