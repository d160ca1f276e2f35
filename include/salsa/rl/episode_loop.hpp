// The one episode loop of salsa (MODEL 1): simulate, evaluate and the training
// rollouts all run their episodes here. An episode is a per-episode EnvState
// (reset_env for the robot episodes of MODEL 7, reset_pedestrian_pair for the
// scenarios of MODEL 4) advanced under immutable EnvParams until it ends: each
// step agent 1's decision rule (when it has one) acts on the observation of the
// current states, then step_env makes the world step (every input from the
// current states, then every agent advances, then the checks).
//
// Determinism: the loop draws no random numbers itself; the environment draws
// from the episode's streams (RngStream::randomisation, agent0, agent1) and a
// policy from its own (RngStream::policy), always in step order.
#pragma once

#include <functional>
#include <vector>

#include "salsa/rl/episode_detail.hpp"
#include "salsa/rl/robot_env.hpp"

namespace salsa {

// Agent 1's action at step `step` for `observation` (kObservationSize floats).
using StepPolicy = std::function<BicycleInput(int step, const float* observation)>;

// What the loop calls during one episode; every member may be empty.
struct EpisodeHooks {
  StepPolicy act;  // agent 1's decision rule; empty: it moves by itself (social forces, CEI)
  std::function<void(int step, const EnvStep& outcome)> after_step;  // sees each step's reward
  std::vector<TraceRow>* trace = nullptr;     // appends each step's rows (step_env) when given
  std::vector<DetailStep>* detail = nullptr;  // appends each step's detailed trace when given (read-only)
};

// What the loop adds up over an episode besides the state it advances.
struct EpisodeTotals {
  double ret = 0.0;                       // [-] undiscounted return: the sum of the step rewards
  double mean_cei_risk = kNotApplicable;  // [-] mean risk_before over agent 0's CEI walking steps; NaN: none
};

// Runs `state` (fresh from a reset) to its end state or the step limit of
// params.world; adds the loop's wall time to state.wall_s.
EpisodeTotals run_episode(const EnvParams& params, EnvState& state, const EpisodeHooks& hooks);

}  // namespace salsa
