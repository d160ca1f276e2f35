// The IPOPT backend of the replan: the exact Lagrangian Hessian (and the
// gradient and Jacobian it is built on) against finite differences, a solved
// head-on replan, agreement with the SQP, counted failures, and the options.
#include "salsa/agents/cei_ipopt.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "head_on.hpp"
#include "salsa/agents/cei_pedestrian.hpp"
#include "salsa/agents/cei_risk.hpp"

using namespace salsa;
using test::head_on_belief;
using test::head_on_problem;
using test::replan_with;

namespace {

// The Lagrangian's gradient obj_factor grad f + sum_i lambda_i grad risk_i at z.
std::vector<double> lagrangian_gradient(const PlannerProblem& pb, const std::vector<double>& z,
                                        double obj_factor, const std::vector<double>& lambda) {
  const int n = static_cast<int>(lambda.size()), nz = static_cast<int>(z.size());
  NlpEvaluation e;
  std::vector<double> g(nz), jac(static_cast<size_t>(n) * nz), out(nz);
  evaluate_nlp(pb, z.data(), e, g.data(), jac.data());
  for (int j = 0; j < nz; ++j) {
    out[j] = obj_factor * g[j];
    for (int i = 0; i < n; ++i) out[j] += lambda[i] * jac[static_cast<size_t>(i) * nz + j];
  }
  return out;
}

// Largest |a - b| / (scale + |b|).
double worst_relative(double a, double b, double scale, double worst) {
  return std::max(worst, std::abs(a - b) / (scale + std::abs(b)));
}

}  // namespace

TEST_CASE("IPOPT: the gradient, the Jacobian and the Lagrangian Hessian match finite differences") {
  CeiParams p;
  const int n = p.belief_points(), nz = 3 * n;
  struct Case {
    double other_x, other_y, x0, v_lon, v_lat, omega, psi_offset;
  };
  // Head-on, near the edge (side-risk curvature), nearly standing (the tanh
  // gate), turning, and close (large collision curvature).
  const Case cases[] = {{0.2, 6.0, 0.0, 1.3, 0.0, 0.0, 0.0},
                        {0.0, 3.0, 0.9, 1.0, 0.1, 0.2, 0.1},
                        {-0.1, 2.0, -0.3, 0.02, -0.05, 0.0, 0.0},
                        {0.3, 4.0, 0.2, 0.8, 0.2, -0.4, -0.3},
                        {0.05, 1.2, 0.0, 1.3, 0.0, 0.0, 0.0}};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), mult(0.0, 3.0);
  double worst_g = 0.0, worst_j = 0.0, worst_h = 0.0, asym = 0.0;
  for (const Case& c : cases) {
    const std::vector<BeliefPoint> belief = head_on_belief(p, c.other_x, c.other_y);
    PlannerProblem pb = head_on_problem(p, belief, 0.5);
    pb.start.x = c.x0;
    pb.start.v_lon = c.v_lon;
    pb.start.v_lat = c.v_lat;
    pb.start.omega = c.omega;
    pb.start.psi += c.psi_offset;
    for (int trial = 0; trial < 2; ++trial) {
      std::vector<double> z(nz), lambda(n);
      for (double& v : z) v = (trial == 0 ? 0.2 : 0.9) * unit(rng);
      for (double& v : lambda) v = mult(rng);
      const double obj_factor = trial == 0 ? 1.0 : 0.37;
      NlpEvaluation e;
      std::vector<double> g(nz), jac(static_cast<size_t>(n) * nz);
      evaluate_nlp(pb, z.data(), e, g.data(), jac.data());
      Eigen::MatrixXd h;
      replan_lagrangian_hessian(pb, z.data(), obj_factor, lambda.data(), h);
      REQUIRE(h.rows() == nz);
      REQUIRE(h.cols() == nz);
      asym = std::max(asym, (h - h.transpose()).cwiseAbs().maxCoeff() / (1.0 + h.cwiseAbs().maxCoeff()));
      const double step = 1e-6;
      for (int j = 0; j < nz; ++j) {
        std::vector<double> zp = z, zm = z;
        zp[j] += step;
        zm[j] -= step;
        NlpEvaluation ep, em;
        evaluate_nlp(pb, zp.data(), ep);
        evaluate_nlp(pb, zm.data(), em);
        worst_g = worst_relative(g[j], (ep.cost - em.cost) / (2 * step), 1.0, worst_g);
        for (int i = 0; i < n; ++i)
          worst_j = worst_relative(jac[static_cast<size_t>(i) * nz + j],
                                   (ep.risk[i] - em.risk[i]) / (2 * step), 1.0, worst_j);
        const std::vector<double> lp = lagrangian_gradient(pb, zp, obj_factor, lambda);
        const std::vector<double> lm = lagrangian_gradient(pb, zm, obj_factor, lambda);
        for (int i = 0; i < nz; ++i)
          worst_h = worst_relative(h(i, j), (lp[i] - lm[i]) / (2 * step), 1.0, worst_h);
      }
    }
  }
  CHECK(asym < 1e-12);
  CHECK(worst_g < 1e-6);
  CHECK(worst_j < 1e-6);
  CHECK(worst_h < 1e-5);
}

