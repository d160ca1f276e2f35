// Side risk, plan roll-out and perceived risk of the CEI pedestrian (MODEL 3.3), by
// hand-worked values and properties; the golden cases are in cei_golden_test.cpp.
#include "salsa/agents/cei_risk.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "golden.hpp"

using namespace salsa;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 0.05;

// 28 belief points that weigh nothing (P_k = 0 everywhere).
std::vector<BeliefPoint> empty_belief() {
  std::vector<BeliefPoint> belief(28);
  for (BeliefPoint& b : belief)
    for (double& w : b.weight) w = 0.0;
  return belief;
}

// A 140-row rollout at x = 0, far beyond every belief point in y (w_y = 0).
PlanRollout far_rollout() {
  PlanRollout r;
  r.position = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>::Zero(140, 2);
  r.position.col(1).setConstant(100.0);
  r.velocity = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>::Zero(140, 3);
  r.heading = Eigen::VectorXd::Zero(140);
  return r;
}

// Belief point k holds one component N(0.5, 0.1^2) of weight 0.8 at y = 7.3, and
// plan row 5 (k + 1) - 1 sits at (0.5, 7.0): P_k = 0.8 exp(-1/4) erf(3/sqrt 2).
void place_encounter(int k, std::vector<BeliefPoint>& belief, PlanRollout& rollout) {
  belief[k].mu[0] = 0.5;
  belief[k].sigma[0] = 0.1;
  belief[k].weight[0] = 0.8;
  belief[k].y = 7.3;
  rollout.position(5 * (k + 1) - 1, 0) = 0.5;
  rollout.position(5 * (k + 1) - 1, 1) = 7.0;
}

constexpr double kEncounterP = 0.621358543826563789516434758711;    // mpmath, 30 digits
constexpr double kEncounterS = 4.29891024286817242638948671587e-6;  // S(0.5, 2.5 s)

}  // namespace

TEST_CASE("side_risk: centre, margins and edge by hand (MODEL 3.3)") {
  const CeiParams p;
  // Centre: 1 - tanh(11)/2 + tanh(-11)/2 = 1 - tanh(11) ~ 5.6e-10.
  CHECK_GOLDEN(side_risk(p, 2.5, 0.0, 0.0), 5.57893618418162316764596015966e-10, 1e-6, 0.0,
               "centre (1 - tanh(11) cancels: ~1e-7 relative in double)");
  // At the margin W/2 - 0.15 = 1.1 one tanh is 0 and the other ~1: one half.
  CHECK_GOLDEN(side_risk(p, 2.5, 1.1, 0.0), 0.5, 1e-15, 0.0, "right margin");
  CHECK_GOLDEN(side_risk(p, 2.5, -1.1, 0.0), 0.5, 1e-15, 0.0, "left margin");
  // On the edge: 1 - tanh(23.5)/2 + tanh(1.5)/2.
  CHECK_GOLDEN(side_risk(p, 2.5, 1.25, 0.0), 0.952574126822433219125025845857, 1e-14, 0.0, "edge");
  // Decay exp(-tau/T): x = 1.0 at tau = T/2.
  CHECK_GOLDEN(side_risk(p, 2.5, 1.0, 3.5), 0.0723002269337485605528463862485, 1e-14, 0.0, "decay");
  CHECK_GOLDEN(side_risk(p, 2.5, 1.0, 3.5), side_risk(p, 2.5, 1.0, 0.0) * std::exp(-0.5), 1e-14, 0.0,
               "decay factor");
}

TEST_CASE("side_risk: symmetric in x and rising towards each edge") {
  const CeiParams p;
  double last = side_risk(p, 2.5, 0.0, 1.0);
  for (double x = 0.05; x <= 1.25; x += 0.05) {
    INFO("x = " << x);
    CHECK(side_risk(p, 2.5, x, 1.0) == doctest::Approx(side_risk(p, 2.5, -x, 1.0)).epsilon(1e-12));
    const double s = side_risk(p, 2.5, x, 1.0);
    CHECK(s > last);
    last = s;
  }
}

TEST_CASE("side_risk_grad: value equals side_risk and d/dpx matches central differences") {
  CeiParams p;
  p.side_risk_steepness = 7.0;
  p.side_risk_margin_m = 0.2;
  const double h = 1e-6;
  for (const double x : {-1.3, -1.0, -0.4, 0.0, 0.3, 1.05, 1.2}) {
    for (const double tau : {0.0, 2.0}) {
      double d = 0.0;
      const double s = side_risk_grad(p, 2.0, x, tau, &d);
      INFO("x " << x << " tau " << tau);
      CHECK(s == doctest::Approx(side_risk(p, 2.0, x, tau)).epsilon(1e-15));
      const double fd = (side_risk(p, 2.0, x + h, tau) - side_risk(p, 2.0, x - h, tau)) / (2 * h);
      CHECK(d == doctest::Approx(fd).epsilon(1e-6).scale(1.0));
    }
  }
}

