// CeiParams, PlannerOptions and SqpOptions: the defaults are valid, every
// is_valid rule has a case that breaks it (the message names Struct::field,
// the value and the rule) and one that meets its bound, and the derived sizes.
#include "salsa/agents/cei_params.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace salsa;

namespace {

constexpr double kNaN = std::nan("");

// Checks that `ok` passes the rule on `base` and `bad` fails it with exactly `message`.
template <typename T, typename Set>
void check_rule(const T& base, Set set, const std::string& message) {
  T good = base;
  set(good, true);
  std::string error;
  CHECK_MESSAGE(good.is_valid(&error), error);
  T broken = base;
  set(broken, false);
  error.clear();
  CHECK_FALSE(broken.is_valid(&error));
  CHECK(error == message);
  CHECK_FALSE(broken.is_valid(nullptr));  // no message asked for: still refused
}

}  // namespace

// One doctest case per rule: Struct::field set to `ok` passes, to `bad` fails
// with "Struct::field = BAD_TEXT: must be RULE".
#define SALSA_RULE_CASE(Struct, field, ok, bad, bad_text, rule)                \
  TEST_CASE(#Struct "::" #field " must be " rule) {                            \
    check_rule(                                                                \
        Struct{}, [](Struct& o, bool good) { o.field = good ? (ok) : (bad); }, \
        #Struct "::" #field " = " bad_text ": must be " rule);                 \
  }
// The same rule reached through CeiParams::is_valid (PlannerOptions and SqpOptions are parts of it).
#define SALSA_NESTED_RULE_CASE(Struct, path, field, ok, bad, bad_text, rule)              \
  TEST_CASE("CeiParams::is_valid checks " #Struct "::" #field " (" rule ")") {            \
    check_rule(                                                                           \
        CeiParams{}, [](CeiParams& o, bool good) { o.path.field = good ? (ok) : (bad); }, \
        #Struct "::" #field " = " bad_text ": must be " rule);                            \
  }

TEST_CASE("the defaults of MODEL 3 are valid and give N = 28, R = 5, P = 140") {
  std::string error;
  CHECK(CeiParams{}.is_valid(&error));
  CHECK(error.empty());
  CHECK(PlannerOptions{}.is_valid(nullptr));
  CHECK(SqpOptions{}.is_valid(nullptr));
  const CeiParams p;
  CHECK(p.belief_points() == 28);
  CHECK(p.steps_per_plan_point(0.05) == 5);
  CHECK(p.plan_rows(0.05) == 140);
}

TEST_CASE("the replan cost weights of MODEL 3.4 are the defaults") {
  const CeiParams p;
  CHECK(p.cost_speed_weight == 1.0);
  CHECK(p.cost_lateral_weight == 2.0);
  CHECK(p.cost_backward_weight == 100.0);
  CHECK(p.cost_heading_weight == 5.0);
  CHECK(p.cost_input_lon_weight == 1.0);
  CHECK(p.cost_input_lat_weight == 1.0);
  CHECK(p.cost_input_omega_weight == 1.0);
  CHECK(p.cost_gate_steepness == 100.0);
}

// ---- CeiParams::is_valid ----
SALSA_RULE_CASE(CeiParams, risk_threshold, 0.01, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, time_horizon_s, 0.25, -7.0, "-7", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, planning_frequency_hz, 2.0, kNaN, "nan", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, preferred_speed_mps, 0.0, -0.5, "-0.5", "finite and >= 0.0")
SALSA_RULE_CASE(CeiParams, preferred_heading_rad, -1.5, kNaN, "nan", "finite")
SALSA_RULE_CASE(CeiParams, preferred_heading_rad, 1e-3, 0.0, "0",
                "non-zero (its sign says which way the agent walks)")
SALSA_RULE_CASE(CeiParams, comfortable_range_m, 0.1, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, expected_lateral_acc, 0.1, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, cultural_bias, 0.0, -0.1, "-0.1", "finite and >= 0.0")
SALSA_RULE_CASE(CeiParams, cultural_bias, 2.0, 2.5, "2.5", "finite and <= 2.0")
SALSA_RULE_CASE(CeiParams, ego_effect_weight, 0.0, -1.0, "-1", "finite and >= 0.0")
SALSA_RULE_CASE(CeiParams, heading_weight, 0.0, -1.0, "-1", "finite and >= 0.0")
SALSA_RULE_CASE(CeiParams, side_risk_steepness, 1.0, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, side_risk_margin_m, 0.0, -0.01, "-0.01", "finite and >= 0.0")
SALSA_RULE_CASE(CeiParams, perception_gain, 1.0, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, perception_gain, 1.0, 1.5, "1.5", "finite and <= 1.0")
SALSA_RULE_CASE(CeiParams, perception_noise_scale, 0.0, -0.03, "-0.03", "finite and >= 0.0")
SALSA_RULE_CASE(CeiParams, initial_replan_bound, 0.5, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, replan_bound_factor, 1.0, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, failed_replan_bound_factor, 1.0, -0.9, "-0.9", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, braking_rows, 0, -1, "-1", "finite and >= 0")
SALSA_RULE_CASE(CeiParams, braking_gain, 0.0, -2.0, "-2", "finite and >= 0.0")
SALSA_RULE_CASE(CeiParams, strategy_threshold_m, 0.0, -0.2, "-0.2", "finite and >= 0.0")
SALSA_RULE_CASE(CeiParams, cost_speed_weight, 0.0, -1.0, "-1", "finite and >= 0.0")
SALSA_RULE_CASE(CeiParams, cost_lateral_weight, 0.0, kNaN, "nan", "finite and >= 0.0")
SALSA_RULE_CASE(CeiParams, cost_backward_weight, 0.0, -100.0, "-100", "finite and >= 0.0")
SALSA_RULE_CASE(CeiParams, cost_heading_weight, 0.0, -5.0, "-5", "finite and >= 0.0")
SALSA_RULE_CASE(CeiParams, cost_input_lon_weight, 0.5, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, cost_input_lat_weight, 0.5, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, cost_input_omega_weight, 0.5, -1.0, "-1", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, cost_gate_steepness, 10.0, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(CeiParams, time_horizon_s, 7.25, 7.1, "7.1",
                "a whole number of planning steps (T * f integral)")
SALSA_NESTED_RULE_CASE(PedestrianLimits, limits, max_lon_acc_mps2, 1.0, 0.0, "0", "finite and > 0.0")
SALSA_NESTED_RULE_CASE(PedestrianLimits, limits, max_lat_acc_mps2, 1.0, -1.0, "-1", "finite and > 0.0")
SALSA_NESTED_RULE_CASE(PedestrianLimits, limits, max_angular_acc_radps2, 1.0, kNaN, "nan", "finite and > 0.0")
SALSA_NESTED_RULE_CASE(PlannerOptions, planner, constraint_tolerance, 0.0, -0.01, "-0.01",
                       "finite and >= 0.0")
SALSA_NESTED_RULE_CASE(SqpOptions, planner.sqp, max_iterations, 1, 0, "0", "finite and >= 1")

// ---- PlannerOptions::is_valid ----
SALSA_RULE_CASE(PlannerOptions, constraint_tolerance, 0.0, -0.01, "-0.01", "finite and >= 0.0")
SALSA_RULE_CASE(PlannerOptions, ftol_rel, 0.0, -1e-6, "-1e-06", "finite and >= 0.0")
SALSA_RULE_CASE(PlannerOptions, xtol_rel, 0.0, kNaN, "nan", "finite and >= 0.0")
SALSA_RULE_CASE(PlannerOptions, max_evaluations, 1, 0, "0", "finite and >= 1")
SALSA_RULE_CASE(PlannerOptions, max_time_ms, 0.0, -1.0, "-1", "finite and >= 0.0")
SALSA_NESTED_RULE_CASE(SqpOptions, planner.sqp, step_tolerance, 1e-6, 0.0, "0", "finite and > 0.0")

// ---- SqpOptions::is_valid (part of PlannerOptions::is_valid) ----
SALSA_RULE_CASE(SqpOptions, max_iterations, 1, 0, "0", "finite and >= 1")
SALSA_RULE_CASE(SqpOptions, feasibility_fraction, 1.0, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(SqpOptions, feasibility_fraction, 1.0, 1.5, "1.5", "finite and <= 1.0")
SALSA_RULE_CASE(SqpOptions, step_tolerance, 1e-9, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(SqpOptions, reduction_tolerance, 0.0, -1e-4, "-0.0001", "finite and >= 0.0")
SALSA_RULE_CASE(SqpOptions, initial_penalty, 1.0, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(SqpOptions, max_penalty, 100.0, 10.0, "10", "finite and >= initial_penalty")
SALSA_RULE_CASE(SqpOptions, penalty_increase, 1.5, 1.0, "1", "finite and > 1.0")
SALSA_RULE_CASE(SqpOptions, slack_hessian, 1e-3, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(SqpOptions, armijo, 0.5, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(SqpOptions, armijo, 0.5, 0.6, "0.6", "finite and <= 0.5")
SALSA_RULE_CASE(SqpOptions, backtrack, 0.9, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(SqpOptions, backtrack, 0.9, 0.95, "0.95", "finite and <= 0.9")
SALSA_RULE_CASE(SqpOptions, min_step, 1.0, 0.0, "0", "finite and > 0.0")
SALSA_RULE_CASE(SqpOptions, min_step, 1.0, 2.0, "2", "finite and <= 1.0")
SALSA_RULE_CASE(SqpOptions, qp_max_iterations, 1, 0, "0", "finite and >= 1")
SALSA_RULE_CASE(SqpOptions, stall_iterations, 1, 0, "0", "finite and >= 1")
SALSA_RULE_CASE(SqpOptions, restarts, 0, -1, "-1", "finite and >= 0")
SALSA_RULE_CASE(SqpOptions, restarts, 4, 5, "5", "finite and <= 4")
SALSA_RULE_CASE(SqpOptions, restart_steps, 1, 0, "0", "finite and >= 1")
