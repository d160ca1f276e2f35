#include "salsa/agents/cei_sqp.hpp"
#include "salsa/core/clock.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Cholesky>

#include "salsa/agents/dense_qp.hpp"

namespace salsa {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Weights of (v_lon_{i+1})^2 in the Gauss-Newton model of the cost: 2 w_speed
// from w_speed (v - v*)^2 and 2 w_backward f'^2 from w_backward f^2, f = (1 - g) v
// (MODEL 3.4; the weights are CeiParams::cost_*).
std::vector<double> lon_weights(const CeiParams& p, const NlpEvaluation& eval) {
  const int n = p.belief_points();
  const double two_speed = 2.0 * p.cost_speed_weight, two_backward = 2.0 * p.cost_backward_weight;
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) {
    const double df = backward_factor(p, eval.states[i + 1].v_lon).df;
    w[i] = two_speed + two_backward * df * df;
  }
  return w;
}

// Block of input channel k (0 lon, 1 lat, 2 omega) of the Gauss-Newton cost
// Hessian (N x N): velocities and heading are linear in the inputs, so each
// block is sum_i weight_i a_i a_i' + 2 w_input I with a_i = d state_{i+1} / d u.
Eigen::MatrixXd channel_block(const CeiParams& p, int k, const std::vector<double>& w_lon) {
  const int n = p.belief_points();
  const double h = 1.0 / p.planning_frequency_hz;
  const double kl = p.limits.max_lon_acc_mps2 * h, kt = p.limits.max_lat_acc_mps2 * h,
               kw = p.limits.max_angular_acc_radps2 * h * h;
  const double input_weights[3] = {p.cost_input_lon_weight, p.cost_input_lat_weight,
                                   p.cost_input_omega_weight};
  const double two_input = 2.0 * input_weights[k];
  std::vector<double> suffix(n + 1, 0.0);  // sum_{i >= j} w_lon[i]
  for (int i = n - 1; i >= 0; --i) suffix[i] = suffix[i + 1] + w_lon[i];
  Eigen::MatrixXd b(n, n);
  for (int j = 0; j < n; ++j) {
    for (int l = j; l < n; ++l) {
      double v = 0.0;
      if (k == 0) {
        v = kl * kl * suffix[l];  // d v_lon_{i+1} / d u_lon_j = kl for i >= j
      } else if (k == 1) {
        v = 2.0 * p.cost_lateral_weight * kt * kt * (n - l);  // d v_lat / d u_lat = kt
      } else {
        double s_psi = 0.0;  // d psi_{i+1} / d u_omega_j = kw (i - j + 1/2) for i >= j
        for (int i = l; i < n; ++i) s_psi += (i - j + 0.5) * (i - l + 0.5);
        v = 2.0 * p.cost_heading_weight * kw * kw * s_psi;  // of w_heading (psi - psi*)^2
      }
      b(j, l) = b(l, j) = v;
    }
    b(j, j) += two_input;  // w_input u^2
  }
  return b;
}

// L^-T of a positive definite block (J with J J' = block^-1).
Eigen::MatrixXd inverse_factor(const Eigen::MatrixXd& block) {
  const Eigen::LLT<Eigen::MatrixXd> llt(block);
  Eigen::MatrixXd j = Eigen::MatrixXd::Identity(block.rows(), block.cols());
  llt.matrixU().solveInPlace<Eigen::OnTheRight>(j);
  return j;
}

// One evaluated point of the NLP.
struct Point {
  Eigen::VectorXd z;       // (3N) controls
  NlpEvaluation eval;      // cost, states, risks
  Eigen::VectorXd grad;    // (3N) cost gradient
  RowMatrix jac;           // (N x 3N) risk Jacobian
  double violation = 0.0;  // max(0, max_i risk_i - bound)
};

// The state of one solve.
struct Sqp {
  const PlannerProblem* pb = nullptr;
  const PlannerOptions* o = nullptr;
  int n = 0, m = 0;  // 3N controls, N constraints
  double rho = 0.0;  // penalty
  SteadyClock::time_point start;
  SqpSummary summary;
  DenseQpProblem qp;  // (3N + 1) variables: the step and the elastic slack
  DenseQpSolution sol;
  DenseQpOptions qp_options;
  DenseQpWorkspace qp_work;                            // reused by every QP of the solve
  Eigen::MatrixXd blocks[3];                           // Gauss-Newton Hessian block per input channel (N x N)
  std::vector<double> w_lon;                           // the weights the lon block was built with
  Eigen::VectorXd best_feasible_z, least_violating_z;  // fallbacks of an unconverged solve
  double best_feasible_cost = kInf, best_feasible_violation = kInf;
  double least_violation = kInf, least_violating_cost = kInf;
};

