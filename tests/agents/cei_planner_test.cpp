// The replanning NLP: golden values, exact gradients against finite
// differences, and solves that satisfy their constraints.
#include "salsa/agents/cei_planner.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "golden.hpp"
#include "head_on.hpp"
#include "salsa/agents/cei_pedestrian.hpp"

using namespace salsa;
using nlohmann::json;

namespace {

PedestrianState state_from_row(const json& r) {
  // planner layout [x, y, v_long, v_lat, v_angular, heading]
  PedestrianState s;
  s.x = r[0];
  s.y = r[1];
  s.v_lon = r[2];
  s.v_lat = r[3];
  s.omega = r[4];
  s.psi = r[5];
  return s;
}

}  // namespace

TEST_CASE("planner_nlp matches every golden case") {
  for (const auto& c : test::golden_cases("planner_nlp")) {
    const auto& in = c.at("inputs");
    const auto& ex = c.at("expected");
    CeiParams p;
    p.preferred_speed_mps = in.at("preferred_velocity");
    p.preferred_heading_rad = in.at("preferred_heading");
    REQUIRE(in.at("planning_dt_s").get<double>() == doctest::Approx(1.0 / p.planning_frequency_hz));
    p.comfortable_range_m = in.at("comfortable_range");
    p.time_horizon_s = in.at("time_horizon_s");
    p.limits.max_lon_acc_mps2 = in.at("max_long_acceleration");
    p.limits.max_lat_acc_mps2 = in.at("max_lat_acceleration");
    p.limits.max_angular_acc_radps2 = in.at("max_angular_acceleration");
    std::vector<BeliefPoint> belief;
    for (const auto& b : in.at("belief")) belief.push_back(test::belief_from(b));
    std::vector<double> z;
    for (const auto& u : in.at("controls"))
      for (int k = 0; k < 3; ++k) z.push_back(u[k]);
    PlannerProblem pb;
    pb.params = &p;
    pb.width_m = in.at("track_width");
    pb.start = state_from_row(in.at("initial_state"));
    pb.belief = &belief;
    NlpEvaluation e;
    evaluate_nlp(pb, z.data(), e);
    const std::string name = c.at("name");
    const double rel = 1e-10, abs = 1e-12;
    for (size_t i = 0; i < e.states.size(); ++i) {
      const PedestrianState g = state_from_row(ex.at("states")[i]);
      CHECK_GOLDEN(e.states[i].x, g.x, rel, abs, name << " state " << i << " x");
      CHECK_GOLDEN(e.states[i].y, g.y, rel, abs, name << " state " << i << " y");
      CHECK_GOLDEN(e.states[i].v_lon, g.v_lon, rel, abs, name << " state " << i << " v_lon");
      CHECK_GOLDEN(e.states[i].v_lat, g.v_lat, rel, abs, name << " state " << i << " v_lat");
      CHECK_GOLDEN(e.states[i].omega, g.omega, rel, abs, name << " state " << i << " omega");
      CHECK_GOLDEN(e.states[i].psi, g.psi, rel, abs, name << " state " << i << " psi");
    }
    for (size_t i = 0; i < e.risk.size(); ++i) {
      CHECK_GOLDEN(e.step_costs[i], ex.at("step_costs")[i], rel, abs, name << " cost " << i);
      CHECK_GOLDEN(e.collision[i], ex.at("collision_risks")[i], rel, abs, name << " P " << i);
      CHECK_GOLDEN(e.side[i], ex.at("side_risks")[i], rel, abs, name << " S " << i);
      CHECK_GOLDEN(e.risk[i], ex.at("total_risks")[i], rel, abs, name << " risk " << i);
    }
    CHECK_GOLDEN(e.cost, ex.at("total_cost"), rel, abs, name << " total cost");
  }
}

TEST_CASE("NLP gradients match central finite differences") {
  CeiParams p;
  for (double other_x : {0.0, 0.35, -0.6}) {
    const std::vector<BeliefPoint> belief = test::head_on_belief(p, other_x, 15.0);
    PlannerProblem pb;
    pb.params = &p;
    pb.start.v_lon = 1.2;
    pb.start.v_lat = 0.05;
    pb.start.omega = 0.1;
    pb.start.psi = M_PI / 2 + 0.05;
    pb.start.x = 0.1;
    pb.start.y = 3.0;
    pb.belief = &belief;
    const int n = 3 * p.belief_points();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-0.6, 0.6);
    std::vector<double> z(n);
    for (double& v : z) v = u(rng);
    std::vector<double> grad(n), jac(static_cast<size_t>(n) * p.belief_points());
    NlpEvaluation e, ep, em;
    evaluate_nlp(pb, z.data(), e, grad.data(), jac.data());
    const double h = 1e-6;
    double worst_cost = 0.0, worst_jac = 0.0;
    for (int j = 0; j < n; ++j) {
      std::vector<double> zp = z, zm = z;
      zp[j] += h;
      zm[j] -= h;
      evaluate_nlp(pb, zp.data(), ep);
      evaluate_nlp(pb, zm.data(), em);
      const double fd = (ep.cost - em.cost) / (2 * h);
      worst_cost = std::max(worst_cost, std::abs(fd - grad[j]) / (1.0 + std::abs(fd)));
      for (int i = 0; i < p.belief_points(); ++i) {
        const double fdi = (ep.risk[i] - em.risk[i]) / (2 * h);
        worst_jac = std::max(worst_jac, std::abs(fdi - jac[static_cast<size_t>(i) * n + j]));
      }
    }
    INFO("other_x " << other_x << " worst cost error " << worst_cost << " worst jac error " << worst_jac);
    CHECK(worst_cost < 1e-6);
    CHECK(worst_jac < 1e-6);
  }
}

