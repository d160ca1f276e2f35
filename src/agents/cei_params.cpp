#include "salsa/agents/cei_params.hpp"

#include <cmath>

#include "salsa/agents/cei_ipopt.hpp"
#include "salsa/core/validate.hpp"

namespace salsa {

bool SqpOptions::is_valid(std::string* error) const {
  SALSA_OPTION_GE(SqpOptions, max_iterations, 1);
  SALSA_OPTION_GT(SqpOptions, feasibility_fraction, 0.0);
  SALSA_OPTION_LE(SqpOptions, feasibility_fraction, 1.0);
  SALSA_OPTION_GT(SqpOptions, step_tolerance, 0.0);
  SALSA_OPTION_GE(SqpOptions, reduction_tolerance, 0.0);
  SALSA_OPTION_GT(SqpOptions, initial_penalty, 0.0);
  SALSA_OPTION_GE(SqpOptions, max_penalty, initial_penalty);
  SALSA_OPTION_GT(SqpOptions, penalty_increase, 1.0);
  SALSA_OPTION_GT(SqpOptions, slack_hessian, 0.0);
  SALSA_OPTION_GT(SqpOptions, armijo, 0.0);
  SALSA_OPTION_LE(SqpOptions, armijo, 0.5);
  SALSA_OPTION_GT(SqpOptions, backtrack, 0.0);
  SALSA_OPTION_LE(SqpOptions, backtrack, 0.9);
  SALSA_OPTION_GT(SqpOptions, min_step, 0.0);
  SALSA_OPTION_LE(SqpOptions, min_step, 1.0);
  SALSA_OPTION_GE(SqpOptions, qp_max_iterations, 1);
  SALSA_OPTION_GE(SqpOptions, stall_iterations, 1);
  SALSA_OPTION_GE(SqpOptions, restarts, 0);
  SALSA_OPTION_LE(SqpOptions, restarts, 4);
  SALSA_OPTION_GE(SqpOptions, restart_steps, 1);
  return true;
}

bool IpoptOptions::is_valid(std::string* error) const {
  SALSA_OPTION_GE(IpoptOptions, max_iterations, 0);
  SALSA_OPTION_GE(IpoptOptions, mumps_mem_percent, 0);
  SALSA_OPTION_GE(IpoptOptions, mumps_pivot_order, 0);
  SALSA_OPTION_LE(IpoptOptions, mumps_pivot_order, 7);
  SALSA_OPTION_GE(IpoptOptions, mumps_scaling, -2);
  SALSA_OPTION_LE(IpoptOptions, mumps_scaling, 77);
  SALSA_OPTION_GE(IpoptOptions, restarts, 0);
  SALSA_OPTION_LE(IpoptOptions, restarts, 4);
  return true;
}

bool PlannerOptions::is_valid(std::string* error) const {
  SALSA_OPTION_GE(PlannerOptions, constraint_tolerance, 0.0);
  SALSA_OPTION_GE(PlannerOptions, ftol_rel, 0.0);
  SALSA_OPTION_GE(PlannerOptions, xtol_rel, 0.0);
  SALSA_OPTION_GE(PlannerOptions, max_evaluations, 1);
  SALSA_OPTION_GE(PlannerOptions, max_time_ms, 0.0);
  if (algorithm == PlannerAlgorithm::ipopt && !ipopt_available())
    return detail::option_fails(error, "PlannerOptions::algorithm", "ipopt",
                                "a backend of this build (it has no IPOPT)");
  if (!sqp.is_valid(error)) return false;
  return ipopt.is_valid(error);
}

bool CeiParams::is_valid(std::string* error) const {
  SALSA_OPTION_GT(CeiParams, risk_threshold, 0.0);
  SALSA_OPTION_GT(CeiParams, time_horizon_s, 0.0);
  SALSA_OPTION_GT(CeiParams, planning_frequency_hz, 0.0);
  SALSA_OPTION_GE(CeiParams, preferred_speed_mps, 0.0);
  SALSA_OPTION_FINITE(CeiParams, preferred_heading_rad);
  if (preferred_heading_rad == 0.0)
    return detail::option_fails(error, "CeiParams::preferred_heading_rad", preferred_heading_rad,
                                "non-zero (its sign says which way the agent walks)");
  SALSA_OPTION_GT(CeiParams, comfortable_range_m, 0.0);
  SALSA_OPTION_GT(CeiParams, expected_lateral_acc, 0.0);
  SALSA_OPTION_GE(CeiParams, cultural_bias, 0.0);
  SALSA_OPTION_LE(CeiParams, cultural_bias, 2.0);
  SALSA_OPTION_GE(CeiParams, ego_effect_weight, 0.0);
  SALSA_OPTION_GE(CeiParams, heading_weight, 0.0);
  SALSA_OPTION_GT(CeiParams, side_risk_steepness, 0.0);
  SALSA_OPTION_GE(CeiParams, side_risk_margin_m, 0.0);
  SALSA_OPTION_GT(CeiParams, perception_gain, 0.0);
  SALSA_OPTION_LE(CeiParams, perception_gain, 1.0);
  SALSA_OPTION_GE(CeiParams, perception_noise_scale, 0.0);
  SALSA_OPTION_GT(CeiParams, initial_replan_bound, 0.0);
  SALSA_OPTION_GT(CeiParams, replan_bound_factor, 0.0);
  SALSA_OPTION_GT(CeiParams, failed_replan_bound_factor, 0.0);
  SALSA_OPTION_GE(CeiParams, braking_rows, 0);
  SALSA_OPTION_GE(CeiParams, braking_gain, 0.0);
  SALSA_OPTION_GE(CeiParams, strategy_threshold_m, 0.0);
  // State weights may be 0 (the term is off); input weights > 0 keep the SQP's
  // Gauss-Newton blocks positive definite; k > 0 keeps g a gate that opens at v_lon > 0.
  SALSA_OPTION_GE(CeiParams, cost_speed_weight, 0.0);
  SALSA_OPTION_GE(CeiParams, cost_lateral_weight, 0.0);
  SALSA_OPTION_GE(CeiParams, cost_backward_weight, 0.0);
  SALSA_OPTION_GE(CeiParams, cost_heading_weight, 0.0);
  SALSA_OPTION_GT(CeiParams, cost_input_lon_weight, 0.0);
  SALSA_OPTION_GT(CeiParams, cost_input_lat_weight, 0.0);
  SALSA_OPTION_GT(CeiParams, cost_input_omega_weight, 0.0);
  SALSA_OPTION_GT(CeiParams, cost_gate_steepness, 0.0);
  if (std::abs(time_horizon_s * planning_frequency_hz - belief_points()) > 1e-9)
    return detail::option_fails(error, "CeiParams::time_horizon_s", time_horizon_s,
                                "a whole number of planning steps (T * f integral)");
  if (!limits.is_valid(error)) return false;
  return planner.is_valid(error);
}

int CeiParams::belief_points() const {
  return static_cast<int>(std::lround(time_horizon_s * planning_frequency_hz));
}

int CeiParams::steps_per_plan_point(double dt_s) const {
  return static_cast<int>(std::lround(1.0 / (planning_frequency_hz * dt_s)));
}

int CeiParams::plan_rows(double dt_s) const { return belief_points() * steps_per_plan_point(dt_s); }

}  // namespace salsa