void evaluate(Sqp& s, Point& p) {
  p.grad.resize(s.n);
  p.jac.resize(s.m, s.n);
  evaluate_nlp(*s.pb, p.z.data(), p.eval, p.grad.data(), p.jac.data());
  ++s.summary.evaluations;
  double v = 0.0;
  for (int i = 0; i < s.m; ++i) v = std::max(v, p.eval.risk[i] - s.pb->bound);
  p.violation = std::isfinite(p.eval.cost) ? v : kInf;
  if (!std::isfinite(p.eval.cost) || !std::isfinite(v)) return;
  if (v <= s.o->constraint_tolerance && p.eval.cost < s.best_feasible_cost) {
    s.best_feasible_cost = p.eval.cost;
    s.best_feasible_violation = v;
    s.best_feasible_z = p.z;
  }
  if (v < s.least_violation) {
    s.least_violation = v;
    s.least_violating_cost = p.eval.cost;
    s.least_violating_z = p.z;
  }
}

// Penalty of a max violation v: rho v + mu v^2 / 2 (exact: its slope at 0 is rho).
double penalty(const Sqp& s, double v) { return s.rho * v + 0.5 * s.o->sqp.slack_hessian * v * v; }

double merit(const Sqp& s, const Point& p) { return p.eval.cost + penalty(s, p.violation); }

// The QP's Hessian by blocks: the three channel blocks (z_{3j+k}, j < N) and
// the slack. The lat and omega blocks are constant; the lon block follows v_lon.
void update_hessian(Sqp& s, const Point& p) {
  const CeiParams& params = *s.pb->params;
  std::vector<double> w = lon_weights(params, p.eval);
  std::vector<DenseQpHessianBlock>& qb = s.qp.hessian_blocks;
  const bool fresh = qb.empty();
  if (!fresh && w == s.w_lon) return;  // unchanged since the last QP
  if (fresh) {
    qb.resize(4);
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < s.m; ++j) qb[k].index.push_back(3 * j + k);
    qb[3].index = {s.n};
    qb[3].inverse_factor = Eigen::MatrixXd::Constant(1, 1, 1.0 / std::sqrt(s.o->sqp.slack_hessian));
  }
  for (int k = 0; k < (fresh ? 3 : 1); ++k) {
    s.blocks[k] = channel_block(params, k, w);
    qb[k].inverse_factor = inverse_factor(s.blocks[k]);
  }
  s.w_lon = std::move(w);
}

// d' H d with H the Gauss-Newton cost Hessian of the last QP.
double hessian_quadratic(const Sqp& s, const Eigen::VectorXd& d) {
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::VectorXd dk = d(Eigen::seqN(k, s.m, 3));
    sum += dk.dot(s.blocks[k] * dk);
  }
  return sum;
}

// The QP of the step from p: min 0.5 d'Hd + g'd + rho t + mu t^2 / 2 subject to
// risk_i + J_i d - t <= bound, -1 <= z + d <= 1, t >= 0.
void build_qp(Sqp& s, const Point& p) {
  const int n = s.n;
  DenseQpProblem& qp = s.qp;
  update_hessian(s, p);
  qp.gradient.resize(n + 1);
  qp.gradient.head(n) = p.grad;
  qp.gradient[n] = s.rho;
  qp.constraints.resize(s.m, n + 1);
  qp.constraints.leftCols(n) = p.jac;
  qp.constraints.col(n).setConstant(-1.0);
  qp.upper_rhs.resize(s.m);
  for (int i = 0; i < s.m; ++i) qp.upper_rhs[i] = s.pb->bound - p.eval.risk[i];
  qp.lower.resize(n + 1);
  qp.upper.resize(n + 1);
  qp.lower.head(n) = -1.0 - p.z.array();
  qp.upper.head(n) = 1.0 - p.z.array();
  qp.lower[n] = 0.0;
  qp.upper[n] = kInf;
}

// Solves the current QP into s.sol; false (with the message) when it fails.
bool solve_qp(Sqp& s) {
  const DenseQpSummary r = solve_dense_qp(s.qp, s.qp_options, s.sol, &s.qp_work);
  ++s.summary.qp_solves;
  s.summary.qp_iterations += r.iterations;
  if (r.optimal()) return true;
  s.summary.message = r.brief_report();
  return false;
}