TEST_CASE("roll_out_plan: row i is the state after i + 1 steps of dt") {
  PedestrianState start;
  start.x = 0.1;
  start.v_lon = 1.3;
  start.psi = kPi / 2;
  ActionPlan plan = ActionPlan::Zero(140, 3);
  plan(0, 0) = 0.5;
  plan(1, 1) = -1.0;
  plan(2, 2) = 0.25;
  const PedestrianLimits limits;
  PlanRollout r;
  roll_out_plan(start, plan, limits, kDt, r);
  REQUIRE(r.position.rows() == 140);
  REQUIRE(r.velocity.rows() == 140);
  REQUIRE(r.heading.size() == 140);
  PedestrianState s = start;
  for (int i = 0; i < 140; ++i) {
    s = step_pedestrian(s, {plan(i, 0), plan(i, 1), plan(i, 2)}, limits, kDt);
    INFO("row " << i);
    CHECK(r.position(i, 0) == s.x);
    CHECK(r.position(i, 1) == s.y);
    CHECK(r.velocity(i, 0) == s.v_lon);
    CHECK(r.velocity(i, 1) == s.v_lat);
    CHECK(r.velocity(i, 2) == s.omega);
    CHECK(r.heading(i) == s.psi);
  }
  // Row 0 by hand: a_lon = 1 m/s^2 along +y: y = 1.3 dt + dt^2/2, v_lon = 1.3 + dt.
  CHECK(r.position(0, 1) == doctest::Approx(1.3 * kDt + 0.5 * kDt * kDt).epsilon(1e-14));
  CHECK(r.velocity(0, 0) == doctest::Approx(1.35).epsilon(1e-14));
}

TEST_CASE("evaluate_risk: belief point k meets plan row 5 (k + 1) - 1, by hand") {
  const CeiParams p;
  std::vector<BeliefPoint> belief = empty_belief();
  PlanRollout rollout = far_rollout();
  place_encounter(9, belief, rollout);  // t_9 = 2.5 s, row 49
  const RiskEvaluation e = evaluate_risk(p, 2.5, kDt, belief, rollout);
  CHECK(e.argmax == 9);
  CHECK_GOLDEN(e.collision_part, kEncounterP, 1e-13, 0.0, "P_9");
  CHECK_GOLDEN(e.side_part, kEncounterS, 1e-9, 0.0, "S_9 at tau = 2.5 s");
  CHECK(e.risk == e.collision_part + e.side_part);
}

TEST_CASE("evaluate_risk: the max over k keeps both parts at its arg max") {
  const CeiParams p;
  std::vector<BeliefPoint> belief = empty_belief();
  PlanRollout rollout = far_rollout();
  place_encounter(9, belief, rollout);
  // Plan row 14 (k = 2, t = 0.75 s) 5 cm from the right edge: S = 0.7913 > P_9 + S_9.
  rollout.position(14, 0) = 1.2;
  const RiskEvaluation e = evaluate_risk(p, 2.5, kDt, belief, rollout);
  CHECK(e.argmax == 2);
  CHECK(e.collision_part == 0.0);
  CHECK_GOLDEN(e.side_part, 0.791305735506537673205709689623, 1e-13, 0.0, "S_2");
  CHECK(e.risk == e.side_part);
  // The rows next to it are not read: moving rows 13 and 15 changes nothing.
  rollout.position(13, 0) = 1.25;
  rollout.position(15, 0) = 1.25;
  const RiskEvaluation same = evaluate_risk(p, 2.5, kDt, belief, rollout);
  CHECK(same.risk == e.risk);
  CHECK(same.argmax == 2);
}

TEST_CASE("evaluate_risk: ties go to the first belief index") {
  CeiParams p;
  p.time_horizon_s = 1e300;  // exp(-t/T) == 1: every S_k is equal at x = 0
  std::vector<BeliefPoint> belief = empty_belief();
  PlanRollout rollout = far_rollout();
  const RiskEvaluation flat = evaluate_risk(p, 2.5, kDt, belief, rollout);
  CHECK(flat.argmax == 0);
  place_encounter(20, belief, rollout);
  place_encounter(3, belief, rollout);
  const RiskEvaluation e = evaluate_risk(p, 2.5, kDt, belief, rollout);
  CHECK(e.argmax == 3);
  CHECK_GOLDEN(e.collision_part, kEncounterP, 1e-13, 0.0, "P_3");
}

TEST_CASE("evaluate_risk: empty belief leaves the evaluation unset") {
  const CeiParams p;
  const RiskEvaluation e = evaluate_risk(p, 2.5, kDt, {}, far_rollout());
  CHECK(e.argmax == -1);
  CHECK(e.risk == 0.0);
}

TEST_CASE("shift_plan: drops row 0 and repeats the last row") {
  ActionPlan plan(4, 3);
  plan << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12;
  shift_plan(plan);
  ActionPlan expected(4, 3);
  expected << 4, 5, 6, 7, 8, 9, 10, 11, 12, 10, 11, 12;
  CHECK(plan == expected);
  ActionPlan one(1, 3);
  one << 1, 2, 3;
  shift_plan(one);
  CHECK(one(0, 0) == 1.0);
  CHECK(one(0, 2) == 3.0);
}

TEST_CASE("braking_plan: -gain * velocity / max acceleration for 10 rows, zeros after") {
  const CeiParams p;
  PedestrianState s;
  s.v_lon = 1.2;
  s.v_lat = -0.3;
  s.omega = 0.5;
  ActionPlan plan = ActionPlan::Constant(140, 3, 0.7);
  braking_plan(p, s, plan);
  for (int i = 0; i < 10; ++i) {
    INFO("row " << i);
    CHECK(plan(i, 0) == doctest::Approx(-1.2).epsilon(1e-15));        // -2 * 1.2 / 2
    CHECK(plan(i, 1) == doctest::Approx(0.6).epsilon(1e-15));         // -2 * -0.3 / 1
    CHECK(plan(i, 2) == doctest::Approx(-1.0 / kPi).epsilon(1e-15));  // -2 * 0.5 / pi
  }
  CHECK(plan.bottomRows(130).isZero(0.0));
  // A plan shorter than braking_rows is filled, not overrun.
  ActionPlan short_plan = ActionPlan::Constant(4, 3, 0.7);
  braking_plan(p, s, short_plan);
  CHECK(short_plan.col(0).isConstant(-1.2, 1e-15));
}
