#include "salsa/agents/dense_qp.hpp"
#include "salsa/core/clock.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Cholesky>

#include "salsa/core/validate.hpp"

namespace salsa {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Working data of one Goldfarb-Idnani solve. Constraints are numbered as in
// DenseQpSolution::active and written n_id' x >= b_id internally: row i has
// normal -C_i, the lower bound of x_k normal e_k, the upper bound -e_k.
// The memory lives in a DenseQpWorkspace: J (n x n) is L^-T times the
// accumulated rotations (J J' = H^-1), R (capacity >= q, square) is upper
// triangular in its first q columns (entries outside are never read),
// row_norm holds |C_i|.
struct GiWork : DenseQpWorkspace {
  const DenseQpProblem* pb = nullptr;
  int n = 0, m = 0;
  double r_norm = 1.0;     // largest |R_jj| so far (dependence test of add)
  double objective = 0.0;  // 0.5 x'Hx + g'x, updated along the steps
  int iterations = 0;
};

// Exchanges the buffers of a and b (O(1) swaps, no copies).
void swap_buffers(DenseQpWorkspace& a, DenseQpWorkspace& b) {
  a.J.swap(b.J);
  a.R.swap(b.R);
  a.x.swap(b.x);
  a.d.swap(b.d);
  a.z.swap(b.z);
  a.r.swap(b.r);
  a.row_norm.swap(b.row_norm);
  a.active.swap(b.active);
  a.u.swap(b.u);
  a.in_active.swap(b.in_active);
}

bool has_lower(const GiWork& w, int k) { return w.pb->lower.size() > 0 && w.pb->lower[k] > -kInf; }
bool has_upper(const GiWork& w, int k) { return w.pb->upper.size() > 0 && w.pb->upper[k] < kInf; }

// Slack n_id' x - b_id of constraint id (>= 0: met).
double slack(const GiWork& w, int id) {
  if (id < w.m) return w.pb->upper_rhs[id] - w.pb->constraints.row(id).dot(w.x);
  const int k = id - w.m;
  if (k < w.n) return w.x[k] - w.pb->lower[k];
  return w.pb->upper[k - w.n] - w.x[k - w.n];
}

// d = J' n_id.
void project_normal(GiWork& w, int id) {
  if (id < w.m) {
    w.d.noalias() = -(w.J.transpose() * w.pb->constraints.row(id).transpose());
  } else if (id < w.m + w.n) {
    w.d = w.J.row(id - w.m).transpose();
  } else {
    w.d = -w.J.row(id - w.m - w.n).transpose();
  }
}

// The most violated inactive constraint (by slack / |normal|), or -1.
int most_violated(GiWork& w, double tolerance, double& slack_out) {
  int best = -1;
  double worst = -tolerance;
  if (w.m > 0) w.r.noalias() = w.pb->constraints * w.x;  // w.r is free between steps
  for (int i = 0; i < w.m; ++i) {
    if (w.in_active[i]) continue;
    const double s = w.pb->upper_rhs[i] - w.r[i];
    if (s / w.row_norm[i] < worst) {
      worst = s / w.row_norm[i];
      best = i;
      slack_out = s;
    }
  }
  for (int k = 0; k < w.n; ++k) {
    const double lo = has_lower(w, k) && !w.in_active[w.m + k] ? w.x[k] - w.pb->lower[k] : 0.0;
    const double up = has_upper(w, k) && !w.in_active[w.m + w.n + k] ? w.pb->upper[k] - w.x[k] : 0.0;
    if (lo < worst) {
      worst = lo;
      best = w.m + k;
      slack_out = lo;
    }
    if (up < worst) {
      worst = up;
      best = w.m + w.n + k;
      slack_out = up;
    }
  }
  return best;
}

// Applies the reflection [c s; s -c] to columns j and j+1 of J (c >= 0).
void reflect_columns(Eigen::MatrixXd& J, int j, double c, double s) {
  auto a = J.col(j);
  auto b = J.col(j + 1);
  for (Eigen::Index k = 0; k < J.rows(); ++k) {
    const double t1 = a[k], t2 = b[k];
    a[k] = c * t1 + s * t2;
    b[k] = s * t1 - c * t2;
  }
}

// Adds constraint id (whose J' n is in w.d) to the active set: rotates d's
// tail into d[q] (and J alike) and appends d's head as R's new column.
bool add_constraint(GiWork& w, int id, double multiplier) {
  const int q = static_cast<int>(w.active.size());
  for (int j = w.n - 1; j >= q + 1; --j) {
    double cc = w.d[j - 1], ss = w.d[j];
    const double h = std::sqrt(cc * cc + ss * ss);
    if (h == 0.0) continue;
    w.d[j] = 0.0;
    cc /= h;
    ss /= h;
    if (cc < 0.0) {
      cc = -cc;
      ss = -ss;
      w.d[j - 1] = -h;
    } else {
      w.d[j - 1] = h;
    }
    reflect_columns(w.J, j - 1, cc, ss);
  }
  if (q + 1 > w.R.cols()) {
    const int capacity = std::min(w.n, 2 * static_cast<int>(w.R.cols()));
    w.R.conservativeResize(capacity, capacity);
  }
  w.R.col(q).head(q + 1) = w.d.head(q + 1);
  if (std::abs(w.d[q]) <= std::numeric_limits<double>::epsilon() * w.r_norm) return false;
  w.r_norm = std::max(w.r_norm, std::abs(w.d[q]));
  w.active.push_back(id);
  w.u.push_back(multiplier);
  w.in_active[id] = 1;
  return true;
}

// Removes the active constraint at position l and restores R's triangle with
// rotations applied to J's columns.
void drop_constraint(GiWork& w, int l) {
  const int q = static_cast<int>(w.active.size());
  w.in_active[w.active[l]] = 0;
  w.active.erase(w.active.begin() + l);
  w.u.erase(w.u.begin() + l);
  for (int i = l; i < q - 1; ++i) w.R.col(i).head(i + 2) = w.R.col(i + 1).head(i + 2);
  w.R.col(q - 1).setZero();
  const int nq = q - 1;
  for (int j = l; j < nq; ++j) {
    double cc = w.R(j, j), ss = w.R(j + 1, j);
    const double h = std::sqrt(cc * cc + ss * ss);
    if (h == 0.0) continue;
    cc /= h;
    ss /= h;
    w.R(j + 1, j) = 0.0;
    if (cc < 0.0) {
      w.R(j, j) = -h;
      cc = -cc;
      ss = -ss;
    } else {
      w.R(j, j) = h;
    }
    const double xny = ss / (1.0 + cc);
    for (int k = j + 1; k < nq; ++k) {
      const double t1 = w.R(j, k), t2 = w.R(j + 1, k);
      w.R(j, k) = t1 * cc + t2 * ss;
      w.R(j + 1, k) = xny * (t1 + w.R(j, k)) - t2;
    }
    reflect_columns(w.J, j, cc, ss);
  }
}

// The Hessian blocks cover each variable exactly once.
bool blocks_partition(const DenseQpProblem& pb) {
  std::vector<char> seen(pb.gradient.size(), 0);
  for (const DenseQpHessianBlock& b : pb.hessian_blocks) {
    const Eigen::Index k = static_cast<Eigen::Index>(b.index.size());
    if (b.inverse_factor.rows() != k || b.inverse_factor.cols() != k) return false;
    for (int i : b.index) {
      if (i < 0 || i >= pb.gradient.size() || seen[i]) return false;
      seen[i] = 1;
    }
  }
  return std::all_of(seen.begin(), seen.end(), [](char c) { return c != 0; });
}

// The sizes and bounds make sense.
bool check_input(const DenseQpProblem& pb, std::string& message) {
  const Eigen::Index n = pb.gradient.size();
  if ((pb.hessian.rows() != n || pb.hessian.cols() != n) &&
      !(pb.hessian.size() == 0 && !pb.hessian_blocks.empty())) {
    message = "hessian must be n x n with n = gradient.size()";
  } else if (pb.constraints.rows() > 0 && pb.constraints.cols() != n) {
    message = "constraints must have n columns";
  } else if (pb.constraints.rows() != pb.upper_rhs.size()) {
    message = "upper_rhs must have one entry per constraint row";
  } else if (!pb.hessian_blocks.empty() && !blocks_partition(pb)) {
    message = "hessian_blocks must cover every variable once with k x k factors";
  } else if ((pb.lower.size() != 0 && pb.lower.size() != n) ||
             (pb.upper.size() != 0 && pb.upper.size() != n)) {
    message = "lower and upper must be empty or have n entries";
  } else if (!pb.gradient.allFinite() || !pb.constraints.allFinite() || !pb.upper_rhs.allFinite()) {
    message = "gradient, constraints and upper_rhs must be finite";
  } else {
    for (Eigen::Index k = 0; k < pb.lower.size() && pb.upper.size() > 0; ++k)
      if (!(pb.lower[k] <= pb.upper[k])) {
        message = "lower[" + std::to_string(k) + "] > upper[" + std::to_string(k) + "]";
        return false;
      }
    return true;
  }
  return false;
}

// Factorises H, sets J = L^-T and the unconstrained minimiser.
bool start_work(const DenseQpProblem& pb, GiWork& w) {
  w.pb = &pb;
  w.n = static_cast<int>(pb.gradient.size());
  w.m = static_cast<int>(pb.constraints.rows());
  if (!pb.hessian_blocks.empty()) {
    w.J.setZero(w.n, w.n);
    for (const DenseQpHessianBlock& b : pb.hessian_blocks) w.J(b.index, b.index) = b.inverse_factor;
  } else {
    const Eigen::LLT<Eigen::MatrixXd> llt(pb.hessian);
    if (llt.info() != Eigen::Success) return false;
    w.J = Eigen::MatrixXd::Identity(w.n, w.n);
    llt.matrixU().solveInPlace<Eigen::OnTheRight>(w.J);  // J = U^-1 = L^-T
    if (!w.J.allFinite()) return false;
  }
  const int capacity = std::min(w.n, 16);  // R grows on demand (add_constraint)
  if (w.R.rows() < capacity) w.R.resize(capacity, capacity);
  w.d.noalias() = w.J.transpose() * pb.gradient;
  w.x.noalias() = -(w.J * w.d);
  w.objective = -0.5 * w.d.squaredNorm();
  w.row_norm.resize(w.m);
  for (int i = 0; i < w.m; ++i) w.row_norm[i] = std::max(pb.constraints.row(i).norm(), 1e-300);
  w.active.clear();
  w.u.clear();
  w.in_active.assign(w.m + 2 * w.n, 0);
  w.r_norm = 1.0;
  return true;
}

enum class StepResult { added, infeasible, failed, limit };

// Makes constraint p (slack s_p < 0) active: dual partial steps drop blocking
// constraints until a full primal step reaches it (Goldfarb-Idnani step 2).
StepResult enforce_constraint(GiWork& w, int p, double s_p, const DenseQpOptions& o) {
  double u_p = 0.0;
  for (;;) {
    if (w.iterations >= o.max_iterations) return StepResult::limit;
    const int q = static_cast<int>(w.active.size());
    project_normal(w, p);
    const double d2 = w.d.tail(w.n - q).squaredNorm();
    const bool dependent = d2 <= o.dependence_tolerance * w.d.squaredNorm();
    w.z.noalias() = w.J.rightCols(w.n - q) * w.d.tail(w.n - q);
    w.r = w.R.topLeftCorner(q, q).triangularView<Eigen::Upper>().solve(w.d.head(q));
    double t1 = kInf;
    int l = -1;
    for (int k = 0; k < q; ++k)
      if (w.r[k] > 0.0 && w.u[k] / w.r[k] < t1) {
        t1 = w.u[k] / w.r[k];
        l = k;
      }
    const double t2 = dependent ? kInf : std::max(0.0, -s_p / d2);
    if (t1 == kInf && t2 == kInf) return StepResult::infeasible;
    const double t = std::min(t1, t2);
    if (t2 < kInf) {
      w.x += t * w.z;
      w.objective += t * d2 * (0.5 * t + u_p);
    }
    for (int k = 0; k < q; ++k) w.u[k] -= t * w.r[k];
    u_p += t;
    ++w.iterations;
    if (t2 <= t1) return add_constraint(w, p, u_p) ? StepResult::added : StepResult::failed;
    drop_constraint(w, l);
    s_p = slack(w, p);
  }
}

// Copies x, the multipliers and the active set into the solution.
void write_solution(const GiWork& w, DenseQpSolution& s) {
  s.x = w.x;
  s.row_multipliers = Eigen::VectorXd::Zero(w.m);
  s.bound_multipliers = Eigen::VectorXd::Zero(w.n);
  s.active = w.active;
  for (size_t k = 0; k < w.active.size(); ++k) {
    const int id = w.active[k];
    if (id < w.m) s.row_multipliers[id] = w.u[k];
    else if (id < w.m + w.n) s.bound_multipliers[id - w.m] = -w.u[k];
    else s.bound_multipliers[id - w.m - w.n] = w.u[k];
  }
}

}  // namespace