TEST_CASE("a replan of a head-on encounter meets its bound and changes the straight plan") {
  CeiParams p;
  SidewalkParams world;
  const std::vector<BeliefPoint> belief = test::head_on_belief(p, 0.0, 6.0);
  PlannerProblem pb = test::head_on_problem(p, belief, 0.75 * p.risk_threshold);
  {
    // The straight plan violates the bound: this replan has work to do.
    NlpEvaluation straight;
    std::vector<double> zero(3 * p.belief_points(), 0.0);
    evaluate_nlp(pb, zero.data(), straight);
    REQUIRE(*std::max_element(straight.risk.begin(), straight.risk.end()) > pb.bound + 0.1);
  }
  ActionPlan warm = ActionPlan::Zero(p.plan_rows(world.dt_s), 3);
  ActionPlan plan = warm;
  const ReplanSummary s = replan(pb, world.dt_s, warm, plan);
  INFO("termination " << to_string(s.termination) << " nlopt " << s.nlopt_result << " evals " << s.evaluations
                      << " " << s.message);
  REQUIRE(s.success());
  CHECK(s.max_violation <= p.planner.constraint_tolerance);
  CHECK(plan.cwiseAbs().maxCoeff() <= 1.0);
  // Every row of a planning step repeats its input (R = 5).
  CHECK(plan.row(0) == plan.row(4));
  CHECK(plan.cwiseAbs().maxCoeff() > 0.05);  // it steps aside or slows down
  // The 50 ms roll-out of the plan meets the bound at the belief points too
  // (up to the difference between 0.25 s and 5 x 0.05 s steps).
  PlanRollout r;
  roll_out_plan(pb.start, plan, p.limits, world.dt_s, r);
  const RiskEvaluation e = evaluate_risk(p, world.width_m, world.dt_s, belief, r);
  CHECK(e.risk <= pb.bound + 0.05);
}

TEST_CASE("an impossible bound is a counted failure, not an abort") {
  CeiParams p;
  SidewalkParams world;
  const std::vector<BeliefPoint> belief = test::head_on_belief(p, 0.0, 0.3);
  // The other is 0.3 m ahead: P at t = 0.25 s exceeds 0.3 whatever the input.
  const PlannerProblem pb = test::head_on_problem(p, belief, 0.1);
  ActionPlan warm = ActionPlan::Zero(p.plan_rows(world.dt_s), 3);
  ActionPlan plan = warm;
  const ReplanSummary s = replan(pb, world.dt_s, warm, plan);
  CHECK_FALSE(s.success());
  CHECK(plan == warm);  // untouched on failure
}

