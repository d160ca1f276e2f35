#include "salsa/agents/cei_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <utility>

#include <nlopt.hpp>

#include "salsa/agents/cei_ipopt.hpp"
#include "salsa/agents/cei_sqp.hpp"

namespace salsa {

namespace {

// State of one solve shared by the NLopt callbacks: the evaluation cache (the
// objective and the constraints are asked at the same x) and the best feasible
// point seen, kept in case the solver stops early or ends infeasible.
struct SolveContext {
  const PlannerProblem* problem = nullptr;
  int n = 0;                // decision variables 3N
  int m = 0;                // constraints N
  double tolerance = 0.01;  // accepted constraint violation
  NlpEvaluation eval;
  std::vector<double> x, grad, jac;  // cache at x
  bool cached = false;
  int evaluations = 0;
  std::vector<double> best_x;
  double best_cost = HUGE_VAL;
  std::string error;
};

// Evaluates everything at x unless the cache already holds it.
void ensure_evaluated(SolveContext& ctx, const double* x) {
  if (ctx.cached && std::memcmp(ctx.x.data(), x, sizeof(double) * ctx.n) == 0) return;
  std::copy(x, x + ctx.n, ctx.x.begin());
  evaluate_nlp(*ctx.problem, x, ctx.eval, ctx.grad.data(), ctx.jac.data());
  ctx.cached = true;
  ++ctx.evaluations;
  double violation = 0.0;
  for (int i = 0; i < ctx.m; ++i) violation = std::max(violation, ctx.eval.risk[i] - ctx.problem->bound);
  if (violation <= ctx.tolerance && ctx.eval.cost < ctx.best_cost) {
    ctx.best_cost = ctx.eval.cost;
    ctx.best_x.assign(x, x + ctx.n);
  }
}

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto& ctx = *static_cast<SolveContext*>(data);
  try {
    ensure_evaluated(ctx, x);
    if (grad != nullptr) std::copy(ctx.grad.begin(), ctx.grad.end(), grad);
    return ctx.eval.cost;
  } catch (const std::exception& e) {
    ctx.error = e.what();
    (void)n;
    return HUGE_VAL;
  }
}

void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  auto& ctx = *static_cast<SolveContext*>(data);
  try {
    ensure_evaluated(ctx, x);
    for (unsigned i = 0; i < m; ++i) result[i] = ctx.eval.risk[i] - ctx.problem->bound;
    if (grad != nullptr) std::copy(ctx.jac.begin(), ctx.jac.end(), grad);
  } catch (const std::exception& e) {
    ctx.error = e.what();
    std::fill(result, result + m, HUGE_VAL);
    (void)n;
  }
}

nlopt::algorithm nlopt_algorithm(PlannerAlgorithm a) {
  switch (a) {
    case PlannerAlgorithm::slsqp: return nlopt::LD_SLSQP;
    case PlannerAlgorithm::mma: return nlopt::LD_MMA;
    case PlannerAlgorithm::ccsaq: return nlopt::LD_CCSAQ;
    case PlannerAlgorithm::sqp: break;    // not NLopt: replan() calls run_sqp
    case PlannerAlgorithm::ipopt: break;  // not NLopt: replan() calls run_ipopt
  }
  return nlopt::LD_SLSQP;
}

// Runs NLopt from x; returns its result code (negative on error), never throws.
int run_nlopt(const PlannerOptions& o, SolveContext& ctx, std::vector<double>& x, double& fx,
              std::string& message) {
  try {
    nlopt::opt opt(nlopt_algorithm(o.algorithm), static_cast<unsigned>(ctx.n));
    opt.set_lower_bounds(-1.0);
    opt.set_upper_bounds(1.0);
    opt.set_min_objective(objective, &ctx);
    opt.add_inequality_mconstraint(constraints, &ctx,
                                   std::vector<double>(ctx.m, 0.1 * o.constraint_tolerance));
    if (o.ftol_rel > 0.0) opt.set_ftol_rel(o.ftol_rel);
    if (o.xtol_rel > 0.0) opt.set_xtol_rel(o.xtol_rel);
    opt.set_maxeval(o.max_evaluations);
    if (o.max_time_ms > 0.0) opt.set_maxtime(o.max_time_ms / 1000.0);
    return static_cast<int>(opt.optimize(x, fx));
  } catch (const nlopt::roundoff_limited& e) {
    message = e.what();
    return static_cast<int>(nlopt::ROUNDOFF_LIMITED);
  } catch (const nlopt::forced_stop& e) {
    message = e.what();
    return static_cast<int>(nlopt::FORCED_STOP);
  } catch (const std::invalid_argument& e) {
    message = e.what();
    return static_cast<int>(nlopt::INVALID_ARGS);
  } catch (const std::bad_alloc& e) {
    message = e.what();
    return static_cast<int>(nlopt::OUT_OF_MEMORY);
  } catch (const std::exception& e) {
    message = e.what();
    return static_cast<int>(nlopt::FAILURE);
  }
}

