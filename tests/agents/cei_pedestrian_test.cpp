// The CEI pedestrian's step (MODEL 3.1-3.4): the order of its stages, the
// replan triggers and bounds, the braking fallback, the counts, the noise
// switch and the high-level side of MODEL 4. Each replan is checked against
// the planner run directly with the bound MODEL 3.4 prescribes.
#include "salsa/agents/cei_pedestrian.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace salsa;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Pedestrian 0 at its MODEL 1 start: (0, 0), heading +pi/2, 1.3 m/s.
PedestrianState walker() {
  PedestrianState s;
  s.v_lon = 1.3;
  s.psi = kPi / 2;
  return s;
}

// Another agent `ahead` m in front of the walker, coming towards it at 1.3 m/s.
Body oncoming(double ahead, double x = 0.0) {
  Body b;
  b.x = x;
  b.y = ahead;
  b.heading = -kPi / 2;
  b.v_lon = 1.3;
  return b;
}

CeiParams quiet_params() {
  CeiParams p;
  p.perception_noise = false;
  return p;
}

// What replan() makes of `warm` with `bound` for the state's belief and position.
struct Replay {
  ActionPlan plan;
  bool success = false;
};
Replay replay_replan(const CeiParams& p, const SidewalkParams& w, const CeiState& st, const ActionPlan& warm,
                     double bound) {
  PlannerProblem pb;
  pb.params = &p;
  pb.width_m = w.width_m;
  pb.start = st.self;
  pb.belief = &st.belief;
  pb.bound = bound;
  Replay r;
  r.plan = warm;
  r.success = replan(pb, w.dt_s, warm, r.plan).success();
  return r;
}

// The risk of `plan` rolled out from the state's position.
RiskEvaluation risk_of(const CeiParams& p, const SidewalkParams& w, const CeiState& st,
                       const ActionPlan& plan) {
  PlanRollout r;
  roll_out_plan(st.self, plan, p.limits, w.dt_s, r);
  return evaluate_risk(p, w.width_m, w.dt_s, st.belief, r);
}

ActionPlan shifted(ActionPlan plan) {
  shift_plan(plan);
  return plan;
}

bool same_input(const PedestrianInput& u, const ActionPlan& plan) {
  return u.u_lon == plan(0, 0) && u.u_lat == plan(0, 1) && u.u_omega == plan(0, 2);
}

}  // namespace

TEST_CASE("make_cei_state: zero plan of P rows, N belief points, MODEL 3.1 observation") {
  const CeiParams p;
  const SidewalkParams w;
  PedestrianState start = walker();
  start.v_lat = 0.1;
  const CeiState st = make_cei_state(p, w, start);
  CHECK(st.plan.rows() == 140);
  CHECK(st.plan.isZero(0.0));
  CHECK(st.belief.size() == 28);
  CHECK(st.observed.v_lon == 1.3);
  CHECK(st.observed.v_lat == 0.1);
  CHECK(st.observed.heading == -kPi / 2);
  CHECK_FALSE(st.initialised);
  CHECK(st.replans == 0);
  CHECK(st.solver_failures == 0);
  CHECK(st.switches == 0);
  CHECK(st.side == PlanSide::straight);
}

TEST_CASE("decide_cei: perception first, then belief from it, then the first plan with bound 1") {
  const CeiParams p = quiet_params();
  const SidewalkParams w;
  CeiState st = make_cei_state(p, w, walker());
  const PedestrianState self = st.self;
  const Body other = oncoming(8.0, 0.2);
  std::mt19937_64 rng(3);
  const PedestrianInput u = decide_cei(p, w, st, other, rng);

  Observation observed = initial_observation(1.3, 0.0, kPi / 2);
  std::mt19937_64 unused(3);
  update_perception(p, w.dt_s, other, observed, unused);
  CHECK(st.observed.x == observed.x);
  CHECK(st.observed.v_lon == observed.v_lon);
  CHECK(st.observed.heading == observed.heading);
  std::vector<BeliefPoint> belief;
  update_belief(p, w.width_m, self.x, self.y, observed, belief);  // from the updated observation
  REQUIRE(st.belief.size() == belief.size());
  for (std::size_t k = 0; k < belief.size(); ++k) {
    CHECK(st.belief[k].y == belief[k].y);
    CHECK(st.belief[k].mu[2] == belief[k].mu[2]);
    CHECK(st.belief[k].weight[0] == belief[k].weight[0]);
  }
  const Replay first = replay_replan(p, w, st, ActionPlan::Zero(140, 3), p.initial_replan_bound);
  REQUIRE(first.success);
  CHECK(st.plan == first.plan);
  CHECK(st.initialised);
  CHECK(st.replans == 0);  // the first plan is not a replan
  CHECK_FALSE(st.replanned);
  CHECK(st.solver_failures == 0);
  const RiskEvaluation r = risk_of(p, w, st, st.plan);
  CHECK(st.risk_before.risk == r.risk);
  CHECK(st.risk_after.risk == r.risk);
  CHECK(st.risk_after.argmax == r.argmax);
  CHECK(same_input(u, st.plan));
  // It does not move the pedestrian.
  CHECK(st.self.x == self.x);
  CHECK(st.self.y == self.y);
  CHECK(st.replan_wall_us.size() == 1);
}

