// What one episode leaves behind: the interaction tracker, the CEI metrics and the record's defaults.
#include "salsa/rl/episode_record.hpp"

#include <doctest/doctest.h>

#include <cmath>

#include "test_util.hpp"

using namespace salsa;

using salsa::test::body_at;

TEST_CASE("episode record: a fresh record and tracker hold the not-applicable sentinels") {
  const EpisodeRecord r;
  CHECK(r.end_state == EndState::running);
  CHECK(r.failed_agent == -1);
  CHECK(std::isnan(r.min_distance_m));
  CHECK(std::isnan(r.lateral_distance_at_pass_m));
  CHECK(std::isnan(r.lateral_difference_at_pass_m));
  CHECK(std::isnan(r.robot_finish_s));
  CHECK_FALSE(r.rewards.has_value());
  CHECK_FALSE(r.cei[0].has_value());
  const InteractionTracker t;
  CHECK(std::isinf(t.min_distance_m));
  CHECK_FALSE(t.passed);
  const TraceRow row;
  CHECK(std::isnan(row.risk_before));
  CHECK(row.replanned == -1);
}

TEST_CASE("episode record: the tracker keeps the minimum distance while both walk") {
  InteractionTracker t;
  t.observe(body_at(0.0, 0.0), body_at(3.0, 4.0), true);
  CHECK(t.min_distance_m == 5.0);
  t.observe(body_at(0.0, 1.0), body_at(0.0, 3.0), true);
  CHECK(t.min_distance_m == 2.0);
  t.observe(body_at(0.0, 2.0), body_at(0.0, 2.5), false);  // one agent has finished: not counted
  CHECK(t.min_distance_m == 2.0);
  t.observe(body_at(0.0, 2.0), body_at(0.0, 6.0), true);  // farther apart: the minimum stays
  CHECK(t.min_distance_m == 2.0);
  CHECK_FALSE(t.passed);  // agent 0 has stayed below agent 1
}

TEST_CASE("episode record: the pass is recorded once, when agent 0 first gets beyond agent 1") {
  InteractionTracker t;
  t.observe(body_at(0.5, 1.0), body_at(-0.25, 2.0), true);
  CHECK_FALSE(t.passed);
  t.observe(body_at(0.5, 2.0), body_at(-0.25, 2.0), true);  // level is not yet past
  CHECK_FALSE(t.passed);
  t.observe(body_at(0.5, 2.5), body_at(-0.25, 2.0), false);  // counts even when one agent has finished
  REQUIRE(t.passed);
  CHECK(t.lateral_distance_at_pass_m == 0.75);
  CHECK(t.lateral_difference_at_pass_m == 0.75);
  t.observe(body_at(-1.0, 3.0), body_at(1.0, 1.0), true);  // later steps do not move the pass values
  CHECK(t.lateral_distance_at_pass_m == 0.75);
  CHECK(t.lateral_difference_at_pass_m == 0.75);
  InteractionTracker left;
  left.observe(body_at(-0.5, 3.0), body_at(0.5, 1.0), true);
  CHECK(left.lateral_distance_at_pass_m == 1.0);
  CHECK(left.lateral_difference_at_pass_m == -1.0);  // signed: agent 0 on the left
}

TEST_CASE("episode record: a CEI step adds |u| dt and keeps the risk maximum and the counters") {
  CeiMetrics m;
  m.threshold = 0.5;
  CeiState s;
  s.risk_before.risk = 0.25;
  s.replans = 1;
  s.solver_failures = 0;
  s.switches = 2;
  accumulate_cei_step(s, {0.0, -0.5, 0.25}, 0.1, m);
  CHECK(m.max_norm_risk == doctest::Approx(0.5));
  CHECK(m.sidestep_input == doctest::Approx(0.05));
  CHECK(m.steer_input == doctest::Approx(0.025));
  CHECK(m.replans == 1);
  CHECK(m.switches == 2);
  s.risk_before.risk = 0.125;  // lower: the maximum stays
  s.replans = 3;
  s.solver_failures = 1;
  accumulate_cei_step(s, {1.0, 0.5, -1.0}, 0.1, m);
  CHECK(m.max_norm_risk == doctest::Approx(0.5));
  CHECK(m.sidestep_input == doctest::Approx(0.1));
  CHECK(m.steer_input == doctest::Approx(0.125));
  CHECK(m.replans == 3);  // the state's counters, not sums
  CHECK(m.solver_failures == 1);
  s.risk_before.risk = 0.75;
  accumulate_cei_step(s, {}, 0.1, m);
  CHECK(m.max_norm_risk == doctest::Approx(1.5));
}
