#include "salsa/world/bicycle_dynamics.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace salsa;

TEST_CASE("bicycle: one step by hand (delta = pi/8, psi = 0)") {
  // u_delta = 0.5 -> delta = pi/8, tan(pi/8) = sqrt2 - 1, tan(beta) = (sqrt2 - 1)/2,
  // so 1 + tan^2(beta) = (7 - 2 sqrt2)/4, cos(beta) = 2/sqrt(7 - 2 sqrt2),
  // sin(beta) = (sqrt2 - 1)/sqrt(7 - 2 sqrt2).
  // u_a = 0.5 -> a = 1.0 m/s^2; v = 1, dt = 0.1: travel = 0.1 + 0.005 = 0.105 m.
  const double r2 = std::sqrt(2.0);
  const double n = std::sqrt(7.0 - 2.0 * r2);
  const double cb = 2.0 / n;
  const double sb = (r2 - 1.0) / n;
  CHECK(cb == doctest::Approx(0.979221).epsilon(1e-6));
  CHECK(sb == doctest::Approx(0.202805).epsilon(1e-5));

  BicycleParams p;
  const BicycleState s{0.3, 4.0, 1.0, 0.0};
  const BicycleInput u{0.5, 0.5};
  CHECK(slip_angle_rad(p, u) == doctest::Approx(std::atan2(sb, cb)).epsilon(1e-14));
  const BicycleState q = step_bicycle(p, s, u, 0.1);
  CHECK(q.x == doctest::Approx(0.3 + 0.105 * cb).epsilon(1e-14));
  CHECK(q.y == doctest::Approx(4.0 + 0.105 * sb).epsilon(1e-14));
  CHECK(q.psi == doctest::Approx((1.0 / 0.25) * sb * 0.1).epsilon(1e-14));  // v/(l/2) sin(beta) dt
  CHECK(q.v == doctest::Approx(1.1).epsilon(1e-14));

  const Body b = body_of(q, u, p);
  CHECK(b.x == q.x);
  CHECK(b.y == q.y);
  CHECK(b.heading == q.psi);
  CHECK(b.v_lon == doctest::Approx(1.1 * cb).epsilon(1e-14));
  CHECK(b.v_lat == doctest::Approx(1.1 * sb).epsilon(1e-14));
  CHECK(b.omega == doctest::Approx(1.1 / 0.25 * sb).epsilon(1e-14));
}

TEST_CASE("bicycle: straight driving towards -y") {
  BicycleParams p;
  SidewalkParams w;
  const BicycleState s = start_bicycle(p, w);
  CHECK(s.x == 0.0);
  CHECK(s.y == w.length_m);
  CHECK(s.v == 1.3);
  CHECK(s.psi == doctest::Approx(-M_PI / 2));

  const BicycleState q = step_bicycle(p, s, {0.25, 0.0}, 0.05);  // a = 0.5 m/s^2
  CHECK(std::abs(q.x) < 1e-15);
  CHECK(q.y == doctest::Approx(w.length_m - (1.3 * 0.05 + 0.5 * 0.5 * 0.05 * 0.05)).epsilon(1e-14));
  CHECK(q.psi == s.psi);
  CHECK(q.v == doctest::Approx(1.3 + 0.5 * 0.05).epsilon(1e-14));

  const Body b = body_of(q, {0.25, 0.0}, p);
  CHECK(b.v_lon == q.v);
  CHECK(b.v_lat == 0.0);
  CHECK(b.omega == 0.0);
}