TEST_CASE("decide_cei: below the threshold a later step shifts the plan and does not replan") {
  const CeiParams p = quiet_params();
  const SidewalkParams w;
  CeiState st = make_cei_state(p, w, walker());
  const Body far = oncoming(1000.0);  // w_y = 0: only the side risk, ~1e-9
  std::mt19937_64 rng(1);
  decide_cei(p, w, st, far, rng);
  const ActionPlan first = st.plan;
  const PedestrianInput u = decide_cei(p, w, st, far, rng);
  CHECK_FALSE(st.replanned);
  CHECK(st.replans == 0);
  CHECK(st.plan == shifted(first));
  CHECK(st.plan.row(139) == first.row(139));  // the last row is repeated
  CHECK(st.risk_before.risk < p.risk_threshold);
  CHECK(st.risk_before.risk == risk_of(p, w, st, shifted(first)).risk);
  CHECK(st.risk_after.risk == st.risk_before.risk);
  CHECK(same_input(u, first.bottomRows(139)));
  CHECK(st.replan_wall_us.size() == 1);
}

TEST_CASE("decide_cei: risk_before above theta replans with 0.75 theta from the shifted plan") {
  CeiParams p = quiet_params();
  p.risk_threshold = 0.3;
  const SidewalkParams w;
  CeiState st = make_cei_state(p, w, walker());
  const Body other = oncoming(6.0);
  std::mt19937_64 rng(1);
  decide_cei(p, w, st, other, rng);
  REQUIRE(st.last_replan.success());
  const ActionPlan warm = shifted(st.plan);
  decide_cei(p, w, st, other, rng);
  REQUIRE(st.risk_before.risk > p.risk_threshold);
  CHECK(st.risk_before.risk == risk_of(p, w, st, warm).risk);
  CHECK(st.replanned);
  CHECK(st.replans == 1);
  const Replay expected = replay_replan(p, w, st, warm, 0.75 * p.risk_threshold);
  REQUIRE(expected.success);
  CHECK(st.plan == expected.plan);
  // The bound matters here: theta itself or the failure bound give other plans.
  CHECK(replay_replan(p, w, st, warm, p.risk_threshold).plan != st.plan);
  CHECK(replay_replan(p, w, st, warm, 0.9 * p.risk_threshold).plan != st.plan);
  CHECK(st.risk_after.risk == risk_of(p, w, st, st.plan).risk);
  CHECK(st.risk_after.risk < st.risk_before.risk);
  CHECK(st.replan_wall_us.size() == 2);
}

TEST_CASE("decide_cei: a failed plan brakes, and the next step replans with 0.9 theta") {
  const SidewalkParams w;
  CeiParams p = quiet_params();
  p.initial_replan_bound = 0.05;  // the other 1 m ahead: P at t = 0.25 s is ~0.5 whatever the input
  CeiState st = make_cei_state(p, w, walker());
  std::mt19937_64 rng(1);
  const PedestrianInput u = decide_cei(p, w, st, oncoming(1.0), rng);
  REQUIRE_FALSE(st.last_replan.success());
  CHECK(st.solver_failures == 1);
  CHECK(st.replans == 0);
  CHECK(st.last_replan_failed);
  // The braking plan (MODEL 3.4): 10 rows of u_lon = -2 * 1.3 / 2.0, zeros after.
  CHECK(st.plan.topRows(10).col(0).isConstant(-1.3, 1e-15));
  CHECK(st.plan.topRows(10).rightCols(2).isZero(0.0));
  CHECK(st.plan.bottomRows(130).isZero(0.0));
  CHECK(u.u_lon == doctest::Approx(-1.3).epsilon(1e-15));
  CHECK(st.risk_after.risk == risk_of(p, w, st, st.plan).risk);

  // Next step, the other now 6 m ahead: the failure bound 0.9 theta wins over the
  // risk trigger's 0.75 theta.
  const ActionPlan warm = shifted(st.plan);
  decide_cei(p, w, st, oncoming(6.0), rng);
  CHECK(st.replanned);
  CHECK(st.replans == 1);
  const Replay expected = replay_replan(p, w, st, warm, 0.9 * p.risk_threshold);
  REQUIRE(expected.success);
  CHECK(st.plan == expected.plan);
  CHECK(replay_replan(p, w, st, warm, 0.75 * p.risk_threshold).plan != st.plan);
  CHECK(st.solver_failures == 1);
  CHECK_FALSE(st.last_replan_failed);
}