// Runs the SQP backend from x (PlannerAlgorithm::sqp); never throws. Returns
// false when it threw (x is then the warm start); `clean` when it converged,
// `broke` when its QP failed.
bool run_sqp(const PlannerProblem& problem, std::vector<double>& x, ReplanSummary& summary, bool& clean,
             bool& broke) {
  try {
    const SqpSummary s = solve_replan_sqp(problem, problem.params->planner, x);
    summary.evaluations = s.evaluations;
    summary.message = s.brief_report();
    clean = s.termination == SqpTermination::converged;
    broke = s.termination == SqpTermination::qp_failure;
    return true;
  } catch (const std::exception& e) {
    summary.message = e.what();
    clean = false;
    broke = true;
    return false;
  }
}

// Runs the IPOPT backend from x (PlannerAlgorithm::ipopt); never throws. `clean`
// when IPOPT reported Solve_Succeeded; `broke` when it reported any status but
// success or an acceptable level at a feasible point, or an error status: any
// failure is counted (MODEL 3.4), none falls back to an earlier iterate.
void run_ipopt(const PlannerProblem& problem, std::vector<double>& x, ReplanSummary& summary, bool& clean,
               bool& broke) {
  try {
    const IpoptSummary s = solve_replan_ipopt(problem, problem.params->planner, x);
    summary.evaluations = s.f_evaluations + s.derivative_evaluations;
    summary.message = s.brief_report();
    clean = s.status == 0;
    const bool feasible = s.max_violation <= problem.params->planner.constraint_tolerance;
    broke = !s.success() && (feasible || s.status <= -3);  // -3 and below: IPOPT's error statuses
  } catch (const std::exception& e) {
    summary.message = e.what();
    clean = false;
    broke = true;
  }
}

}  // namespace

std::string_view to_string(ReplanTermination t) {
  switch (t) {
    case ReplanTermination::converged: return "converged";
    case ReplanTermination::accepted: return "accepted";
    case ReplanTermination::infeasible: return "infeasible";
    case ReplanTermination::solver_error: return "solver_error";
  }
  return "unknown";
}

