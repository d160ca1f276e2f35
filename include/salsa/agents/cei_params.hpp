// Parameters of the Communication-Enabled Interaction pedestrian (MODEL 3).
#pragma once

#include <string>

#include "salsa/world/pedestrian_dynamics.hpp"

namespace salsa {

// Algorithms the replan may use (all gradient-based, constrained): NLopt's
// LD_SLSQP, LD_MMA, LD_CCSAQ, salsa's own SQP, or IPOPT with the exact
// Lagrangian Hessian, the original model's solver (docs/planner.md; only in
// builds that found IPOPT: ipopt_available()).
enum class PlannerAlgorithm { slsqp, mma, ccsaq, sqp, ipopt };

// IPOPT's barrier parameter update (its option mu_strategy).
enum class IpoptMuStrategy { monotone, adaptive };

// The IPOPT backend of the replan (PlannerAlgorithm::ipopt, docs/planner.md);
// set up as the original model sets it up. PlannerOptions::constraint_tolerance
// is IPOPT's constr_viol_tol; max_evaluations and the NLopt tolerances do not apply.
struct IpoptOptions {
  int max_iterations = 3000;  // [-] IPOPT max_iter (the original's 3000, MODEL 3.4)
  IpoptMuStrategy mu_strategy =
      IpoptMuStrategy::monotone;  // [-] mu_strategy (IPOPT's default, the original's)
  int mumps_mem_percent = 10;     // [%] MUMPS workspace beyond its estimate (IPOPT's default 1000;
                                  //     10: the same results, 25% less CPU, docs/planner.md)
  int mumps_pivot_order = 7;      // [-] MUMPS ordering ICNTL(7): 0 AMD, 2 AMF, 5 METIS, 6 QAMD, 7 automatic
  int mumps_scaling = 77;         // [-] MUMPS scaling ICNTL(8): 0 none, 77 automatic (IPOPT's mumps_scaling)
  int restarts = 0;               // [-] 0..4: after a failed solve, IPOPT again from the SQP's restart points
                                  //     (replan_restart_point, SqpOptions::restart_steps) until one succeeds;
                                  //     0 is the original model (a diagnostic of docs/planner.md section 7)

  bool is_valid(std::string* error) const;
};

// The SQP backend of the replan (PlannerAlgorithm::sqp, docs/planner.md).
struct SqpOptions {
  int max_iterations = 40;            // [-] SQP iterations (QP solves) per replan
  double feasibility_fraction = 0.1;  // [-] converged needs max violation <= this * constraint_tolerance
  double step_tolerance = 1e-3;       // [-] converged when the step's max |du| is below this
  double reduction_tolerance = 1e-4;  // [-] ... or the predicted merit decrease is below this * (1 + |cost|)
  double initial_penalty = 100.0;     // [-] rho: weight of the max violation in the merit function
  double max_penalty = 1e6;           // [-] rho is raised (x penalty_increase) up to this
  double penalty_increase = 10.0;     // [-] factor on rho when the QP needs its elastic slack
  double slack_hessian = 1.0;         // [-] quadratic weight of the elastic slack in the QP (> 0)
  double armijo = 1e-4;               // [-] sufficient-decrease fraction of the predicted reduction
  double backtrack = 0.5;             // [-] line-search step factor
  double min_step = 1e-3;             // [-] smallest line-search step before giving up
  bool second_order_correction = true;  // [-] retry a rejected full step with a corrected QP
  int qp_max_iterations = 500;          // [-] active-set changes per QP
  int stall_iterations = 3;             // [-] stop an infeasible solve after this many iterations
                                        //     at max_penalty without a 1% lower violation
  int restarts = 4;                     // [-] extra starts when nothing feasible was found (0..4):
                                        //     zero inputs, brake, sidestep left, sidestep right
  int restart_steps = 4;                // [-] planning steps of full input of a manoeuvre start

  bool is_valid(std::string* error) const;
};

struct ReplanShadow;

// The replanning optimisation (MODEL 3.4).
struct PlannerOptions {
  PlannerAlgorithm algorithm = PlannerAlgorithm::sqp;  // [-] replan solver; sqp: 45x faster than LD_SLSQP and
                                                       // converges (docs/planner.md)
  double constraint_tolerance = 0.01;  // [-] allowed violation of a risk constraint (MODEL 3.4)
  double ftol_rel = 1e-6;              // [-] NLopt relative objective tolerance; 0: off
  double xtol_rel = 1e-6;              // [-] NLopt relative step tolerance; 0: off
  int max_evaluations = 200;           // [-] NLopt evaluation limit per replan
  double max_time_ms = 0.0;            // [ms] wall limit per replan; 0: none
  SqpOptions sqp;                      // used when algorithm == sqp (ftol/xtol are NLopt's)
  IpoptOptions ipopt;                  // used when algorithm == ipopt
  ReplanShadow* shadow = nullptr;      // diagnostics only (bench-fidelity): also solve every replan with
                                       // another backend and tally both outcomes (cei_planner.hpp)

