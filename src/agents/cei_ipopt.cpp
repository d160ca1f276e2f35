#include "salsa/agents/cei_ipopt.hpp"
#include "salsa/core/clock.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <mutex>

#ifdef SALSA_HAVE_IPOPT
#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <IpTimingStatistics.hpp>
#endif

namespace salsa {

namespace {

// Adds obj_factor times the exact cost Hessian (MODEL 3.4) at the states of
// `eval`. Velocities and heading are linear in the inputs, so each channel's
// block is sum_i c_i a_i a_i' + 2 input I, a_i = d state_{i+1} / d u and c_i
// the second derivative of step i's cost in that state (docs/planner.md).
void add_cost_hessian(const CeiParams& p, const NlpEvaluation& eval, double obj_factor,
                      Eigen::MatrixXd& hess) {
  const int n = p.belief_points();
  const double h = 1.0 / p.planning_frequency_hz;
  const double kl = p.limits.max_lon_acc_mps2 * h, kt = p.limits.max_lat_acc_mps2 * h,
               kw = p.limits.max_angular_acc_radps2 * h * h;
  std::vector<double> suffix(n + 1, 0.0);  // sum_{i >= j} d^2 cost_i / d v_lon_{i+1}^2
  for (int i = n - 1; i >= 0; --i) {
    const double v = eval.states[i + 1].v_lon, k = p.cost_gate_steepness, th = std::tanh(k * v);
    const auto [f, df] = backward_factor(p, v);  // (1 - g) v and its slope
    const double d2f = k * (1.0 - th * th) * (k * v * th - 1.0);
    suffix[i] =
        suffix[i + 1] + 2.0 * p.cost_speed_weight + 2.0 * p.cost_backward_weight * (df * df + f * d2f);
  }
  for (int j = 0; j < n; ++j) {
    for (int l = j; l < n; ++l) {  // max(j, l) = l
      double s_psi = 0.0;          // sum_{i >= l} (d psi_{i+1}/d u_omega_j)(d psi_{i+1}/d u_omega_l) / kw^2
      for (int i = l; i < n; ++i) s_psi += (i - j + 0.5) * (i - l + 0.5);
      const double lon = kl * kl * suffix[l];
      const double lat = 2.0 * p.cost_lateral_weight * kt * kt * (n - l);
      const double omega = 2.0 * p.cost_heading_weight * kw * kw * s_psi;
      hess(3 * j, 3 * l) += obj_factor * lon;
      hess(3 * j + 1, 3 * l + 1) += obj_factor * lat;
      hess(3 * j + 2, 3 * l + 2) += obj_factor * omega;
      if (l != j) {
        hess(3 * l, 3 * j) += obj_factor * lon;
        hess(3 * l + 1, 3 * j + 1) += obj_factor * lat;
        hess(3 * l + 2, 3 * j + 2) += obj_factor * omega;
      }
    }
    const double input_weight[3] = {p.cost_input_lon_weight, p.cost_input_lat_weight,
                                    p.cost_input_omega_weight};
    for (int c = 0; c < 3; ++c) hess(3 * j + c, 3 * j + c) += obj_factor * 2.0 * input_weight[c];
  }
}

// Position derivatives of risk_i = P_i + S_i at state i+1: gradient and
// Hessian in (x, y).
struct RiskCurvature {
  double rx = 0.0, ry = 0.0;               // d risk / d x, d y
  double rxx = 0.0, rxy = 0.0, ryy = 0.0;  // second derivatives
};

std::vector<RiskCurvature> risk_curvatures(const PlannerProblem& pb, const NlpEvaluation& eval) {
  const CeiParams& p = *pb.params;
  const int n = p.belief_points();
  const double h = 1.0 / p.planning_frequency_hz;
  std::vector<RiskCurvature> out(n);
  for (int i = 0; i < n; ++i) {
    const PedestrianState& s = eval.states[i + 1];
    double g[2], hp[3], sx = 0.0, sxx = 0.0;
    collision_probability_hessian((*pb.belief)[i], s.x, s.y, p.comfortable_range_m, g, hp);
    side_risk_hessian(p, pb.width_m, s.x, (i + 1) * h, &sx, &sxx);
    out[i] = {g[0] + sx, g[1], hp[0] + sxx, hp[1], hp[2]};
  }
  return out;
}

// Adds sum_i lambda_i (Hessian of risk_i). With X_k = x_{k+1} - x_k =
// A_k cos psi_k - B_k sin psi_k (A_k, B_k, psi_k linear in z: the longitudinal
// and lateral displacement and the heading of step k), and Y_k likewise,
//   d^2 risk_i = J_i' D^2 r_i J_i + sum_{k <= i} (r_x HessX_k + r_y HessY_k),
// J_i the (2 x 3N) position Jacobian at state i+1; the second sum, summed
// over i, weighs each step k with the suffix sums of lambda_i r_x and r_y.
void add_risk_hessian(const PlannerProblem& pb, const NlpEvaluation& eval, const double* lambda,
                      Eigen::MatrixXd& hess) {
  const CeiParams& p = *pb.params;
  const int n = p.belief_points(), nz = 3 * n;
  const double h = 1.0 / p.planning_frequency_hz;
  const double ka = p.limits.max_lon_acc_mps2 * h * h, kb = p.limits.max_lat_acc_mps2 * h * h,
               kw = p.limits.max_angular_acc_radps2 * h * h;
  const std::vector<RiskCurvature> rc = risk_curvatures(pb, eval);
  std::vector<double> cx(n + 1, 0.0), cy(n + 1, 0.0);  // suffix sums of lambda_i r_x, r_y
  for (int i = n - 1; i >= 0; --i) {
    cx[i] = cx[i + 1] + lambda[i] * rc[i].rx;
    cy[i] = cy[i + 1] + lambda[i] * rc[i].ry;
  }
  Eigen::Matrix<double, Eigen::Dynamic, 2> pos = Eigen::Matrix<double, Eigen::Dynamic, 2>::Zero(nz, 2);
  std::vector<double> a(n), b(n), q(n);  // d A_k / d u_lon_j, d B_k / d u_lat_j, d psi_k / d u_omega_j
  for (int k = 0; k < n; ++k) {
    const PedestrianState& s = eval.states[k];
    const double c = std::cos(s.psi), sn = std::sin(s.psi);
    const double X = eval.states[k + 1].x - s.x, Y = eval.states[k + 1].y - s.y;
    for (int j = 0; j < k; ++j) {
      a[j] = ka;
      b[j] = kb;
      q[j] = kw * (k - j - 0.5);
    }
    a[k] = 0.5 * ka;
    b[k] = 0.5 * kb;
    q[k] = 0.0;
    for (int j = 0; j <= k; ++j) {  // the position Jacobian of state k+1
      pos(3 * j, 0) += c * a[j];
      pos(3 * j + 1, 0) -= sn * b[j];
      pos(3 * j + 2, 0) -= Y * q[j];
      pos(3 * j, 1) += sn * a[j];
      pos(3 * j + 1, 1) += c * b[j];
      pos(3 * j + 2, 1) += X * q[j];
    }
    const int m = 3 * (k + 1);
    if (lambda[k] != 0.0) {
      Eigen::Matrix2d d2;
      d2 << rc[k].rxx, rc[k].rxy, rc[k].rxy, rc[k].ryy;
      hess.topLeftCorner(m, m).noalias() += pos.topRows(m) * (lambda[k] * d2) * pos.topRows(m).transpose();
    }
    // Curvature of step k's displacement: cross terms heading x (lon, lat), and heading x heading.
    const double alpha = -cx[k] * sn + cy[k] * c, beta = -cx[k] * c - cy[k] * sn,
                 gamma = -(cx[k] * X + cy[k] * Y);
    for (int l = 0; l < k; ++l) {
      for (int j = 0; j <= k; ++j) {
        const double lon = alpha * a[j] * q[l], lat = beta * b[j] * q[l];
        hess(3 * j, 3 * l + 2) += lon;
        hess(3 * l + 2, 3 * j) += lon;
        hess(3 * j + 1, 3 * l + 2) += lat;
        hess(3 * l + 2, 3 * j + 1) += lat;
      }
      for (int j = 0; j < k; ++j) hess(3 * j + 2, 3 * l + 2) += gamma * q[j] * q[l];
    }
  }
}

}  // namespace

void replan_lagrangian_hessian(const PlannerProblem& problem, const double* z, double obj_factor,
                               const double* lambda, Eigen::MatrixXd& hessian) {
  const int nz = 3 * problem.params->belief_points();
  NlpEvaluation eval;
  evaluate_nlp(problem, z, eval);
  hessian.setZero(nz, nz);
  add_cost_hessian(*problem.params, eval, obj_factor, hessian);
  add_risk_hessian(problem, eval, lambda, hessian);
}

bool IpoptSummary::success() const { return status == 0 || status == 1; }

std::string IpoptSummary::brief_report() const {
  char buf[320];
  std::snprintf(buf, sizeof(buf),
                "IPOPT %s: %d iterations, %d evaluations (%d with derivatives, %d Hessians), cost %.6g, "
                "violation %.3g, %.0f us (evaluations %.0f us, Hessians %.0f us, linear solver %.0f us)",
                status_name.c_str(), iterations, f_evaluations, derivative_evaluations, hessian_evaluations,
                cost, max_violation, wall_s * 1e6, evaluation_s * 1e6, hessian_s * 1e6,
                linear_solver_s * 1e6);
  return restarts == 0 ? std::string(buf) : std::string(buf) + ", " + std::to_string(restarts) + " restarts";
}

#ifndef SALSA_HAVE_IPOPT

bool ipopt_available() { return false; }

IpoptSummary solve_replan_ipopt(const PlannerProblem& problem, const PlannerOptions& options,
                                std::vector<double>& z) {
  (void)problem;
  (void)options;
  (void)z;
  IpoptSummary s;
  s.status_name = "no IPOPT in this build";
  return s;
}

#else

bool ipopt_available() { return true; }

namespace {

using Ipopt::Index;
using Ipopt::Number;

// The name of an IPOPT return status.
const char* status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown";
}

// The replan NLP as an IPOPT TNLP: 3N variables in [-1, 1], N constraints
// risk_i <= bound. Values and derivatives come from evaluate_nlp (cached at
// the last x); the Jacobian is stored by its lower block-triangular pattern
// (row i: columns 0 .. 3i+1), the Hessian as the dense lower triangle.
class ReplanTnlp : public Ipopt::TNLP {
 public:
  ReplanTnlp(const PlannerProblem& problem, std::vector<double>& z, IpoptSummary& summary)
      : pb_(problem),
        z_(z),
        summary_(summary),
        n_(problem.params->belief_points()),
        x_(3 * n_),
        grad_(3 * n_),
        jac_(static_cast<size_t>(3 * n_) * n_) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = 3 * n_;
    m = n_;
    nnz_jac_g = 0;
    for (int i = 0; i < n_; ++i) nnz_jac_g += 3 * i + 2;
    nnz_h_lag = n * (n + 1) / 2;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    std::fill(x_l, x_l + n, -1.0);
    std::fill(x_u, x_u + n, 1.0);
    std::fill(g_l, g_l + m, -2e19);  // no lower bound (below nlp_lower_bound_inf)
    std::fill(g_u, g_u + m, pb_.bound);
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (!init_x || init_z || init_lambda) return false;  // only the primal warm start is given
    std::copy(z_.begin(), z_.begin() + n, x);
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& obj_value) override {
    if (!evaluate(x, false)) return false;
    obj_value = eval_.cost;
    return std::isfinite(obj_value);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    if (!evaluate(x, true)) return false;
    std::copy(grad_.begin(), grad_.begin() + n, grad_f);
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    if (!evaluate(x, false)) return false;
    std::copy(eval_.risk.begin(), eval_.risk.begin() + m, g);
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* i_row, Index* j_col,
                  Number* values) override {
    const int nz = 3 * n_;
    if (values == nullptr) {
      for (int i = 0, e = 0; i < n_; ++i)
        for (int j = 0; j < 3 * i + 2; ++j, ++e) {
          i_row[e] = i;
          j_col[e] = j;
        }
      return true;
    }
    if (!evaluate(x, true)) return false;
    for (int i = 0, e = 0; i < n_; ++i)
      for (int j = 0; j < 3 * i + 2; ++j, ++e) values[e] = jac_[static_cast<size_t>(i) * nz + j];
    return true;
  }

  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool, Index,
              Index* i_row, Index* j_col, Number* values) override {
    if (values == nullptr) {
      for (int r = 0, e = 0; r < n; ++r)
        for (int c = 0; c <= r; ++c, ++e) {
          i_row[e] = r;
          j_col[e] = c;
        }
      return true;
    }
    const auto t0 = SteadyClock::now();
    try {
      replan_lagrangian_hessian(pb_, x, obj_factor, lambda, hess_);
    } catch (const std::exception&) {
      return false;
    }
    for (int r = 0, e = 0; r < n; ++r)
      for (int c = 0; c <= r; ++c, ++e) values[e] = hess_(r, c);
    ++summary_.hessian_evaluations;
    summary_.hessian_s += seconds_since(t0);
    return hess_.allFinite();
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    std::copy(x, x + n, z_.begin());
  }

 private:
  // Evaluates the NLP at x (with derivatives when asked) unless cached; false on trouble.
  bool evaluate(const Number* x, bool derivatives) {
    const int nz = 3 * n_;
    const bool same = have_values_ && std::memcmp(x_.data(), x, sizeof(double) * nz) == 0;
    if (same && (have_derivatives_ || !derivatives)) return true;
    const auto t0 = SteadyClock::now();
    try {
      std::copy(x, x + nz, x_.begin());
      have_values_ = have_derivatives_ = false;
      evaluate_nlp(pb_, x, eval_, derivatives ? grad_.data() : nullptr, derivatives ? jac_.data() : nullptr);
    } catch (const std::exception&) {
      return false;
    }
    have_values_ = true;
    have_derivatives_ = derivatives;
    ++(derivatives ? summary_.derivative_evaluations : summary_.f_evaluations);
    summary_.evaluation_s += seconds_since(t0);
    return true;
  }

  const PlannerProblem& pb_;
  std::vector<double>& z_;  // the warm start in, IPOPT's final point out
  IpoptSummary& summary_;
  int n_;                               // planning steps N
  std::vector<double> x_, grad_, jac_;  // evaluation cache at x_
  NlpEvaluation eval_;
  bool have_values_ = false, have_derivatives_ = false;
  Eigen::MatrixXd hess_;
};