TEST_CASE("IPOPT: a zero multiplier and obj_factor leave only the cost, linear in obj_factor") {
  CeiParams p;
  const int n = p.belief_points(), nz = 3 * n;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.1, 3.0);
  const PlannerProblem pb = head_on_problem(p, belief, 0.5);
  std::vector<double> z(nz, 0.1), zero(n, 0.0), one(n, 0.0);
  one[5] = 1.0;
  Eigen::MatrixXd h0, h1, h2, hc;
  replan_lagrangian_hessian(pb, z.data(), 0.0, zero.data(), h0);
  CHECK(h0.cwiseAbs().maxCoeff() == 0.0);
  replan_lagrangian_hessian(pb, z.data(), 1.0, zero.data(), h1);
  replan_lagrangian_hessian(pb, z.data(), 2.0, zero.data(), h2);
  CHECK((h2 - 2.0 * h1).cwiseAbs().maxCoeff() < 1e-9);
  // Risk 5 depends on u_0 .. u_5 only (not on u_omega_5: the heading lags one step).
  replan_lagrangian_hessian(pb, z.data(), 0.0, one.data(), hc);
  CHECK(hc.cwiseAbs().maxCoeff() > 0.0);
  CHECK(hc.bottomRightCorner(nz - 17, nz - 17).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("IpoptOptions::is_valid and PlannerOptions::algorithm name the broken rule") {
  IpoptOptions o;
  std::string error;
  CHECK(o.is_valid(&error));
  o.max_iterations = -1;
  CHECK_FALSE(o.is_valid(&error));
  CHECK(error.find("IpoptOptions::max_iterations") != std::string::npos);
  o.max_iterations = 3000;
  o.restarts = 5;  // there are four restart points
  CHECK_FALSE(o.is_valid(&error));
  CHECK(error.find("IpoptOptions::restarts") != std::string::npos);
  PlannerOptions po;
  po.algorithm = PlannerAlgorithm::ipopt;
  CHECK(po.is_valid(&error) == ipopt_available());
  if (!ipopt_available()) CHECK(error.find("PlannerOptions::algorithm") != std::string::npos);
}

#ifdef SALSA_HAVE_IPOPT

TEST_CASE("IPOPT: a head-on replan is solved feasibly, silently, with IPOPT's status in the message") {
  CeiParams p;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.2, 4.5);
  const PlannerProblem pb = head_on_problem(p, belief, 0.4875);
  std::vector<double> z(3 * p.belief_points(), 0.0);
  const IpoptSummary s = solve_replan_ipopt(pb, p.planner, z);
  INFO(s.brief_report());
  CHECK(s.status_name == "Solve_Succeeded");
  CHECK(s.success());
  CHECK(s.iterations > 0);
  CHECK(s.hessian_evaluations > 0);
  CHECK(s.max_violation <= p.planner.constraint_tolerance);
  NlpEvaluation straight;
  std::vector<double> zero(z.size(), 0.0);
  evaluate_nlp(pb, zero.data(), straight);
  CHECK(*std::max_element(straight.risk.begin(), straight.risk.end()) > pb.bound + 0.05);

  ActionPlan plan;
  const ReplanSummary r = replan_with(p, pb, PlannerAlgorithm::ipopt, plan);
  INFO(r.message);
  CHECK(r.termination == ReplanTermination::converged);
  CHECK(r.message.find("IPOPT Solve_Succeeded") == 0);
  CHECK(r.max_violation <= p.planner.constraint_tolerance);
  CHECK(r.cost == doctest::Approx(s.cost).epsilon(1e-12));
  CHECK(plan.rows() == p.plan_rows(SidewalkParams{}.dt_s));
  CHECK(plan.cwiseAbs().maxCoeff() <= 1.0 + 1e-6);
  CHECK(plan.col(1).cwiseAbs().maxCoeff() > 0.05);  // it steps aside
}