  bool is_valid(std::string* error) const;
};

// Every number of the CEI pedestrian; defaults are MODEL 3.
struct CeiParams {
  double risk_threshold = 0.65;        // [-] theta: replan when risk_before exceeds it (MODEL 3)
  double time_horizon_s = 7.0;         // [s] T, planning and belief horizon (MODEL 3)
  double planning_frequency_hz = 4.0;  // [Hz] belief points and planner steps per second (MODEL 3)
  double preferred_speed_mps = 1.3;    // [m/s] v* (MODEL 3)
  double preferred_heading_rad = 1.5707963267948966;  // [rad] psi*, the start heading (MODEL 3)
  double comfortable_range_m = 0.3;                   // [m] c (MODEL 3)
  double expected_lateral_acc = 0.2;                  // [m/s^2] a_e of the keep-heading component (MODEL 3.2)
  double cultural_bias = 1.0;               // [-] b: > 1 expects the other to pass on the right (MODEL 3.2)
  double ego_effect_weight = 0.5;           // [-] the 0.5 in the passing-side weights (MODEL 3.2)
  double heading_weight = 0.5;              // [-] weight of the keep-heading component (MODEL 3.2)
  double side_risk_steepness = 10.0;        // [1/m] tanh slope of the side risk (MODEL 3.3)
  double side_risk_margin_m = 0.15;         // [m] edge margin of the side risk (MODEL 3.3)
  double perception_gain = 0.1;             // [-] kappa, filter gain per simulation step (MODEL 3.1)
  double perception_noise_scale = 0.03;     // [1/sqrt(s)] noise sd = this * sqrt(dt) (MODEL 3.1)
  bool perception_noise = true;             // [-] false switches the perception noise off (tests)
  double initial_replan_bound = 1.0;        // [-] risk bound of the first plan (MODEL 3.4)
  double replan_bound_factor = 0.75;        // [-] bound = this * theta after risk_before > theta
  double failed_replan_bound_factor = 0.9;  // [-] bound = this * theta after a failed replan
  int braking_rows = 10;                    // [-] rows of the braking plan (0.5 s at 50 ms, MODEL 3.4)
  double braking_gain = 2.0;                // [1/s] braking input = -gain * velocity / max acceleration
  double strategy_threshold_m = 0.2;        // [m] |mean(plan x) - x| that names a side (MODEL 4)
  // The replan cost (MODEL 3.4), summed over the planning steps i: state terms at x_{i+1},
  // input terms of u_i. Every backend (NLopt, SQP, IPOPT) minimises this one cost.
  double cost_speed_weight = 1.0;    // [s^2/m^2] weight of (v_lon - v*)^2 (MODEL 3.4)
  double cost_lateral_weight = 2.0;  // [s^2/m^2] weight of v_lat^2 (MODEL 3.4)
  double cost_backward_weight =
      100.0;  // [s^2/m^2] weight of ((1 - g) v_lon)^2, the walking-backwards penalty (MODEL 3.4)
  double cost_heading_weight = 5.0;      // [1/rad^2] weight of (psi - psi*)^2 (MODEL 3.4)
  double cost_input_lon_weight = 1.0;    // [-] weight of u_lon^2 (MODEL 3.4)
  double cost_input_lat_weight = 1.0;    // [-] weight of u_lat^2 (MODEL 3.4)
  double cost_input_omega_weight = 1.0;  // [-] weight of u_omega^2 (MODEL 3.4)
  double cost_gate_steepness = 100.0;    // [s/m] k of the gate g = 1/2 + tanh(k v_lon)/2 (MODEL 3.4)
  PedestrianLimits limits;               // input scaling of the trunk model (MODEL 2)
  PlannerOptions planner;                // the replanning optimisation (MODEL 3.4)

  bool is_valid(std::string* error) const;
  // Number of belief points and planner steps N = T * f [-] (28).
  int belief_points() const;
  // Simulation steps per planning step R = 1/(f dt) [-] (5).
  int steps_per_plan_point(double dt_s) const;
  // Rows of the action plan P = N R [-] (140).
  int plan_rows(double dt_s) const;
};

}  // namespace salsa