// Sets IPOPT up as the original model does (MODEL 3.4), silent.
bool set_ipopt_options(Ipopt::IpoptApplication& app, const PlannerOptions& o) {
  Ipopt::OptionsList& opt = *app.Options();
  bool ok = opt.SetIntegerValue("print_level", 0) && opt.SetStringValue("sb", "yes") &&
            opt.SetIntegerValue("max_iter", o.ipopt.max_iterations) &&
            opt.SetNumericValue("constr_viol_tol", o.constraint_tolerance) &&
            opt.SetStringValue("hessian_approximation", "exact") &&
            opt.SetStringValue("mu_strategy",
                               o.ipopt.mu_strategy == IpoptMuStrategy::adaptive ? "adaptive" : "monotone") &&
            opt.SetIntegerValue("mumps_mem_percent", o.ipopt.mumps_mem_percent) &&
            opt.SetIntegerValue("mumps_pivot_order", o.ipopt.mumps_pivot_order) &&
            opt.SetIntegerValue("mumps_scaling", o.ipopt.mumps_scaling);
  if (o.max_time_ms > 0.0) ok = ok && opt.SetNumericValue("max_cpu_time", o.max_time_ms / 1000.0);
  return ok;
}

// The lock that serialises IPOPT solves process-wide. Debian's sequential MUMPS
// keeps module-level state (dmumps_load.F: concurrent solves abort with
// "Attempt to DEALLOCATE unallocated 'load_flops'"), so two threads must never
// be inside MUMPS at once. The one non-const static of src/, for that reason.
std::mutex& mumps_lock() {
  static std::mutex m;
  return m;
}