TEST_CASE("bicycle: braking clamps the speed at 0") {
  BicycleParams p;
  const BicycleState s{0.0, 5.0, 0.05, -M_PI / 2};
  const BicycleState q = step_bicycle(p, s, {-1.0, 0.0}, 0.05);  // a = -2: v + a dt = -0.05
  CHECK(q.v == 0.0);
  // Position follows MODEL 5.1 literally: 0.05*0.05 - 2*0.05^2/2 = 0 m travelled.
  CHECK(q.y == doctest::Approx(5.0).epsilon(1e-14));

  const BicycleState r = step_bicycle(p, q, {-1.0, 0.0}, 0.05);
  CHECK(r.v == 0.0);
  CHECK(r.psi == q.psi);
  // At rest, braking on follows the formula too: a dt^2/2 = -2.5 mm along the heading
  // (a known property of MODEL 5.1, docs/robots.md).
  CHECK(r.y == doctest::Approx(5.0 + 0.0025).epsilon(1e-12));
}

TEST_CASE("bicycle: positive u_delta turns counter-clockwise, negative clockwise") {
  BicycleParams p;
  BicycleState left{0.0, 0.0, 1.3, 0.0};
  BicycleState right = left;
  for (int i = 0; i < 10; ++i) {
    left = step_bicycle(p, left, {0.0, 1.0}, 0.05);
    right = step_bicycle(p, right, {0.0, -1.0}, 0.05);
  }
  CHECK(left.psi > 0.0);
  CHECK(left.y > 0.0);
  CHECK(right.psi == doctest::Approx(-left.psi).epsilon(1e-14));
  CHECK(right.y == doctest::Approx(-left.y).epsilon(1e-14));
  CHECK(right.x == doctest::Approx(left.x).epsilon(1e-14));
  // Full lock: beta = atan(tan(pi/4)/2) = atan(1/2); omega = v/(l/2) sin(beta).
  const Body b = body_of(left, {0.0, 1.0}, p);
  CHECK(b.omega == doctest::Approx(1.3 / 0.25 * std::sin(std::atan(0.5))).epsilon(1e-14));
  CHECK(b.v_lat > 0.0);  // the centre slips to the robot's left
}

TEST_CASE("bicycle: input outside [-1, 1] acts as the nearest bound") {
  BicycleParams p;
  const BicycleState s{0.1, 2.0, 1.0, 0.3};
  const BicycleState a = step_bicycle(p, s, {3.0, -7.0}, 0.05);
  const BicycleState b = step_bicycle(p, s, {1.0, -1.0}, 0.05);
  CHECK(a.x == b.x);
  CHECK(a.y == b.y);
  CHECK(a.psi == b.psi);
  CHECK(a.v == b.v);
  CHECK(body_of(a, {3.0, -7.0}, p).omega == body_of(b, {1.0, -1.0}, p).omega);
}

TEST_CASE("bicycle: is_valid names the broken field") {
  std::string err;
  CHECK(BicycleParams{}.is_valid(&err));
  CHECK(BicycleParams{}.is_valid(nullptr));

  BicycleParams p;
  p.wheelbase_m = 0.0;
  CHECK_FALSE(p.is_valid(&err));
  CHECK(err.find("BicycleParams::wheelbase_m") != std::string::npos);

  p = BicycleParams{};
  p.max_acc_mps2 = -1.0;
  CHECK_FALSE(p.is_valid(&err));
  CHECK(err.find("BicycleParams::max_acc_mps2") != std::string::npos);

  p = BicycleParams{};
  p.max_steering_rad = -0.1;
  CHECK_FALSE(p.is_valid(&err));
  CHECK(err.find("BicycleParams::max_steering_rad") != std::string::npos);

  p = BicycleParams{};
  p.max_steering_rad = M_PI / 2;
  CHECK_FALSE(p.is_valid(&err));
  CHECK(err.find("BicycleParams::max_steering_rad") != std::string::npos);
  CHECK(err.find("pi/2") != std::string::npos);

  p = BicycleParams{};
  p.max_steering_rad = NAN;
  CHECK_FALSE(p.is_valid(&err));
  CHECK(err.find("BicycleParams::max_steering_rad") != std::string::npos);

  p = BicycleParams{};
  p.initial_speed_mps = -0.5;
  CHECK_FALSE(p.is_valid(&err));
  CHECK(err.find("BicycleParams::initial_speed_mps") != std::string::npos);
}
