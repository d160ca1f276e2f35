// The CEI pedestrian's replanning: a constrained trajectory optimisation over
// N planning steps of h = 1/f (MODEL 3.4), solved by one of the backends of
// PlannerAlgorithm: the structured SQP (cei_sqp.hpp), IPOPT (cei_ipopt.hpp) or
// NLopt's LD_SLSQP, LD_MMA and LD_CCSAQ.
#pragma once

#include <cmath>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "salsa/agents/cei_belief.hpp"
#include "salsa/agents/cei_params.hpp"
#include "salsa/agents/cei_risk.hpp"

namespace salsa {

// The planner's problem data: everything the NLP depends on besides the controls.
struct PlannerProblem {
  const CeiParams* params = nullptr;                 // the pedestrian's parameters
  double width_m = 2.5;                              // [m] sidewalk width W
  PedestrianState start;                             // current true state
  const std::vector<BeliefPoint>* belief = nullptr;  // N belief points
  double bound = 1.0;                                // [-] risk bound of every constraint
  int side =
      0;  // [-] the pedestrian's current side (PlanSide: -1 left, 0 none, 1 right); ReplanShadow's tally only
};

// The NLP at one control sequence (the golden `planner_nlp` quantities).
struct NlpEvaluation {
  std::vector<PedestrianState> states;  // (N+1) states, row 0 the start
  std::vector<double> step_costs;       // (N) cost of step i (state i+1, input i)
  double cost = 0.0;                    // sum of step costs: the objective
  std::vector<double> collision;        // (N) P_i at state i+1
  std::vector<double> side;             // (N) S at state i+1, t = (i+1) h
  std::vector<double> risk;             // (N) collision + side: constraint i is risk[i] <= bound
};

// The walking-backwards factor of the replan cost at longitudinal speed v
// (MODEL 3.4): f = (1 - g) v with the gate g = 1/2 + tanh(k v)/2, k =
// CeiParams::cost_gate_steepness, and its derivative df/dv. Every backend uses it.
struct BackwardFactor {
  double f = 0.0;   // [m/s] (1 - g) v
  double df = 0.0;  // [-] d f / d v
};
inline BackwardFactor backward_factor(const CeiParams& p, double v) {
  const double th = std::tanh(p.cost_gate_steepness * v);
  return {(0.5 - 0.5 * th) * v, (0.5 - 0.5 * th) - 0.5 * p.cost_gate_steepness * v * (1.0 - th * th)};
}

// Evaluates the NLP at controls z = (u_lon_0, u_lat_0, u_omega_0, u_lon_1, ...)
// (3N numbers). When given, fills grad_cost (3N) and jac (N x 3N, row-major:
// jac[i*3N + j] = d risk_i / d z_j), both exact (forward sensitivities).
void evaluate_nlp(const PlannerProblem& problem, const double* z, NlpEvaluation& out,
                  double* grad_cost = nullptr, double* jac = nullptr);

// Start k (1..4) of the restarts that follow a failed solve from the warm start
// (SqpOptions::restarts, IpoptOptions::restarts): 1 walks on (zero inputs), 2
// brakes (u_lon = -1), 3 and 4 sidestep to the own left and right (u_lat = +1,
// -1), the manoeuvres held for the first `steps` of the n planning steps. Writes
// the 3n controls into z.
void replan_restart_point(int k, int steps, int n, double* z);

// How a replan ended.
enum class ReplanTermination {
  converged,     // the solver reported success and the constraints hold
  accepted,      // the solver stopped early (roundoff, evaluation/time limit) at a feasible point
  infeasible,    // the best point violates a constraint by more than the tolerance
  solver_error,  // the solver threw or returned an error code
};
std::string_view to_string(ReplanTermination t);

// What one replan did.
struct ReplanSummary {
  ReplanTermination termination = ReplanTermination::solver_error;
  int nlopt_result = 0;        // [-] nlopt::result code; 0: not run
  int evaluations = 0;         // [-] objective evaluations
  double cost = 0.0;           // [-] objective at the returned point
  double max_violation = 0.0;  // [-] max_i (risk_i - bound), clipped at 0
  double wall_us = 0.0;        // [us] wall time of the solve
  std::string message;  // NLopt's exception text (slsqp/mma/ccsaq) or the SQP's / IPOPT's one-line report
  bool success() const {
    return termination == ReplanTermination::converged || termination == ReplanTermination::accepted;
  }
};

// A diagnostic of bench-fidelity (issue 11 item 4): with PlannerOptions::shadow
// set, every replan() first solves the same problem from the same warm start
// with `algorithm` (the plan it finds is thrown away), then solves it as usual,
// and tallies the two outcomes. It answers "on the problems the reference
// backend meets, how often does the other one fail where it succeeds?". Safe
// to share between threads.
struct ReplanShadow {
  PlannerAlgorithm algorithm = PlannerAlgorithm::ipopt;  // the shadow backend

  std::mutex mutex;
  long solves = 0;          // [-] replans seen
  long both_ok = 0;         // [-] both succeeded (ReplanSummary::success)
  long main_only = 0;       // [-] the backend in use succeeded, the shadow failed
  long shadow_only = 0;     // [-] the shadow succeeded, the backend in use failed
  long neither = 0;         // [-] both failed
  long main_cheaper = 0;    // [-] both succeeded, the main plan's cost is > 1 % below the shadow's
  long shadow_cheaper = 0;  // [-] both succeeded, the shadow plan's cost is > 1 % below the main's
  std::map<std::string, long> main_failures;    // shadow_only cases by the main backend's report
  std::map<std::string, long> shadow_failures;  // main_only cases by the shadow's report
  // When both succeed: sides[a][b] counts the main plan on side a and the
  // shadow's on side b (0 left, 1 none, 2 right), the side as MODEL 4 names it
  // from the mean x of the plan's N planning points against the start x.
  long sides[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  // When both succeed and the warm start (the shifted current plan) is on a side
  // (left or right): how many such replans, and how often the main [0] and the
  // shadow [1] plan the other side, i.e. propose the switch that a salsa is made of.
  long warm_on_side = 0;
  long crosses[2] = {0, 0};
  // The same against the pedestrian's own side (PlannerProblem::side, kept by
  // hysteresis): when both succeed and it is on a side, how often the main [0] and
  // the shadow [1] plan beyond the threshold on the other side, the switch that
  // update_plan_side would count.
  long pedestrian_on_side = 0;
  long switches[2] = {0, 0};

  // Adds one replan: each backend's summary and, when it succeeded, the mean
  // lateral offset [m] of its plan's planning points from the start, and the same
  // offset of the warm start.
  void add(const ReplanSummary& main, double main_offset_m, const ReplanSummary& shadow,
           double shadow_offset_m, double warm_offset_m, double strategy_threshold_m,
           int pedestrian_side = 0);
};

// The first words of a replan report that name how it ended, e.g. "SQP
// stalled" or "infeasible" (the keys of ReplanShadow's failure maps).
std::string failure_kind(const ReplanSummary& summary);

// Solves the replan from `warm_start` (the current action plan; rows 0, R, 2R,
// ... start the solver). On success writes each u_i R times into `plan`; on
// failure leaves `plan` untouched. Never throws for solver trouble.
ReplanSummary replan(const PlannerProblem& problem, double dt_s, const ActionPlan& warm_start,
                     ActionPlan& plan);

}  // namespace salsa