TEST_CASE("IPOPT and the SQP reach the same optimum on easy head-on problems") {
  CeiParams p;
  for (double bound : {1.0, 0.585}) {
    for (double distance : {4.5, 6.0}) {
      for (double offset : {0.2, -0.3}) {
        const std::vector<BeliefPoint> belief = head_on_belief(p, offset, distance);
        const PlannerProblem pb = head_on_problem(p, belief, bound);
        ActionPlan ipopt_plan, sqp_plan;
        const ReplanSummary ipopt = replan_with(p, pb, PlannerAlgorithm::ipopt, ipopt_plan);
        const ReplanSummary sqp = replan_with(p, pb, PlannerAlgorithm::sqp, sqp_plan);
        INFO("bound " << bound << " distance " << distance << " offset " << offset << ": " << ipopt.message
                      << "; " << sqp.message);
        REQUIRE(ipopt.success());
        REQUIRE(sqp.success());
        CHECK(ipopt.cost == doctest::Approx(sqp.cost).epsilon(0.01).scale(1.0));
        CHECK((ipopt_plan - sqp_plan).cwiseAbs().maxCoeff() < 0.1);
      }
    }
  }
}

TEST_CASE("IPOPT: an impossible bound is a counted failure with the braking fallback") {
  CeiParams p;
  const SidewalkParams world;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.0, 0.3);
  const PlannerProblem pb = head_on_problem(p, belief, 0.1);  // P at t = 0.25 s exceeds 0.1
  ActionPlan plan;
  p.planner.algorithm = PlannerAlgorithm::ipopt;
  const ActionPlan warm = ActionPlan::Constant(p.plan_rows(world.dt_s), 3, 0.25);
  plan = warm;
  const ReplanSummary s = replan(pb, world.dt_s, warm, plan);
  INFO(s.message);
  CHECK_FALSE(s.success());
  CHECK(s.termination == ReplanTermination::infeasible);
  CHECK(s.max_violation > p.planner.constraint_tolerance);
  CHECK(s.message.find("Solve_Succeeded") == std::string::npos);
  CHECK(plan == warm);  // untouched on failure

  // In the agent: the failure is counted and the braking plan takes over.
  p.initial_replan_bound = 0.1;
  p.perception_noise = false;
  PedestrianState start;
  start.v_lon = 1.3;
  start.psi = M_PI / 2;
  CeiState st = make_cei_state(p, world, start);
  Body other;
  other.y = 0.3;
  other.heading = -M_PI / 2;
  other.v_lon = 1.3;
  std::mt19937_64 rng(1);
  decide_cei(p, world, st, other, rng);
  CHECK(st.solver_failures == 1);
  CHECK(st.last_replan_failed);
  ActionPlan braking = ActionPlan::Zero(p.plan_rows(world.dt_s), 3);
  braking_plan(p, start, braking);
  CHECK(st.plan == braking);
}

TEST_CASE("IPOPT: an iteration limit is a counted failure even at a feasible point") {
  CeiParams p;
  p.planner.ipopt.max_iterations = 1;
  const SidewalkParams world;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.2, 4.5);
  const PlannerProblem pb = head_on_problem(p, belief, 0.4875);
  ActionPlan plan;
  const ReplanSummary s = replan_with(p, pb, PlannerAlgorithm::ipopt, plan);
  INFO(s.message);
  CHECK_FALSE(s.success());
  CHECK(s.message.find("IPOPT Maximum_Iterations_Exceeded") == 0);
  CHECK(plan == ActionPlan::Zero(p.plan_rows(world.dt_s), 3));
}

