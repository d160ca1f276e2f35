// The SQP backend of the replan: its cost Hessian, head-on encounters against
// NLopt's SLSQP, impossible bounds, budgets, and the option checks.
#include "salsa/agents/cei_sqp.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "head_on.hpp"
#include "salsa/agents/cei_pedestrian.hpp"

using namespace salsa;

namespace {

using test::head_on_belief;
using test::head_on_problem;
using test::replan_with;

}  // namespace

TEST_CASE("SQP: the Gauss-Newton cost Hessian matches finite differences of the gradient") {
  // Walking at ~1.3 m/s the (1 - g) v term is flat, so Gauss-Newton is exact.
  CeiParams p;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.2, 8.0);
  PlannerProblem pb = head_on_problem(p, belief, 0.5);
  pb.start.v_lat = 0.05;
  pb.start.omega = 0.1;
  const int n = 3 * p.belief_points();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<double> z(n);
  for (double& v : z) v = u(rng);
  NlpEvaluation e;
  evaluate_nlp(pb, z.data(), e);
  Eigen::MatrixXd h;
  replan_cost_hessian(pb, e, h);
  REQUIRE(h.rows() == n);
  CHECK((h - h.transpose()).cwiseAbs().maxCoeff() == 0.0);
  const double step = 1e-5;
  double worst = 0.0;
  std::vector<double> gp(n), gm(n);
  for (int j = 0; j < n; ++j) {
    std::vector<double> zp = z, zm = z;
    zp[j] += step;
    zm[j] -= step;
    evaluate_nlp(pb, zp.data(), e, gp.data());
    evaluate_nlp(pb, zm.data(), e, gm.data());
    for (int i = 0; i < n; ++i) {
      const double fd = (gp[i] - gm[i]) / (2 * step);
      worst = std::max(worst, std::abs(fd - h(i, j)) / (1.0 + std::abs(h(i, j))));
      if (i % 3 != j % 3) CHECK(h(i, j) == 0.0);  // no coupling between input channels
    }
  }
  CHECK(worst < 1e-6);
}

TEST_CASE("SQP: head-on encounters are feasible and cost no more than SLSQP's") {
  // The exactly symmetric encounter (offset 0) is a saddle of the problem: see
  // the next case. A centimetre of offset breaks the tie.
  CeiParams p;
  for (double bound : {0.4875, 0.585, 1.0}) {
    for (double distance : {3.0, 4.5, 6.0}) {
      for (double offset : {0.01, 0.2, -0.1}) {
        const std::vector<BeliefPoint> belief = head_on_belief(p, offset, distance);
        const PlannerProblem pb = head_on_problem(p, belief, bound);
        ActionPlan sqp_plan, slsqp_plan;
        const ReplanSummary sqp = replan_with(p, pb, PlannerAlgorithm::sqp, sqp_plan);
        const ReplanSummary slsqp = replan_with(p, pb, PlannerAlgorithm::slsqp, slsqp_plan);
        INFO("bound " << bound << " distance " << distance << " offset " << offset << ": " << sqp.message
                      << "; SLSQP " << to_string(slsqp.termination) << " cost " << slsqp.cost);
        REQUIRE(sqp.success());
        CHECK(sqp.termination == ReplanTermination::converged);
        CHECK(sqp.max_violation <= p.planner.constraint_tolerance);
        CHECK(sqp_plan.cwiseAbs().maxCoeff() <= 1.0);
        if (slsqp.success()) CHECK(sqp.cost <= 1.02 * slsqp.cost + 0.002);
      }
    }
  }
}

TEST_CASE("SQP: the exactly symmetric encounter is solved, by braking") {
  // Zero lateral gradient: the SQP stays on the symmetric line and slows down.
  CeiParams p;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.0, 6.0);
  const PlannerProblem pb = head_on_problem(p, belief, 0.4875);
  ActionPlan plan;
  const ReplanSummary s = replan_with(p, pb, PlannerAlgorithm::sqp, plan);
  INFO(s.message);
  REQUIRE(s.success());
  CHECK(s.max_violation <= p.planner.constraint_tolerance);
  CHECK(plan.col(0).minCoeff() < -0.1);  // it brakes
}

