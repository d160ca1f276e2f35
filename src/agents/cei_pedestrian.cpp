#include "salsa/agents/cei_pedestrian.hpp"

namespace salsa {

namespace {

// Solves a replan with `bound`; on failure installs the braking plan and
// flags the next step to replan with the failure bound (MODEL 3.4).
void run_replan(const CeiParams& params, const SidewalkParams& world, CeiState& state, double bound) {
  PlannerProblem problem;
  problem.params = &params;
  problem.width_m = world.width_m;
  problem.start = state.self;
  problem.belief = &state.belief;
  problem.bound = bound;
  problem.side = static_cast<int>(state.side);
  state.last_replan = replan(problem, world.dt_s, state.plan, state.plan);
  state.replan_wall_us.push_back(static_cast<float>(state.last_replan.wall_us));
  if (state.last_replan.success()) {
    state.last_replan_failed = false;
  } else {
    ++state.solver_failures;
    braking_plan(params, state.self, state.plan);
    state.last_replan_failed = true;
  }
}

// Rolls the current plan out and evaluates its perceived risk.
RiskEvaluation evaluate_current_plan(const CeiParams& params, const SidewalkParams& world, CeiState& state) {
  roll_out_plan(state.self, state.plan, params.limits, world.dt_s, state.rollout);
  return evaluate_risk(params, world.width_m, world.dt_s, state.belief, state.rollout);
}

}  // namespace

CeiState make_cei_state(const CeiParams& params, const SidewalkParams& world, const PedestrianState& start) {
  CeiState state;
  state.self = start;
  state.observed = initial_observation(start.v_lon, start.v_lat, start.psi);
  state.plan = ActionPlan::Zero(params.plan_rows(world.dt_s), 3);
  state.belief.resize(params.belief_points());
  return state;
}

PedestrianInput decide_cei(const CeiParams& params, const SidewalkParams& world, CeiState& state,
                           const Body& other, std::mt19937_64& rng) {
  update_perception(params, world.dt_s, other, state.observed, rng);
  update_belief(params, world.width_m, state.self.x, state.self.y, state.observed, state.belief);
  state.replanned = false;
  if (!state.initialised) {
    // First step: plan from zeros with the initial bound; its risk is both the
    // "before" and the "after" of this step (there is no earlier plan).
    state.plan.setZero();
    run_replan(params, world, state, params.initial_replan_bound);
    state.initialised = true;
    state.risk_before = state.risk_after = evaluate_current_plan(params, world, state);
  } else {
    shift_plan(state.plan);
    state.risk_before = evaluate_current_plan(params, world, state);
    double bound = -1.0;
    if (state.last_replan_failed) {
      bound = params.failed_replan_bound_factor * params.risk_threshold;
    } else if (state.risk_before.risk > params.risk_threshold) {
      bound = params.replan_bound_factor * params.risk_threshold;
    }
    if (bound > 0.0) {
      run_replan(params, world, state, bound);
      ++state.replans;
      state.replanned = true;
      state.risk_after = evaluate_current_plan(params, world, state);
    } else {
      state.risk_after = state.risk_before;
    }
  }
  return {state.plan(0, 0), state.plan(0, 1), state.plan(0, 2)};
}

double plan_mean_x(const CeiState& state) { return state.rollout.position.col(0).mean(); }

void update_plan_side(const CeiParams& params, CeiState& state) {
  const double offset = plan_mean_x(state) - state.self.x;
  PlanSide side = state.side;
  if (offset < -params.strategy_threshold_m) side = PlanSide::left;
  if (offset > params.strategy_threshold_m) side = PlanSide::right;
  if (side != state.side) ++state.switches;
  state.side = side;
}

}  // namespace salsa