// The step from p; raises rho once (and re-solves) when the QP needs its slack.
bool solve_step(Sqp& s, const Point& p) {
  build_qp(s, p);
  if (!solve_qp(s)) return false;
  const SqpOptions& o = s.o->sqp;
  const double slack_tol = 0.01 * o.feasibility_fraction * s.o->constraint_tolerance;
  if (s.sol.x[s.n] > slack_tol && s.rho < o.max_penalty) {
    s.rho = std::min(s.rho * o.penalty_increase, o.max_penalty);
    s.qp.gradient[s.n] = s.rho;
    return solve_qp(s);
  }
  return true;
}

// Max violation of the linearised constraints after step d from p.
double linear_violation(const Sqp& s, const Point& p, const Eigen::VectorXd& d) {
  const Eigen::VectorXd r = p.jac * d;
  double v = 0.0;
  for (int i = 0; i < s.m; ++i) v = std::max(v, p.eval.risk[i] + r[i] - s.pb->bound);
  return v;
}

// Decrease of the merit model m(d) = f + g'd + d'Hd/2 + penalty(linear violation).
double predicted_reduction(const Sqp& s, const Point& p, const Eigen::VectorXd& d) {
  const double model = p.grad.dot(d) + 0.5 * hessian_quadratic(s, d);
  return -model + penalty(s, p.violation) - penalty(s, linear_violation(s, p, d));
}

bool out_of_budget(Sqp& s) {
  if (s.summary.evaluations >= s.o->max_evaluations) {
    s.summary.termination = SqpTermination::evaluation_limit;
    return true;
  }
  const double ms = std::chrono::duration<double, std::milli>(SteadyClock::now() - s.start).count();
  if (s.o->max_time_ms > 0.0 && ms >= s.o->max_time_ms) {
    s.summary.termination = SqpTermination::time_limit;
    return true;
  }
  return false;
}

// Second-order correction of a rejected full step d: the same QP with the
// constraints shifted by their curvature along d (risk(z+d) - risk(z) - J d).
bool correct_step(Sqp& s, const Point& p, const Point& full, const Eigen::VectorXd& d,
                  Eigen::VectorXd& corrected) {
  const Eigen::VectorXd jd = p.jac * d;
  for (int i = 0; i < s.m; ++i) s.qp.upper_rhs[i] = s.pb->bound - full.eval.risk[i] + jd[i];
  const bool ok = solve_qp(s);
  if (ok) corrected = s.sol.x.head(s.n);
  for (int i = 0; i < s.m; ++i) s.qp.upper_rhs[i] = s.pb->bound - p.eval.risk[i];
  return ok;
}

// Backtracking line search on the merit function from p along d (with one
// second-order correction of the full step); the accepted point goes to trial.
bool line_search(Sqp& s, const Point& p, const Eigen::VectorXd& d, double pred, Point& trial) {
  const SqpOptions& o = s.o->sqp;
  const double phi0 = merit(s, p);
  for (double alpha = 1.0; alpha >= o.min_step; alpha *= o.backtrack) {
    if (out_of_budget(s)) return false;
    trial.z = (p.z + alpha * d).cwiseMax(-1.0).cwiseMin(1.0);  // the QP meets the box to 1e-9
    evaluate(s, trial);
    if (merit(s, trial) <= phi0 - o.armijo * alpha * pred) return true;
    if (alpha == 1.0 && o.second_order_correction && !out_of_budget(s)) {
      Eigen::VectorXd dc;
      if (!correct_step(s, p, trial, d, dc)) continue;
      trial.z = (p.z + dc).cwiseMax(-1.0).cwiseMin(1.0);
      evaluate(s, trial);
      if (merit(s, trial) <= phi0 - o.armijo * pred) {
        ++s.summary.second_order_corrections;
        return true;
      }
    }
  }
  if (s.summary.termination != SqpTermination::evaluation_limit &&
      s.summary.termination != SqpTermination::time_limit)
    s.summary.termination = SqpTermination::line_search_failed;
  return false;
}