// Long because the forward roll-out, the risk of each belief point and their
// exact forward sensitivities share the per-step state; split, they would
// recompute it (this is the replan's inner loop).
void evaluate_nlp(const PlannerProblem& pb, const double* z, NlpEvaluation& out, double* g, double* jac) {
  const CeiParams& p = *pb.params;
  const int n = p.belief_points();
  const int nz = 3 * n;
  const double h = 1.0 / p.planning_frequency_hz;
  const double al = p.limits.max_lon_acc_mps2, at = p.limits.max_lat_acc_mps2,
               aw = p.limits.max_angular_acc_radps2;
  const double c_range = p.comfortable_range_m;
  const bool sens = g != nullptr || jac != nullptr;
  out.states.resize(n + 1);
  out.step_costs.resize(n);
  out.collision.resize(n);
  out.side.resize(n);
  out.risk.resize(n);
  out.states[0] = pb.start;
  out.cost = 0.0;
  // dx[3j+k], dy[3j+k]: sensitivities of the current x, y to z[3j+k] (j < i).
  std::vector<double> dx(sens ? nz : 0, 0.0), dy(sens ? nz : 0, 0.0);
  std::vector<double> q_vl(n), q_vt(n), q_psi(n);  // cost partials at state i+1
  // Twice each cost weight: the slopes of the squared terms (MODEL 3.4).
  const double two_speed = 2.0 * p.cost_speed_weight, two_lateral = 2.0 * p.cost_lateral_weight,
               two_backward = 2.0 * p.cost_backward_weight, two_heading = 2.0 * p.cost_heading_weight;
  const double two_lon = 2.0 * p.cost_input_lon_weight, two_lat = 2.0 * p.cost_input_lat_weight,
               two_omega = 2.0 * p.cost_input_omega_weight;
  if (jac != nullptr) std::fill(jac, jac + static_cast<size_t>(n) * nz, 0.0);
  for (int i = 0; i < n; ++i) {
    const PedestrianState& s = out.states[i];
    const double* u = z + 3 * i;
    const PedestrianState next = step_pedestrian(s, {u[0], u[1], u[2]}, p.limits, h);
    if (sens) {
      const double c = std::cos(s.psi), sn = std::sin(s.psi);
      const double step_x = next.x - s.x, step_y = next.y - s.y;
      for (int j = 0; j < i; ++j) {
        const double k_psi = aw * h * h * (i - j - 0.5);  // d psi_i / d u_omega_j
        dx[3 * j] += c * h * al * h;
        dx[3 * j + 1] -= sn * h * at * h;
        dx[3 * j + 2] -= step_y * k_psi;
        dy[3 * j] += sn * h * al * h;
        dy[3 * j + 1] += c * h * at * h;
        dy[3 * j + 2] += step_x * k_psi;
      }
      dx[3 * i] = 0.5 * al * c * h * h;
      dx[3 * i + 1] = -0.5 * at * sn * h * h;
      dx[3 * i + 2] = 0.0;
      dy[3 * i] = 0.5 * al * sn * h * h;
      dy[3 * i + 1] = 0.5 * at * c * h * h;
      dy[3 * i + 2] = 0.0;
    }
    out.states[i + 1] = next;
    // Cost of step i: state terms at x_{i+1}, input terms of u_i (MODEL 3.4).
    const auto [f, df] = backward_factor(p, next.v_lon);  // (1 - g) v_lon and its slope
    const double dv = next.v_lon - p.preferred_speed_mps;
    const double dpsi = next.psi - p.preferred_heading_rad;
    out.step_costs[i] = p.cost_speed_weight * dv * dv + p.cost_lateral_weight * next.v_lat * next.v_lat +
                        p.cost_backward_weight * f * f + p.cost_heading_weight * dpsi * dpsi +
                        p.cost_input_omega_weight * u[2] * u[2] + p.cost_input_lon_weight * u[0] * u[0] +
                        p.cost_input_lat_weight * u[1] * u[1];
    out.cost += out.step_costs[i];
    q_vl[i] = two_speed * dv + two_backward * f * df;
    q_vt[i] = two_lateral * next.v_lat;
    q_psi[i] = two_heading * dpsi;
    // Risk constraint i at x_{i+1}, t_{i+1} (MODEL 3.4).
    double dpx = 0.0, dpy = 0.0, dsx = 0.0;
    out.collision[i] = collision_probability_grad((*pb.belief)[i], next.x, next.y, c_range, &dpx, &dpy);
    out.side[i] = side_risk_grad(p, pb.width_m, next.x, (i + 1) * h, &dsx);
    out.risk[i] = out.collision[i] + out.side[i];
    if (jac != nullptr) {
      double* row = jac + static_cast<size_t>(i) * nz;
      const double ax = dpx + dsx;
      for (int k = 0; k < 3 * (i + 1); ++k) row[k] = ax * dx[k] + dpy * dy[k];
    }
  }
  if (g == nullptr) return;
  // Velocities and heading are linear in the inputs: suffix sums give the gradient.
  double s_vl = 0.0, s_vt = 0.0, s_psi = 0.0, s_ipsi = 0.0;
  for (int j = n - 1; j >= 0; --j) {
    s_vl += q_vl[j];
    s_vt += q_vt[j];
    s_psi += q_psi[j];
    s_ipsi += q_psi[j] * j;
    g[3 * j] = two_lon * z[3 * j] + al * h * s_vl;
    g[3 * j + 1] = two_lat * z[3 * j + 1] + at * h * s_vt;
    g[3 * j + 2] = two_omega * z[3 * j + 2] + aw * h * h * (s_ipsi - (j - 0.5) * s_psi);
  }
}

std::string failure_kind(const ReplanSummary& summary) {
  const std::string& m = summary.message;
  const auto colon = m.find(':');
  const std::string head = colon == std::string::npos || colon > 60 ? "" : m.substr(0, colon);
  return std::string(to_string(summary.termination)) + (head.empty() ? "" : ", " + head);
}