bool DenseQpOptions::is_valid(std::string* error) const {
  SALSA_OPTION_GT(DenseQpOptions, feasibility_tolerance, 0.0);
  SALSA_OPTION_GT(DenseQpOptions, dependence_tolerance, 0.0);
  SALSA_OPTION_GE(DenseQpOptions, max_iterations, 1);
  return true;
}

std::string_view to_string(DenseQpTermination t) {
  switch (t) {
    case DenseQpTermination::optimal: return "optimal";
    case DenseQpTermination::infeasible: return "infeasible";
    case DenseQpTermination::iteration_limit: return "iteration_limit";
    case DenseQpTermination::not_positive_definite: return "not_positive_definite";
    case DenseQpTermination::numerical_failure: return "numerical_failure";
    case DenseQpTermination::invalid_input: return "invalid_input";
  }
  return "unknown";
}

std::string DenseQpSummary::brief_report() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "dense QP %s: %d iterations, %d active, objective %.6g, %.0f us",
                std::string(to_string(termination)).c_str(), iterations, active, objective, wall_s * 1e6);
  return buf + (message.empty() ? std::string() : " (" + message + ")");
}

DenseQpSummary solve_dense_qp(const DenseQpProblem& pb, const DenseQpOptions& o, DenseQpSolution& solution,
                              DenseQpWorkspace* workspace) {
  const auto t0 = std::chrono::steady_clock::now();
  DenseQpSummary s;
  GiWork w;
  if (workspace != nullptr) swap_buffers(w, *workspace);
  if (!check_input(pb, s.message)) {
    s.termination = DenseQpTermination::invalid_input;
  } else if (!start_work(pb, w)) {
    s.termination = DenseQpTermination::not_positive_definite;
    s.message = "the Cholesky factorisation of the hessian failed";
  } else {
    s.termination = DenseQpTermination::optimal;
    for (;;) {
      double s_p = 0.0;
      const int p = most_violated(w, o.feasibility_tolerance, s_p);
      if (p < 0) break;
      const StepResult r = enforce_constraint(w, p, s_p, o);
      if (r == StepResult::added) continue;
      s.termination = r == StepResult::infeasible ? DenseQpTermination::infeasible
                      : r == StepResult::limit    ? DenseQpTermination::iteration_limit
                                                  : DenseQpTermination::numerical_failure;
      s.message = r == StepResult::infeasible ? "no point meets every constraint"
                  : r == StepResult::limit    ? "raise DenseQpOptions::max_iterations"
                                              : "dependent constraint in the update of R";
      break;
    }
    write_solution(w, solution);
    s.iterations = w.iterations;
    s.active = static_cast<int>(w.active.size());
    s.objective =
        pb.hessian.size() > 0 ? 0.5 * w.x.dot(pb.hessian * w.x) + pb.gradient.dot(w.x) : w.objective;
  }
  if (workspace != nullptr) swap_buffers(w, *workspace);
  if (s.termination == DenseQpTermination::invalid_input ||
      s.termination == DenseQpTermination::not_positive_definite) {
    solution.x = Eigen::VectorXd::Zero(pb.gradient.size());
    solution.row_multipliers = Eigen::VectorXd::Zero(pb.constraints.rows());
    solution.bound_multipliers = Eigen::VectorXd::Zero(pb.gradient.size());
    solution.active.clear();
  }
  s.wall_s = seconds_since(t0);
  return s;
}

}  // namespace salsa
