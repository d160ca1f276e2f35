// A dense strictly convex QP solver: the dual active-set method of Goldfarb
// and Idnani (1983), as in quadprog / eiquadprog, written with Eigen. Used by
// the SQP backend of the CEI replan (docs/planner.md).
//
//   minimise    0.5 x' H x + g' x
//   subject to  C x <= c_upper            (m general rows)
//               lower <= x <= upper       (bounds; +-infinity: none)
//
// H must be symmetric positive definite. Bounds are handled as unit-normal
// constraints without forming them.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace salsa {

// Numbers of the active-set method.
struct DenseQpOptions {
  double feasibility_tolerance = 1e-9;  // [-] a constraint is met when slack / |normal| >= -this
  double dependence_tolerance = 1e-12;  // [-] a new normal whose share outside the active span
                                        //     (|J2' n|^2 / |J' n|^2) is below this is dependent
  int max_iterations = 1000;            // [-] cap on active-set changes (adds + drops)

  bool is_valid(std::string* error) const;
};

// A diagonal block of a block-diagonal H: the variables it covers and the
// inverse factor J_b of its submatrix (J_b J_b' = H_bb^-1, e.g. L_b^-T).
struct DenseQpHessianBlock {
  std::vector<int> index;          // (k) variables of the block
  Eigen::MatrixXd inverse_factor;  // (k x k) J_b, finite
};

// The problem data; `constraints` may have zero rows.
struct DenseQpProblem {
  Eigen::MatrixXd hessian;                          // (n x n) H, symmetric positive definite; may stay empty
                                                    // when hessian_blocks are given
  Eigen::VectorXd gradient;                         // (n) g
  Eigen::MatrixXd constraints;                      // (m x n) C
  Eigen::VectorXd upper_rhs;                        // (m) c_upper: C x <= c_upper
  Eigen::VectorXd lower;                            // (n) lower bounds, -inf allowed; empty: none
  Eigen::VectorXd upper;                            // (n) upper bounds, +inf allowed; empty: none
  std::vector<DenseQpHessianBlock> hessian_blocks;  // optional H by blocks (each variable in
                                                    // exactly one); empty: H is factorised
};

// Scratch memory of solve_dense_qp. Passing one workspace to a sequence of
// solves (an SQP loop) saves their allocations; its contents are unspecified.
struct DenseQpWorkspace {
  Eigen::MatrixXd J, R;                  // factors of the active set
  Eigen::VectorXd x, d, z, r, row_norm;  // iterate and step vectors
  std::vector<int> active;               // active constraint ids
  std::vector<double> u;                 // their multipliers
  std::vector<char> in_active;           // per constraint id
};

// How a QP solve ended.
enum class DenseQpTermination {
  optimal,                // every constraint met, multipliers >= 0: the unique minimiser
  infeasible,             // the constraints have no common point (dual unbounded)
  iteration_limit,        // max_iterations reached; x is the last dual-feasible iterate
  not_positive_definite,  // H has no Cholesky factor
  numerical_failure,      // a rank-one update of the factors broke down
  invalid_input,          // sizes do not match, or lower > upper
};
std::string_view to_string(DenseQpTermination t);

// The minimiser and its multipliers (>= 0 at an optimum).
struct DenseQpSolution {
  Eigen::VectorXd x;                  // (n) solution
  Eigen::VectorXd row_multipliers;    // (m) lambda_i of C_i x <= c_upper_i
  Eigen::VectorXd bound_multipliers;  // (n) > 0: upper bound active, < 0: lower bound active
  std::vector<int> active;            // active constraints: rows 0..m-1, lower bound of x_k
                                      // as m + k, upper bound of x_k as m + n + k
};

// What a solve did.
struct DenseQpSummary {
  DenseQpTermination termination = DenseQpTermination::invalid_input;
  std::string message;     // why it stopped, in words
  int iterations = 0;      // [-] active-set changes (adds + drops)
  int active = 0;          // [-] active constraints at the end
  double objective = 0.0;  // [-] 0.5 x' H x + g' x at the returned x (updated along the
                           //     steps when the problem has no hessian)
  double wall_s = 0.0;     // [s] wall time

  bool optimal() const { return termination == DenseQpTermination::optimal; }
  // One line, e.g. "dense QP optimal: 12 iterations, 9 active, objective -3.25, 41 us".
  std::string brief_report() const;
};

// Solves the QP; never throws for an infeasible or ill-posed problem (see
// the termination). `solution` is resized; on failure x holds the last iterate.
// `workspace` (optional) is reused scratch memory.
DenseQpSummary solve_dense_qp(const DenseQpProblem& problem, const DenseQpOptions& options,
                              DenseQpSolution& solution, DenseQpWorkspace* workspace = nullptr);

}  // namespace salsa