// IPOPT's time in its primal-dual (KKT) system solves of the last solve [s]:
// MUMPS plus residuals and refinement, by its own timing statistics, which
// leave out the restoration phase's solves.
double linear_solver_seconds(Ipopt::IpoptApplication& app) {
  const Ipopt::SmartPtr<Ipopt::IpoptData> data = app.IpoptDataObject();
  if (!Ipopt::IsValid(data)) return 0.0;
  return data->TimingStats().PDSystemSolverTotal().TotalWallclockTime();
}

// One IPOPT solve from z (its final point written back), its counts and times added to s.
Ipopt::ApplicationReturnStatus solve_once(const PlannerProblem& problem, const PlannerOptions& options,
                                          std::vector<double>& z, IpoptSummary& s) {
  Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
  try {
    // Held until app (and MUMPS's instance in it) is destroyed.
    const std::lock_guard<std::mutex> lock(mumps_lock());
    // No console journal: IPOPT (and MUMPS through it) prints nothing.
    const Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
    if (!set_ipopt_options(*app, options)) {
      status = Ipopt::Invalid_Option;
    } else if ((status = app->Initialize("")) == Ipopt::Solve_Succeeded) {  // "": no ipopt.opt
      const Ipopt::SmartPtr<Ipopt::TNLP> nlp = new ReplanTnlp(problem, z, s);
      status = app->OptimizeTNLP(nlp);
      const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
      if (Ipopt::IsValid(stats)) s.iterations += stats->IterationCount();
      s.linear_solver_s += linear_solver_seconds(*app);
    }
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception&) {
    status = Ipopt::NonIpopt_Exception_Thrown;
  }
  return status;
}

}  // namespace

IpoptSummary solve_replan_ipopt(const PlannerProblem& problem, const PlannerOptions& options,
                                std::vector<double>& z) {
  const auto t0 = SteadyClock::now();
  IpoptSummary s;
  Ipopt::ApplicationReturnStatus status = solve_once(problem, options, z, s);
  s.status = static_cast<int>(status);
  for (int k = 1; k <= options.ipopt.restarts && !s.success(); ++k) {
    replan_restart_point(k, options.sqp.restart_steps, problem.params->belief_points(), z.data());
    s.restarts = k;
    status = solve_once(problem, options, z, s);
    s.status = static_cast<int>(status);
  }
  s.status_name = status_name(status);
  NlpEvaluation final_eval;
  evaluate_nlp(problem, z.data(), final_eval);
  s.cost = final_eval.cost;
  for (double r : final_eval.risk) s.max_violation = std::max(s.max_violation, r - problem.bound);
  s.wall_s = seconds_since(t0);
  return s;
}

#endif

}  // namespace salsa