void replan_restart_point(int k, int steps, int n, double* z) {
  std::fill(z, z + 3 * n, 0.0);
  for (int i = 0; i < std::min(steps, n) && k >= 2; ++i) {
    if (k == 2) z[3 * i] = -1.0;
    else z[3 * i + 1] = k == 3 ? 1.0 : -1.0;
  }
}

void ReplanShadow::add(const ReplanSummary& main, double main_offset_m, const ReplanSummary& shadow,
                       double shadow_offset_m, double warm_offset_m, double strategy_threshold_m,
                       int pedestrian_side) {
  const auto side = [&](double offset) {
    return offset < -strategy_threshold_m ? 0 : offset > strategy_threshold_m ? 2 : 1;
  };
  const std::lock_guard<std::mutex> lock(mutex);
  ++solves;
  const bool a = main.success(), b = shadow.success();
  if (a && b) {
    ++both_ok;
    const int a_side = side(main_offset_m), b_side = side(shadow_offset_m), warm = side(warm_offset_m);
    ++sides[a_side][b_side];
    if (warm != 1) {
      ++warm_on_side;
      crosses[0] += a_side == 2 - warm;
      crosses[1] += b_side == 2 - warm;
    }
    if (pedestrian_side != 0) {
      const int other = pedestrian_side < 0 ? 2 : 0;  // the sides' index of the opposite side
      ++pedestrian_on_side;
      switches[0] += a_side == other;
      switches[1] += b_side == other;
    }
    // Relative to the larger magnitude, plus a floor: costs near 0 compare absolutely.
    const double scale = 0.01 * std::max({std::abs(main.cost), std::abs(shadow.cost), 1e-6});
    main_cheaper += main.cost < shadow.cost - scale;
    shadow_cheaper += shadow.cost < main.cost - scale;
  } else if (a) {
    ++main_only;
    ++shadow_failures[failure_kind(shadow)];
  } else if (b) {
    ++shadow_only;
    ++main_failures[failure_kind(main)];
  } else {
    ++neither;
  }
}

namespace {

// Mean lateral offset [m] of the planning points of controls z from the start
// (the side of a plan as ReplanShadow counts it).
double plan_offset(const PlannerProblem& problem, const double* z) {
  NlpEvaluation eval;
  evaluate_nlp(problem, z, eval);
  double sum = 0.0;
  for (std::size_t i = 1; i < eval.states.size(); ++i) sum += eval.states[i].x;
  return sum / static_cast<double>(eval.states.size() - 1) - problem.start.x;
}

// The offset (plan_offset) of an action plan, read at its planning points.
double action_plan_offset(const PlannerProblem& problem, double dt_s, const ActionPlan& plan) {
  const int n = problem.params->belief_points(), ratio = problem.params->steps_per_plan_point(dt_s);
  std::vector<double> z(3 * n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) z[3 * i + k] = plan(i * ratio, k);
  return plan_offset(problem, z.data());
}

// The shadow solve of a replan (ReplanShadow): the same problem and warm start
// with the shadow's backend and no shadow of its own; returns its summary and
// its plan's offset (0 when it failed).
std::pair<ReplanSummary, double> shadow_replan(const PlannerProblem& problem, double dt_s,
                                               const ActionPlan& warm_start) {
  CeiParams params = *problem.params;
  params.planner.algorithm = params.planner.shadow->algorithm;
  params.planner.shadow = nullptr;
  PlannerProblem copy = problem;
  copy.params = &params;
  ActionPlan plan;
  const ReplanSummary summary = replan(copy, dt_s, warm_start, plan);
  if (!summary.success()) return {summary, 0.0};
  return {summary, action_plan_offset(problem, dt_s, plan)};
}

}  // namespace

