// The IPOPT backend of the CEI replan (PlannerAlgorithm::ipopt, docs/planner.md):
// the original model's solver, set up as the original sets it up (exact
// Lagrangian Hessian, max_iter 3000, constr_viol_tol 0.01, MODEL 3.4). Built
// when CMake finds IPOPT (pkg-config `ipopt`); otherwise solve_replan_ipopt
// reports that the build has none.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "salsa/agents/cei_planner.hpp"

namespace salsa {

// True when this build has IPOPT (SALSA_HAVE_IPOPT).
bool ipopt_available();

// The exact Hessian of the Lagrangian  obj_factor f(z) + sum_i lambda_i risk_i(z)
// of the replan NLP at z (3N numbers; lambda has N), written into `hessian`
// (3N x 3N, symmetric, in the order of z). Exact second derivatives of the
// cost and of every risk constraint (collision and side risk through the
// positions, which are nonlinear in the heading).
void replan_lagrangian_hessian(const PlannerProblem& problem, const double* z, double obj_factor,
                               const double* lambda, Eigen::MatrixXd& hessian);

// What one IPOPT solve did.
struct IpoptSummary {
  int status = -199;        // [-] IPOPT's ApplicationReturnStatus; -199: not run (Internal_Error)
  std::string status_name;  // its name, e.g. "Solve_Succeeded"; "no IPOPT in this build" without it
  int restarts = 0;         // [-] extra starts tried (IpoptOptions::restarts); the status is the last one's
  int iterations = 0;       // [-] IPOPT iterations
  int f_evaluations = 0;    // [-] objective / constraint value evaluations (NLP evaluations)
  int derivative_evaluations = 0;  // [-] gradient / Jacobian evaluations
  int hessian_evaluations = 0;     // [-] Lagrangian Hessian evaluations
  double cost = 0.0;               // [-] objective at the returned point
  double max_violation = 0.0;      // [-] max_i (risk_i - bound), clipped at 0, at the returned point
  double wall_s = 0.0;             // [s] wall time of the whole solve (set-up included)
  double evaluation_s = 0.0;       // [s] wall time in the NLP callbacks (values, derivatives)
  double hessian_s = 0.0;          // [s] wall time in the Hessian callback
  double linear_solver_s = 0.0;    // [s] IPOPT's KKT system solves (MUMPS), restoration phases left out

  // Solve_Succeeded or Solved_To_Acceptable_Level (the statuses the replan accepts).
  bool success() const;
  // One line, e.g. "IPOPT Solve_Succeeded: 12 iterations, 14 evaluations, cost 3.2, violation 0, 2.1 ms".
  std::string brief_report() const;
};

// Solves the replan NLP with IPOPT from z (3N numbers in [-1, 1], the MODEL 3.4
// warm start) with options.ipopt and options.constraint_tolerance, and writes
// IPOPT's final point into z. With options.ipopt.restarts > 0, a failed solve
// is followed by solves from replan_restart_point 1, 2, ... until one succeeds;
// counts and times then add up over all of them. Prints nothing. Never throws
// for solver trouble (std::bad_alloc aside): failures are in the status. Solves
// are serialised process-wide (MUMPS is not thread safe), so threads do not
// speed IPOPT up.
IpoptSummary solve_replan_ipopt(const PlannerProblem& problem, const PlannerOptions& options,
                                std::vector<double>& z);

}  // namespace salsa