TEST_CASE("SQP: an impossible bound is a failure after every restart, not a crash") {
  // The other is 0.8 m ahead: 0.25 s later no input keeps the collision
  // probability below 0.2.
  CeiParams p;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.0, 0.8);
  const PlannerProblem pb = head_on_problem(p, belief, 0.2);
  std::vector<double> z(3 * p.belief_points(), 0.0);
  const SqpSummary s = solve_replan_sqp(pb, p.planner, z);
  INFO(s.brief_report());
  CHECK_FALSE(s.feasible);
  CHECK(s.max_violation > p.planner.constraint_tolerance);
  CHECK(s.restarts == p.planner.sqp.restarts);
  CHECK(s.termination != SqpTermination::converged);
  CHECK(std::all_of(z.begin(), z.end(), [](double v) { return std::abs(v) <= 1.0; }));

  ActionPlan plan;
  const ReplanSummary r = replan_with(p, pb, PlannerAlgorithm::sqp, plan);
  CHECK(r.termination == ReplanTermination::infeasible);
  CHECK(plan == ActionPlan::Zero(plan.rows(), 3));  // untouched on failure
  CHECK(r.nlopt_result == 0);
  CHECK(r.evaluations > 0);
  CHECK(r.wall_us > 0.0);
}

TEST_CASE("SQP: a solution warm-starts a one-iteration solve") {
  CeiParams p;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.1, 4.5);
  const PlannerProblem pb = head_on_problem(p, belief, 0.4875);
  std::vector<double> z(3 * p.belief_points(), 0.0);
  const SqpSummary first = solve_replan_sqp(pb, p.planner, z);
  REQUIRE(first.termination == SqpTermination::converged);
  CHECK(first.iterations > 1);
  const SqpSummary again = solve_replan_sqp(pb, p.planner, z);
  INFO(first.brief_report() << " | " << again.brief_report());
  CHECK(again.termination == SqpTermination::converged);
  CHECK(again.iterations <= 2);
  CHECK(again.cost == doctest::Approx(first.cost).epsilon(1e-3));
}

TEST_CASE("SQP: budgets stop the solve with the best point so far") {
  CeiParams p;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.1, 4.5);
  const PlannerProblem pb = head_on_problem(p, belief, 0.4875);
  p.planner.max_evaluations = 2;
  std::vector<double> z(3 * p.belief_points(), 0.0);
  SqpSummary s = solve_replan_sqp(pb, p.planner, z);
  CHECK(s.termination == SqpTermination::evaluation_limit);
  CHECK(s.evaluations <= 2);
  p.planner.max_evaluations = 200;
  p.planner.sqp.max_iterations = 1;
  std::fill(z.begin(), z.end(), 0.0);
  s = solve_replan_sqp(pb, p.planner, z);
  CHECK(s.iterations == 1);
  CHECK(s.termination == SqpTermination::iteration_limit);
}

TEST_CASE("SqpOptions::is_valid names the broken field") {
  std::string err;
  CHECK(SqpOptions{}.is_valid(&err));
  CHECK(PlannerOptions{}.is_valid(&err));
  const std::vector<std::pair<std::string, std::function<void(SqpOptions&)>>> rules = {
      {"max_iterations", [](SqpOptions& o) { o.max_iterations = 0; }},
      {"feasibility_fraction", [](SqpOptions& o) { o.feasibility_fraction = 0.0; }},
      {"feasibility_fraction", [](SqpOptions& o) { o.feasibility_fraction = 1.5; }},
      {"step_tolerance", [](SqpOptions& o) { o.step_tolerance = 0.0; }},
      {"reduction_tolerance", [](SqpOptions& o) { o.reduction_tolerance = -1.0; }},
      {"initial_penalty", [](SqpOptions& o) { o.initial_penalty = 0.0; }},
      {"max_penalty", [](SqpOptions& o) { o.max_penalty = 10.0; }},
      {"penalty_increase", [](SqpOptions& o) { o.penalty_increase = 1.0; }},
      {"slack_hessian", [](SqpOptions& o) { o.slack_hessian = 0.0; }},
      {"armijo", [](SqpOptions& o) { o.armijo = 0.0; }},
      {"armijo", [](SqpOptions& o) { o.armijo = 0.6; }},
      {"backtrack", [](SqpOptions& o) { o.backtrack = 0.0; }},
      {"backtrack", [](SqpOptions& o) { o.backtrack = 0.95; }},
      {"min_step", [](SqpOptions& o) { o.min_step = 0.0; }},
      {"min_step", [](SqpOptions& o) { o.min_step = 2.0; }},
      {"qp_max_iterations", [](SqpOptions& o) { o.qp_max_iterations = 0; }},
      {"stall_iterations", [](SqpOptions& o) { o.stall_iterations = 0; }},
      {"restarts", [](SqpOptions& o) { o.restarts = -1; }},
      {"restarts", [](SqpOptions& o) { o.restarts = 5; }},
      {"restart_steps", [](SqpOptions& o) { o.restart_steps = 0; }},
  };
  for (const auto& [field, breaks] : rules) {
    SqpOptions o;
    breaks(o);
    INFO(field);
    CHECK_FALSE(o.is_valid(&err));
    CHECK(err.find("SqpOptions::" + field) != std::string::npos);
    PlannerOptions po;
    po.sqp = o;
    CHECK_FALSE(po.is_valid(nullptr));  // PlannerOptions checks its sqp part
  }
}
