// The CEI pedestrian's step: perception, belief, plan and replanning (MODEL 3).
#pragma once

#include <random>
#include <vector>

#include "salsa/agents/cei_belief.hpp"
#include "salsa/agents/cei_params.hpp"
#include "salsa/agents/cei_planner.hpp"
#include "salsa/agents/cei_risk.hpp"
#include "salsa/world/sidewalk.hpp"

namespace salsa {

// The high-level side of the plan (MODEL 4): world -x, none yet, world +x.
enum class PlanSide { left = -1, straight = 0, right = 1 };

// Everything of one CEI pedestrian that changes during an episode.
struct CeiState {
  PedestrianState self;                // true trunk state
  Observation observed;                // filtered observation of the other agent
  std::vector<BeliefPoint> belief;     // (N) belief about the other
  ActionPlan plan;                     // (P x 3) current action plan
  PlanRollout rollout;                 // the plan rolled out from `self`
  RiskEvaluation risk_before;          // risk of the shifted plan (this step)
  RiskEvaluation risk_after;           // risk after this step's replan (= before if none)
  bool replanned = false;              // a replan ran this step
  bool initialised = false;            // the first plan has been made
  bool last_replan_failed = false;     // next step replans with the failure bound
  int replans = 0;                     // [-] replans after the first plan
  int solver_failures = 0;             // [-] failed solves, the first plan included
  ReplanSummary last_replan;           // summary of the latest solve
  std::vector<float> replan_wall_us;   // [us] wall time of every solve (benchmarks)
  PlanSide side = PlanSide::straight;  // high-level plan (MODEL 4)
  int switches = 0;                    // [-] changes of `side`
};

// A fresh state at `start`, observing the other as MODEL 3.1 initialises it.
CeiState make_cei_state(const CeiParams& params, const SidewalkParams& world, const PedestrianState& start);

// One decision step (MODEL 3.1-3.4, in that order): returns the input to apply,
// row 0 of the (possibly new) action plan. Does not move the pedestrian.
PedestrianInput decide_cei(const CeiParams& params, const SidewalkParams& world, CeiState& state,
                           const Body& other, std::mt19937_64& rng);

// Updates the high-level side from the current rollout and counts a switch
// when it changes (MODEL 4). The caller stops calling it once the agents pass.
void update_plan_side(const CeiParams& params, CeiState& state);

// Mean lateral position of the current plan's rollout [m].
double plan_mean_x(const CeiState& state);

}  // namespace salsa