TEST_CASE("IPOPT restarts: a failed solve is retried from the SQP's restart points until one succeeds") {
  // The other is far away, so walking on (restart 1, zero inputs) is nearly the
  // optimum, while a warm start that turns hard and speeds up needs more
  // iterations than the limit allows.
  CeiParams p;
  p.planner.ipopt.max_iterations = 12;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.0, 60.0);
  const PlannerProblem pb = head_on_problem(p, belief, 0.4875);
  const int nz = 3 * p.belief_points();
  std::vector<double> warm(nz);
  for (int i = 0; i < nz; ++i) warm[i] = i % 3 == 1 ? 0.0 : 1.0;  // full acceleration and turn

  std::vector<double> z = warm;
  const IpoptSummary plain = solve_replan_ipopt(pb, p.planner, z);
  INFO(plain.brief_report());
  REQUIRE_FALSE(plain.success());
  CHECK(plain.restarts == 0);

  p.planner.ipopt.restarts = 4;
  z = warm;
  const IpoptSummary restarted = solve_replan_ipopt(pb, p.planner, z);
  INFO(restarted.brief_report());
  CHECK(restarted.success());
  CHECK(restarted.restarts == 1);                  // the first restart, walking on, succeeds
  CHECK(restarted.iterations > plain.iterations);  // counts add up over both solves
  CHECK(restarted.brief_report().find(", 1 restarts") != std::string::npos);
  CHECK(restarted.max_violation <= p.planner.constraint_tolerance);
  for (int i = 0; i < nz; ++i) CHECK(std::abs(z[i]) < 0.2);  // near walking on, not the warm start

  // A solve that succeeds from the warm start is left as it is.
  std::vector<double> zero(nz, 0.0), zero_restarted(nz, 0.0);
  p.planner.ipopt.restarts = 0;
  const IpoptSummary once = solve_replan_ipopt(pb, p.planner, zero);
  p.planner.ipopt.restarts = 4;
  const IpoptSummary again = solve_replan_ipopt(pb, p.planner, zero_restarted);
  CHECK(once.success());
  CHECK(again.restarts == 0);
  CHECK(zero == zero_restarted);
}

TEST_CASE("IPOPT restarts: where no start succeeds, all are tried and the failure is counted") {
  CeiParams p;
  p.planner.ipopt.restarts = 4;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.0, 0.3);
  const PlannerProblem pb = head_on_problem(p, belief, 0.1);  // P at t = 0.25 s exceeds 0.1
  std::vector<double> z(3 * p.belief_points(), 0.25);
  const IpoptSummary s = solve_replan_ipopt(pb, p.planner, z);
  INFO(s.brief_report());
  CHECK_FALSE(s.success());
  CHECK(s.restarts == 4);
  CHECK(s.max_violation > p.planner.constraint_tolerance);
}

TEST_CASE("IPOPT: adaptive mu gives the same head-on optimum as monotone") {
  CeiParams p;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.2, 4.5);
  const PlannerProblem pb = head_on_problem(p, belief, 0.4875);
  ActionPlan monotone, adaptive;
  const ReplanSummary a = replan_with(p, pb, PlannerAlgorithm::ipopt, monotone);
  p.planner.ipopt.mu_strategy = IpoptMuStrategy::adaptive;
  const ReplanSummary b = replan_with(p, pb, PlannerAlgorithm::ipopt, adaptive);
  INFO(a.message << "; " << b.message);
  REQUIRE(a.success());
  REQUIRE(b.success());
  CHECK(a.cost == doctest::Approx(b.cost).epsilon(1e-6));
  CHECK((monotone - adaptive).cwiseAbs().maxCoeff() < 1e-3);
}

#else

TEST_CASE("without IPOPT the backend reports it and the replan fails cleanly") {
  CeiParams p;
  const std::vector<BeliefPoint> belief = head_on_belief(p, 0.2, 4.5);
  const PlannerProblem pb = head_on_problem(p, belief, 0.4875);
  std::vector<double> z(3 * p.belief_points(), 0.0);
  const IpoptSummary s = solve_replan_ipopt(pb, p.planner, z);
  CHECK_FALSE(s.success());
  CHECK(s.status_name == "no IPOPT in this build");
}

#endif
