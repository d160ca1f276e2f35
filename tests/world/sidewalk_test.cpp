// The sidewalk's parameters (MODEL 1): defaults, every validation rule, and the
// step count of the episode clock.
#include "salsa/world/sidewalk.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <string>

#include "test_util.hpp"

using namespace salsa;

TEST_CASE("SidewalkParams: the defaults are MODEL 1's and valid") {
  const SidewalkParams w;
  CHECK(w.width_m == 2.5);
  CHECK(w.length_m == 15.0);
  CHECK(w.dt_s == 0.05);
  CHECK(w.max_time_s == 30.0);
  CHECK(w.collision_distance_m == 0.25);
  CHECK(w.is_valid(nullptr));
  CHECK(test::validation_error(w).empty());
}

TEST_CASE("SidewalkParams::is_valid: width, length, dt and time limit must be > 0") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  SidewalkParams w;
  w.width_m = 0.0;
  CHECK(test::validation_error(w) == "SidewalkParams::width_m = 0: must be finite and > 0.0");
  w.width_m = nan;
  CHECK(test::validation_error(w).find("SidewalkParams::width_m = nan") == 0);
  w = SidewalkParams{};
  w.length_m = -15.0;
  CHECK(test::validation_error(w) == "SidewalkParams::length_m = -15: must be finite and > 0.0");
  w.length_m = inf;
  CHECK(test::validation_error(w).find("SidewalkParams::length_m = inf") == 0);
  w = SidewalkParams{};
  w.dt_s = -0.05;
  CHECK(test::validation_error(w) == "SidewalkParams::dt_s = -0.05: must be finite and > 0.0");
  w = SidewalkParams{};
  w.max_time_s = 0.0;
  CHECK(test::validation_error(w) == "SidewalkParams::max_time_s = 0: must be finite and > 0.0");
  CHECK_FALSE(w.is_valid(nullptr));  // no message wanted: no crash
}

TEST_CASE("SidewalkParams::is_valid: a collision distance of 0 is allowed, a negative one not") {
  SidewalkParams w;
  w.collision_distance_m = 0.0;  // collisions off
  CHECK(test::validation_error(w).empty());
  w.collision_distance_m = -0.25;
  CHECK(test::validation_error(w) ==
        "SidewalkParams::collision_distance_m = -0.25: must be finite and >= 0.0");
  w.collision_distance_m = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(w.is_valid(nullptr));
}

TEST_CASE("SidewalkParams::is_valid reports the first broken rule in field order") {
  SidewalkParams w;
  w.max_time_s = -1.0;
  w.width_m = -1.0;
  CHECK(test::validation_error(w).find("SidewalkParams::width_m") == 0);
}

TEST_CASE("SidewalkParams::max_steps rounds T / dt, whose quotient is not exact in binary") {
  SidewalkParams w;
  CHECK(w.max_steps() == 600);  // 30 s / 0.05 s
  // 0.3 / 0.1 = 2.9999999999999996 and 0.7 / 0.1 = 6.999999999999999 in double:
  // truncation would give 2 and 6.
  w.dt_s = 0.1;
  w.max_time_s = 0.3;
  CHECK(w.max_steps() == 3);
  w.max_time_s = 0.7;
  CHECK(w.max_steps() == 7);
  w.max_time_s = 2.9;  // 28.999999999999996
  CHECK(w.max_steps() == 29);
  w.dt_s = 0.2;
  w.max_time_s = 0.6;  // 2.9999999999999996
  CHECK(w.max_steps() == 3);
  // A limit that is not a whole number of steps rounds to the nearest.
  w.dt_s = 0.05;
  w.max_time_s = 1.01;  // 20.2 steps
  CHECK(w.max_steps() == 20);
  w.max_time_s = 1.04;  // 20.8 steps
  CHECK(w.max_steps() == 21);
}