// Long because it holds what every backend shares, in order: the warm start,
// the dispatch, our own re-check of the constraints at the returned point and
// the choice between that point, the best feasible one and the fallback. The
// solvers themselves live in their own files.
ReplanSummary replan(const PlannerProblem& problem, double dt_s, const ActionPlan& warm_start,
                     ActionPlan& plan) {
  ReplanShadow* const shadow = problem.params->planner.shadow;
  const auto [shadow_summary, shadow_offset] =
      shadow != nullptr ? shadow_replan(problem, dt_s, warm_start) : std::pair<ReplanSummary, double>{};
  const auto t0 = std::chrono::steady_clock::now();
  const CeiParams& p = *problem.params;
  const int n = p.belief_points();
  const int ratio = p.steps_per_plan_point(dt_s);
  SolveContext ctx;
  ctx.problem = &problem;
  ctx.n = 3 * n;
  ctx.m = n;
  ctx.tolerance = p.planner.constraint_tolerance;
  if (p.planner.algorithm != PlannerAlgorithm::sqp) {  // the NLopt callbacks' buffers
    ctx.x.resize(ctx.n);
    ctx.grad.resize(ctx.n);
    ctx.jac.resize(static_cast<size_t>(ctx.n) * ctx.m);
  }
  // Warm start: the current plan's rows 0, R, 2R, ... clipped to the bounds.
  std::vector<double> x(ctx.n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) x[3 * i + k] = std::clamp(warm_start(i * ratio, k), -1.0, 1.0);

  ReplanSummary summary;
  const bool sqp = p.planner.algorithm == PlannerAlgorithm::sqp;
  const bool ipopt = p.planner.algorithm == PlannerAlgorithm::ipopt;
  bool sqp_ok = true, sqp_clean = false, sqp_broke = false;
  bool ipopt_clean = false, ipopt_broke = false;
  if (sqp) {
    sqp_ok = run_sqp(problem, x, summary, sqp_clean, sqp_broke);
  } else if (ipopt) {
    run_ipopt(problem, x, summary, ipopt_clean, ipopt_broke);
  } else {
    double fx = 0.0;
    summary.nlopt_result = run_nlopt(p.planner, ctx, x, fx, summary.message);
    if (!ctx.error.empty()) summary.message = ctx.error;
    summary.evaluations = ctx.evaluations;
  }

  // Re-check the constraints at the returned point ourselves (NLopt < 2.9's
  // SLSQP can report success at an infeasible point).
  NlpEvaluation final_eval;
  evaluate_nlp(problem, x.data(), final_eval);
  double violation = 0.0;
  for (int i = 0; i < n; ++i) violation = std::max(violation, final_eval.risk[i] - problem.bound);
  const bool hard_error = sqp     ? !sqp_ok
                          : ipopt ? ipopt_broke
                                  : summary.nlopt_result < 0 &&
                                        summary.nlopt_result != static_cast<int>(nlopt::ROUNDOFF_LIMITED) &&
                                        summary.nlopt_result != static_cast<int>(nlopt::FORCED_STOP);
  const std::vector<double>* chosen = nullptr;
  if (!hard_error && std::isfinite(final_eval.cost) && violation <= ctx.tolerance) {
    chosen = &x;
    summary.cost = final_eval.cost;
    summary.max_violation = violation;
    const bool clean = sqp     ? sqp_clean
                       : ipopt ? ipopt_clean
                               : summary.nlopt_result > 0 &&
                                     summary.nlopt_result != static_cast<int>(nlopt::MAXEVAL_REACHED) &&
                                     summary.nlopt_result != static_cast<int>(nlopt::MAXTIME_REACHED);
    summary.termination = clean ? ReplanTermination::converged : ReplanTermination::accepted;
  } else if (!ctx.best_x.empty()) {
    chosen = &ctx.best_x;  // best feasible point seen before the solver stopped
    summary.cost = ctx.best_cost;
    summary.termination = ReplanTermination::accepted;
  } else {
    summary.cost = final_eval.cost;
    summary.max_violation = violation;
    summary.termination =
        hard_error || sqp_broke ? ReplanTermination::solver_error : ReplanTermination::infeasible;
  }
  if (chosen != nullptr) {
    plan.resize(static_cast<Eigen::Index>(n) * ratio, 3);
    for (int i = 0; i < n; ++i)
      for (int r = 0; r < ratio; ++r)
        for (int k = 0; k < 3; ++k) plan(i * ratio + r, k) = (*chosen)[3 * i + k];
  }
  summary.wall_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  if (shadow != nullptr)
    shadow->add(summary, chosen != nullptr ? plan_offset(problem, chosen->data()) : 0.0, shadow_summary,
                shadow_offset, action_plan_offset(problem, dt_s, warm_start), p.strategy_threshold_m,
                problem.side);
  return summary;
}

}  // namespace salsa
