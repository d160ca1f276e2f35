// The SQP backend of the CEI replan (PlannerAlgorithm::sqp, docs/planner.md):
// each iteration solves one dense QP with the Gauss-Newton Hessian of the cost
// (block-diagonal over the three input channels), the risk constraints
// linearised, one elastic slack on them and the input bounds; a line search on
// an exact max-violation penalty (with a second-order correction) globalises.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "salsa/agents/cei_planner.hpp"

namespace salsa {

// How an SQP solve ended.
enum class SqpTermination {
  converged,           // max violation <= feasibility_fraction * tolerance and a small step
  iteration_limit,     // SqpOptions::max_iterations QPs solved
  evaluation_limit,    // PlannerOptions::max_evaluations NLP evaluations used
  time_limit,          // PlannerOptions::max_time_ms passed
  line_search_failed,  // no step >= min_step decreased the merit function
  stationary,          // the QP predicts no decrease of the merit function
  stalled,             // infeasible at max_penalty and the violation no longer decreases
  qp_failure,          // the QP solver failed (numerics or its iteration cap)
};
std::string_view to_string(SqpTermination t);

// What one SQP solve did.
struct SqpSummary {
  SqpTermination termination = SqpTermination::qp_failure;
  std::string message;               // the QP solver's report on a qp_failure
  int iterations = 0;                // [-] QP steps taken (accepted or not)
  int evaluations = 0;               // [-] NLP evaluations (each with gradient and Jacobian)
  int qp_solves = 0;                 // [-] QPs solved (penalty increases and corrections included)
  int qp_iterations = 0;             // [-] active-set changes over all QPs
  int second_order_corrections = 0;  // [-] corrected steps accepted
  int restarts = 0;                  // [-] extra starting points tried (SqpOptions::restarts)
  double cost = 0.0;                 // [-] objective at the returned point
  double max_violation = 0.0;        // [-] max_i (risk_i - bound), clipped at 0, at the returned point
  double penalty = 0.0;              // [-] final rho
  bool feasible = false;             // max_violation <= PlannerOptions::constraint_tolerance
  double wall_s = 0.0;               // [s] wall time

  // One line, e.g. "SQP converged: 4 iterations, 5 evaluations, 6 QPs (31 changes), cost 3.2, violation 0,
  // 180 us".
  std::string brief_report() const;
};

// The Gauss-Newton Hessian of the replan cost at the states of `eval`
// (3N x 3N in the order of z; zero between different input channels).
void replan_cost_hessian(const PlannerProblem& problem, const NlpEvaluation& eval, Eigen::MatrixXd& hessian);

// Solves the replan NLP from z (3N numbers in [-1, 1]) with options.sqp and
// writes the chosen point into z: the last iterate when converged, else the
// cheapest iterate within constraint_tolerance, else the least violating one.
// When no iterate from z is feasible, up to SqpOptions::restarts further
// starts are tried (walking on, braking, sidestepping left and right).
// Never throws for solver trouble (std::bad_alloc aside).
SqpSummary solve_replan_sqp(const PlannerProblem& problem, const PlannerOptions& options,
                            std::vector<double>& z);

}  // namespace salsa