TEST_CASE("ReplanShadow::add: the outcome table, costs within 1 %, sides and failure kinds") {
  ReplanShadow t;
  ReplanSummary ok, failed;
  ok.termination = ReplanTermination::converged;
  ok.cost = 10.0;
  failed.termination = ReplanTermination::infeasible;
  failed.message = "SQP stalled: 40 iterations";
  ReplanSummary cheaper = ok;
  cheaper.cost = 9.8;                         // 2 % below 10: counted
  t.add(ok, 0.5, ok, -0.5, -0.3, 0.2);        // both, same cost, right vs left, warm start left: main crosses
  t.add(ok, 0.1, cheaper, 0.0, 0.0, 0.2);     // both, shadow cheaper, none vs none, warm start none
  t.add(ok, -0.4, ok, 0.3, 0.25, 0.2);        // both, left vs right, warm start right: main crosses
  t.add(ok, 0.3, failed, 0.0, -0.3, 0.2);     // main only (no side tally)
  t.add(failed, 0.0, ok, 0.0, 0.0, 0.2);      // shadow only
  t.add(failed, 0.0, failed, 0.0, 0.0, 0.2);  // neither
  CHECK(t.solves == 6);
  CHECK(t.both_ok == 3);
  CHECK(t.warm_on_side == 2);
  CHECK(t.crosses[0] == 2);
  CHECK(t.crosses[1] == 0);
  CHECK(t.sides[0][2] == 1);
  CHECK(t.pedestrian_on_side == 0);  // no pedestrian side given
  ReplanShadow u;
  u.add(ok, 0.5, ok, -0.5, 0.0, 0.2, -1);  // the pedestrian on the left: main plans right, a switch
  u.add(ok, -0.5, ok, 0.1, 0.0, 0.2, -1);  // left, main stays, shadow none: no switch
  u.add(ok, 0.5, ok, -0.5, 0.0, 0.2, 1);   // on the right: the shadow plans left, a switch
  u.add(ok, 0.5, ok, 0.5, 0.0, 0.2, 0);    // no side yet: not counted
  CHECK(u.pedestrian_on_side == 3);
  CHECK(u.switches[0] == 1);
  CHECK(u.switches[1] == 1);
  CHECK(t.main_only == 1);
  CHECK(t.shadow_only == 1);
  CHECK(t.neither == 1);
  CHECK(t.shadow_cheaper == 1);
  CHECK(t.main_cheaper == 0);
  CHECK(t.sides[2][0] == 1);
  CHECK(t.sides[1][1] == 1);
  CHECK(t.shadow_failures.at("infeasible, SQP stalled") == 1);
  CHECK(t.main_failures.at("infeasible, SQP stalled") == 1);
  CHECK(failure_kind(ok) == "converged");  // no report: the termination alone
}

TEST_CASE("a shadow solve tallies both backends and leaves the replan as it was") {
  CeiParams p;
  SidewalkParams world;
  const std::vector<BeliefPoint> belief = test::head_on_belief(p, 0.0, 6.0);
  PlannerProblem pb = test::head_on_problem(p, belief, 0.75 * p.risk_threshold);
  const ActionPlan warm = ActionPlan::Zero(p.plan_rows(world.dt_s), 3);
  ActionPlan alone = warm;
  const ReplanSummary a = replan(pb, world.dt_s, warm, alone);
  ReplanShadow shadow;
  shadow.algorithm = PlannerAlgorithm::slsqp;
  CeiParams with = p;
  with.planner.shadow = &shadow;
  pb.params = &with;
  ActionPlan shadowed = warm;
  const ReplanSummary b = replan(pb, world.dt_s, warm, shadowed);
  CHECK(shadowed == alone);  // the shadow's plan is thrown away
  CHECK(b.cost == a.cost);
  CHECK(shadow.solves == 1);
  CHECK(shadow.both_ok == 1);  // SLSQP solves this one too (the test above)
  long sides = 0;
  for (const auto& row : shadow.sides)
    for (const long k : row) sides += k;
  CHECK(sides == 1);
}

TEST_CASE("the first decision plans, later ones shift and replan above the threshold") {
  CeiParams p;
  p.perception_noise = false;
  SidewalkParams world;
  PedestrianState start;
  start.v_lon = 1.3;
  start.psi = M_PI / 2;
  CeiState st = make_cei_state(p, world, start);
  Body other;
  other.y = 15.0;
  other.heading = -M_PI / 2;
  other.v_lon = 1.3;
  std::mt19937_64 rng(1);
  decide_cei(p, world, st, other, rng);
  CHECK(st.initialised);
  CHECK(st.replans == 0);
  CHECK(st.risk_before.risk == st.risk_after.risk);
  CHECK(st.risk_after.risk <= p.initial_replan_bound + p.planner.constraint_tolerance);
  const ActionPlan first = st.plan;
  decide_cei(p, world, st, other, rng);
  if (!st.replanned) {
    CHECK(st.plan.row(0) == first.row(1));  // shifted by one row
    CHECK(st.risk_before.risk <= p.risk_threshold);
  }
}

TEST_CASE("replan_restart_point: walk on, brake, sidestep left and right for the first steps") {
  const int n = 5, steps = 2;
  std::vector<double> z(3 * n, 7.0);  // overwritten everywhere
  const auto row = [&](int i) { return std::vector<double>{z[3 * i], z[3 * i + 1], z[3 * i + 2]}; };
  const std::vector<double> zero = {0.0, 0.0, 0.0};
  replan_restart_point(1, steps, n, z.data());
  CHECK(std::all_of(z.begin(), z.end(), [](double v) { return v == 0.0; }));
  const std::vector<std::vector<double>> manoeuvre = {{-1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, -1.0, 0.0}};
  for (int k = 2; k <= 4; ++k) {
    CAPTURE(k);
    replan_restart_point(k, steps, n, z.data());
    for (int i = 0; i < n; ++i) CHECK(row(i) == (i < steps ? manoeuvre[k - 2] : zero));
  }
  replan_restart_point(2, 9, n, z.data());  // steps beyond n: every step
  for (int i = 0; i < n; ++i) CHECK(row(i) == manoeuvre[0]);
}