// The SQP iterations from cur; returns true when converged at cur.
bool iterate(Sqp& s, Point& cur) {
  const SqpOptions& o = s.o->sqp;
  const double target = o.feasibility_fraction * s.o->constraint_tolerance;
  Point trial;
  s.summary.termination = SqpTermination::iteration_limit;
  int stalled = 0;  // iterations at max_penalty without a 1% decrease of the violation
  for (int it = 0; it < o.max_iterations; ++it) {
    if (out_of_budget(s)) return false;
    if (stalled >= o.stall_iterations) {
      s.summary.termination = SqpTermination::stalled;
      return false;
    }
    if (!solve_step(s, cur)) {
      s.summary.termination = SqpTermination::qp_failure;
      return false;
    }
    ++s.summary.iterations;
    const Eigen::VectorXd d = s.sol.x.head(s.n);
    const double step = d.cwiseAbs().maxCoeff();
    const double pred = predicted_reduction(s, cur, d);
    const double scale = 1.0 + std::abs(cur.eval.cost);
    if (cur.violation <= target && (step <= o.step_tolerance || pred <= o.reduction_tolerance * scale)) {
      s.summary.termination = SqpTermination::converged;
      return true;
    }
    if (!(pred > 1e-12 * (1.0 + std::abs(merit(s, cur))))) {
      const bool done = cur.violation <= target;
      s.summary.termination = done ? SqpTermination::converged : SqpTermination::stationary;
      return done;
    }
    if (!line_search(s, cur, d, pred, trial)) return false;
    const bool stall =
        cur.violation > target && s.rho >= o.max_penalty && trial.violation > 0.99 * cur.violation;
    stalled = stall ? stalled + 1 : 0;
    std::swap(cur, trial);
  }
  return false;
}

}  // namespace

std::string_view to_string(SqpTermination t) {
  switch (t) {
    case SqpTermination::converged: return "converged";
    case SqpTermination::iteration_limit: return "iteration_limit";
    case SqpTermination::evaluation_limit: return "evaluation_limit";
    case SqpTermination::time_limit: return "time_limit";
    case SqpTermination::line_search_failed: return "line_search_failed";
    case SqpTermination::stationary: return "stationary";
    case SqpTermination::stalled: return "stalled";
    case SqpTermination::qp_failure: return "qp_failure";
  }
  return "unknown";
}

std::string SqpSummary::brief_report() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "SQP %s: %d iterations, %d evaluations, %d QPs (%d changes), %d corrections, "
                "%d restarts, cost %.6g, violation %.3g, rho %.3g, %.0f us",
                std::string(to_string(termination)).c_str(), iterations, evaluations, qp_solves,
                qp_iterations, second_order_corrections, restarts, cost, max_violation, penalty,
                wall_s * 1e6);
  return buf + (message.empty() ? std::string() : " (" + message + ")");
}

void replan_cost_hessian(const PlannerProblem& pb, const NlpEvaluation& eval, Eigen::MatrixXd& hess) {
  const CeiParams& p = *pb.params;
  const int n = p.belief_points();
  const std::vector<double> w = lon_weights(p, eval);
  hess.setZero(3 * n, 3 * n);
  for (int k = 0; k < 3; ++k) {
    const Eigen::MatrixXd block = channel_block(p, k, w);
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < n; ++l) hess(3 * j + k, 3 * l + k) = block(j, l);
  }
}

SqpSummary solve_replan_sqp(const PlannerProblem& problem, const PlannerOptions& options,
                            std::vector<double>& z) {
  Sqp s;
  s.start = SteadyClock::now();
  s.pb = &problem;
  s.o = &options;
  s.m = problem.params->belief_points();
  s.n = 3 * s.m;
  s.qp_options.max_iterations = options.sqp.qp_max_iterations;
  Point cur;
  bool converged = false;
  for (int k = 0; k <= options.sqp.restarts && !converged; ++k) {
    if (k > 0 && (s.best_feasible_z.size() > 0 || out_of_budget(s))) break;
    if (k == 0) {
      cur.z = Eigen::Map<const Eigen::VectorXd>(z.data(), s.n).cwiseMax(-1.0).cwiseMin(1.0);
    } else {  // walk on, brake, sidestep left, right
      cur.z.resize(s.n);
      replan_restart_point(k, options.sqp.restart_steps, s.m, cur.z.data());
    }
    s.summary.restarts = k;
    s.rho = options.sqp.initial_penalty;
    evaluate(s, cur);
    converged = std::isfinite(cur.violation) && iterate(s, cur);
  }
  const Eigen::VectorXd* chosen = &cur.z;
  s.summary.cost = cur.eval.cost;
  s.summary.max_violation = cur.violation;
  if (!converged && s.best_feasible_z.size() > 0) {
    chosen = &s.best_feasible_z;
    s.summary.cost = s.best_feasible_cost;
    s.summary.max_violation = s.best_feasible_violation;
  } else if (!converged && s.least_violating_z.size() > 0) {
    chosen = &s.least_violating_z;
    s.summary.cost = s.least_violating_cost;
    s.summary.max_violation = s.least_violation;
  }
  std::copy(chosen->data(), chosen->data() + s.n, z.begin());
  s.summary.feasible = s.summary.max_violation <= options.constraint_tolerance;
  s.summary.penalty = s.rho;
  s.summary.wall_s = seconds_since(s.start);
  return s.summary;
}

}  // namespace salsa
