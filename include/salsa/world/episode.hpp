// End conditions of an episode: collision, out of bounds, finish, timeout (MODEL 1).
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "salsa/world/body.hpp"
#include "salsa/world/sidewalk.hpp"

namespace salsa {

// How an episode ended. `running` only while it runs.
enum class EndState { running, finished, collision, out_of_bounds, timeout };

// "finished", "collision", "out_of_bounds", "timeout" (or "running").
std::string_view to_string(EndState s);

// Which way an agent walks, and so where its finish line is (MODEL 1).
enum class FinishLine { none, at_length, at_zero };  // none: never finishes (stationary)

// Per-agent bookkeeping the end checks need.
struct AgentStatus {
  bool present = true;                   // false: no such agent in this world (curriculum `none`)
  FinishLine finish = FinishLine::none;  // where this agent finishes
  bool finished = false;                 // crossed its finish line; keeps its state, leaves collision checks
  double finish_time_s = -1.0;           // [s] time it finished; -1: not yet
};

// Result of the end checks after one step.
struct StepCheck {
  EndState state = EndState::running;
  int failed_agent = -1;  // agent that left the sidewalk; -1: none
};

// Runs the checks of MODEL 1 on the states after a step, in its priority
// order (collision > out of bounds > finish), marks newly finished agents and
// decides whether the episode ends. `time_s` is the time after the step.
// `stop_when_finished` says which finishes end the episode: an agent counts
// when its entry is true (every agent that can finish in evaluation; only the
// robot during RL training, MODEL 1).
StepCheck check_step(const SidewalkParams& world, const std::array<Body, 2>& bodies,
                     std::array<AgentStatus, 2>& status, const std::array<bool, 2>& stop_when_finished,
                     double time_s);

// True when the agent has crossed its finish line at this position.
bool has_crossed_finish(const SidewalkParams& world, FinishLine line, double y);

}  // namespace salsa