TEST_CASE("decide_cei: after a failure the replan runs even when risk_before is below theta") {
  const SidewalkParams w;
  CeiParams p = quiet_params();
  p.initial_replan_bound = 0.05;
  p.risk_threshold = 5.0;  // risk never exceeds it: only the failure can trigger a replan
  CeiState st = make_cei_state(p, w, walker());
  std::mt19937_64 rng(1);
  decide_cei(p, w, st, oncoming(1.0), rng);
  REQUIRE(st.last_replan_failed);
  decide_cei(p, w, st, oncoming(1.0), rng);
  CHECK(st.risk_before.risk < p.risk_threshold);
  CHECK(st.replanned);
  CHECK(st.replans == 1);
  CHECK(st.replan_wall_us.size() == 2);
  // Later steps without failure and below theta do not replan.
  REQUIRE_FALSE(st.last_replan_failed);
  decide_cei(p, w, st, oncoming(1000.0), rng);
  CHECK_FALSE(st.replanned);
  CHECK(st.replans == 1);
}

TEST_CASE("decide_cei: repeated failures are all counted, the first plan's included") {
  const SidewalkParams w;
  CeiParams p = quiet_params();
  p.initial_replan_bound = 0.05;
  p.risk_threshold = 0.05;  // 0.9 theta = 0.045: as impossible as the first bound
  CeiState st = make_cei_state(p, w, walker());
  std::mt19937_64 rng(1);
  for (int step = 0; step < 3; ++step) decide_cei(p, w, st, oncoming(1.0), rng);
  CHECK(st.solver_failures == 3);
  CHECK(st.replans == 2);
  CHECK(st.last_replan_failed);
  CHECK(st.replan_wall_us.size() == 3);
  // Each failure re-brakes from the current (unmoved) state.
  CHECK(st.plan.topRows(10).col(0).isConstant(-1.3, 1e-15));
}

TEST_CASE("decide_cei: the noise switch, and with noise the rng only feeds perception") {
  const SidewalkParams w;
  const Body other = oncoming(8.0, 0.3);
  CeiParams quiet = quiet_params();
  CeiState a = make_cei_state(quiet, w, walker()), b = a;
  std::mt19937_64 rng_a(1), rng_b(12345);
  const std::mt19937_64 untouched = rng_a;
  decide_cei(quiet, w, a, other, rng_a);
  decide_cei(quiet, w, b, other, rng_b);
  CHECK(rng_a == untouched);  // noise off draws nothing
  CHECK(a.plan == b.plan);    // and the seed does not matter
  CHECK(a.observed.v_lat == b.observed.v_lat);

  const CeiParams noisy;
  CeiState c = make_cei_state(noisy, w, walker()), d = c;
  std::mt19937_64 rng_c(1), rng_d(2);
  std::mt19937_64 replay = rng_c;
  decide_cei(noisy, w, c, other, rng_c);
  decide_cei(noisy, w, d, other, rng_d);
  CHECK(c.observed.v_lat != d.observed.v_lat);
  Observation expected = initial_observation(1.3, 0.0, kPi / 2);
  update_perception(noisy, w.dt_s, other, expected, replay);
  CHECK(c.observed.v_lon == expected.v_lon);
  CHECK(c.observed.v_lat == expected.v_lat);
  CHECK(c.observed.heading == expected.heading);
  CHECK(rng_c == replay);  // the planner draws nothing
}

TEST_CASE("update_plan_side: sides, the strict threshold and switches (MODEL 4)") {
  CeiParams p;
  p.strategy_threshold_m = 0.25;  // a binary fraction: the mean of 140 equal rows is exact
  const SidewalkParams w;
  CeiState st = make_cei_state(p, w, walker());
  st.self.x = 0.5;
  st.rollout.position = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>::Zero(140, 2);
  auto plan_at = [&](double x) { st.rollout.position.col(0).setConstant(x); };

  plan_at(0.75);  // offset +0.25: not beyond the threshold
  CHECK(plan_mean_x(st) == 0.75);
  update_plan_side(p, st);
  CHECK(st.side == PlanSide::straight);
  CHECK(st.switches == 0);
  plan_at(0.875);  // +0.375: right
  update_plan_side(p, st);
  CHECK(st.side == PlanSide::right);
  CHECK(st.switches == 1);
  plan_at(0.5);  // back to the middle: the side is kept
  update_plan_side(p, st);
  CHECK(st.side == PlanSide::right);
  CHECK(st.switches == 1);
  plan_at(0.125);  // -0.375: left
  update_plan_side(p, st);
  CHECK(st.side == PlanSide::left);
  CHECK(st.switches == 2);
  update_plan_side(p, st);  // unchanged: no switch
  CHECK(st.switches == 2);
  // The mean is over the rollout's rows.
  st.rollout.position(0, 0) = 0.5 + 140 * 1.0;
  CHECK(plan_mean_x(st) == doctest::Approx((139 * 0.125 + 140.5) / 140.0).epsilon(1e-14));
}
