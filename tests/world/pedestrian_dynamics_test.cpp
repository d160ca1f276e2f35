#include "salsa/world/pedestrian_dynamics.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "golden.hpp"

using namespace salsa;

TEST_CASE("dynamics_step matches every golden case") {
  const auto& cases = test::golden_cases("dynamics_step");
  const double rel = 1e-12, abs = 1e-14;
  for (const auto& c : cases) {
    const auto& in = c.at("inputs");
    const auto& ex = c.at("expected");
    PedestrianState s;
    s.x = in.at("position")[0];
    s.y = in.at("position")[1];
    s.v_lon = in.at("velocity")[0];
    s.v_lat = in.at("velocity")[1];
    s.psi = in.at("heading");
    s.omega = in.at("angular_velocity");
    const PedestrianState n =
        step_pedestrian_physical(s, in.at("long_acceleration"), in.at("lat_acceleration"),
                                 in.at("angular_acceleration"), in.at("dt_s"));
    const std::string name = c.at("name");
    CHECK_GOLDEN(n.x, ex.at("position")[0], rel, abs, name << " x");
    CHECK_GOLDEN(n.y, ex.at("position")[1], rel, abs, name << " y");
    CHECK_GOLDEN(n.v_lon, ex.at("velocity")[0], rel, abs, name << " v_lon");
    CHECK_GOLDEN(n.v_lat, ex.at("velocity")[1], rel, abs, name << " v_lat");
    CHECK_GOLDEN(n.omega, ex.at("angular_velocity"), rel, abs, name << " omega");
    CHECK_GOLDEN(n.psi, ex.at("heading"), rel, abs, name << " heading");
  }
}

TEST_CASE("normalised input is scaled by the limits") {
  PedestrianState s;
  s.psi = M_PI / 2;
  s.v_lon = 1.3;
  PedestrianLimits lim;
  const PedestrianState a = step_pedestrian(s, {0.5, -0.25, 0.1}, lim, 0.05);
  const PedestrianState b = step_pedestrian_physical(s, 1.0, -0.25, 0.1 * M_PI, 0.05);
  CHECK(a.x == b.x);
  CHECK(a.y == b.y);
  CHECK(a.psi == b.psi);
  CHECK(a.v_lon == doctest::Approx(1.3 + 1.0 * 0.05));
}

TEST_CASE("heading is held over the step: one 0.25 s step differs from five 0.05 s steps") {
  PedestrianState s;
  s.psi = M_PI / 2;
  s.v_lon = 1.3;
  s.omega = 0.5;
  PedestrianLimits lim;
  const PedestrianInput u{0.2, 0.1, 0.3};
  PedestrianState five = s;
  for (int i = 0; i < 5; ++i) five = step_pedestrian(five, u, lim, 0.05);
  const PedestrianState one = step_pedestrian(s, u, lim, 0.25);
  CHECK(one.psi == doctest::Approx(five.psi));  // heading integrates exactly
  CHECK(std::abs(one.x - five.x) > 1e-4);       // positions do not
}

TEST_CASE("PedestrianLimits::is_valid names the field") {
  PedestrianLimits lim;
  std::string err;
  CHECK(lim.is_valid(&err));
  lim.max_lat_acc_mps2 = -1.0;
  CHECK_FALSE(lim.is_valid(&err));
  CHECK(err.find("PedestrianLimits::max_lat_acc_mps2 = -1") != std::string::npos);
}
