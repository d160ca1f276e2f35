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
  accumulate_cei_step(s, {0.0, -0.5, 0.25}, 0.1, 0.0, false, m);
  CHECK(m.max_norm_risk == doctest::Approx(0.5));
  CHECK(m.sidestep_input == doctest::Approx(0.05));
  CHECK(m.steer_input == doctest::Approx(0.025));
  CHECK(m.replans == 1);
  CHECK(m.switches == 2);
  s.risk_before.risk = 0.125;  // lower: the maximum stays
  s.replans = 3;
  s.solver_failures = 1;
  accumulate_cei_step(s, {1.0, 0.5, -1.0}, 0.1, 0.1, false, m);
  CHECK(m.max_norm_risk == doctest::Approx(0.5));
  CHECK(m.sidestep_input == doctest::Approx(0.1));
  CHECK(m.steer_input == doctest::Approx(0.125));
  CHECK(m.replans == 3);  // the state's counters, not sums
  CHECK(m.solver_failures == 1);
  s.risk_before.risk = 0.75;
  accumulate_cei_step(s, {}, 0.1, 0.2, false, m);
  CHECK(m.max_norm_risk == doctest::Approx(1.5));
}

TEST_CASE("episode record: the three metrics beside the paper's, on a hand-made trace") {
  // theta 0.5, dt 0.25 s: steps at t = 0, 0.25, ..., 1.5 s. risk_before / theta:
  //   t     0     0.25  0.5   0.75  1.0   1.25  1.5
  //   rb    0.30  0.20  0.35  0.10  0.15  0.40  0.05   (risk_before)
  //   norm  0.6   0.4   0.7   0.2   0.3   0.8   0.1
  // Replans at t = 0.5 (risk_after 0.05) and t = 1.25 (risk_after 0.45); the
  // agents pass before the step at t = 1.0 (steps 0-3 come before the pass).
  //   paper:        max norm over all steps                 = 0.8
  //   after 1 s:    max over t >= 1 s of 0.3, 0.8, 0.1       = 0.8
  //   until pass:   mean of 0.6, 0.4, 0.7, 0.2               = 1.9 / 4 = 0.475
  //   recorded:     0.6 0.4 [0.05/0.5 = 0.1] 0.2 0.3 [0.45/0.5 = 0.9] 0.1 -> 0.9
  const double before[] = {0.30, 0.20, 0.35, 0.10, 0.15, 0.40, 0.05};
  const double after[] = {0.30, 0.20, 0.05, 0.10, 0.15, 0.45, 0.05};
  const bool replanned[] = {false, false, true, false, false, true, false};
  CeiMetrics m;
  m.threshold = 0.5;
  CeiState s;
  for (int k = 0; k < 7; ++k) {
    s.risk_before.risk = before[k];
    s.risk_after.risk = after[k];
    s.replanned = replanned[k];
    accumulate_cei_step(s, {}, 0.25, 0.25 * k, k >= 4, m);
    if (k == 3) CHECK(std::isnan(m.max_norm_risk_after_1s));  // nothing at t >= 1 s yet
  }
  CHECK(m.max_norm_risk == doctest::Approx(0.8));
  CHECK(m.max_norm_risk_after_1s == doctest::Approx(0.8));
  CHECK(m.steps_until_pass == 4);
  CHECK(m.mean_norm_risk_until_pass() == doctest::Approx(0.475));
  CHECK(m.max_norm_risk_recorded == doctest::Approx(0.9));
  // The first second's peak is excluded: a trace whose maximum is its first step.
  CeiMetrics f;
  f.threshold = 0.5;
  const double floor_first[] = {0.40, 0.30, 0.20, 0.10, 0.10};
  for (int k = 0; k < 5; ++k) {
    s.risk_before.risk = s.risk_after.risk = floor_first[k];
    s.replanned = false;
    accumulate_cei_step(s, {}, 0.25, 0.25 * k, false, f);
  }
  CHECK(f.max_norm_risk == doctest::Approx(0.8));           // the start-position floor
  CHECK(f.max_norm_risk_after_1s == doctest::Approx(0.2));  // t = 1.0 only
  CHECK(f.max_norm_risk_recorded == doctest::Approx(0.8));  // no replan: the same as the paper's
  CHECK(f.steps_until_pass == 5);                           // never passed: every step
  CHECK(f.mean_norm_risk_until_pass() == doctest::Approx(1.1 / 5 / 0.5));
  CHECK(std::isnan(CeiMetrics{}.mean_norm_risk_until_pass()));
}
