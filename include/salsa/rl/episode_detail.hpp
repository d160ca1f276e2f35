// The detailed trace of an episode (`--trace-detail`): per step and agent its
// state and input, and for a CEI pedestrian what it thought: its current plan
// rolled out, its belief about the other agent, its perceived risk before and
// after the step's replan with the parts at the arg max, and whether it solved
// and whether that failed (MODEL 3.1-3.4). Read from the episode's state after
// each step's decisions; recording it changes nothing in the episode.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "salsa/rl/episode_record.hpp"
#include "salsa/rl/robot_env.hpp"

namespace salsa {

// Bits of CeiDetail::flags.
constexpr std::uint8_t kDetailSolved = 1;       // a replan solve ran this step (the first plan included)
constexpr std::uint8_t kDetailReplanned = 2;    // it was a counted replan (CeiState::replanned)
constexpr std::uint8_t kDetailSolveFailed = 4;  // that solve failed: the braking plan is in force

// Numbers per belief point in CeiDetail::belief.
constexpr int kBeliefPointFields = 10;  // mu[0..2], sigma[0..2], weight[0..2], y

// One CEI pedestrian's internals at one step, after its decision (MODEL 3.1-3.4).
struct CeiDetail {
  std::uint8_t flags = 0;  // kDetailSolved | kDetailReplanned | kDetailSolveFailed
  ReplanTermination termination =
      ReplanTermination::solver_error;  // of the latest solve (this step's when solved)
  int evaluations = 0;                  // [-] objective evaluations of the latest solve
  RiskEvaluation risk_before;           // risk of the shifted plan, parts at the arg max
  RiskEvaluation risk_after;            // risk after this step's replan (= before when none)
  Observation observed;                 // filtered observation of the other agent (MODEL 3.1)
  std::vector<float> plan;    // (P x 2) [m] the plan rolled out from the state before the move: x, y
  std::vector<float> belief;  // (N x kBeliefPointFields) the belief points (MODEL 3.2)
};

// One agent at one step: the traces.csv row (state before the move, input
// applied) and, for a CEI pedestrian, its internals.
struct AgentDetail {
  bool moved = false;  // false: the agent is absent or has finished (no other field is set)
  TraceRow row;
  std::optional<CeiDetail> cei;
};

// One step of the detailed trace: agents 0 and 1.
struct DetailStep {
  std::array<AgentDetail, 2> agents;
};

// The detailed trace of one episode.
struct EpisodeDetail {
  int slot = -1;                     // [-] the episode's slot in the run's records (row of episodes.csv)
  std::array<std::string, 2> kinds;  // per agent: "cei", "stationary", "none", "bicycle", "social-forces"
  std::vector<DetailStep> steps;     // one per simulated step
};

// Which episodes of a parallel run record their detailed trace.
struct DetailRequest {
  std::vector<int> slots;                     // [-] result slots that record it (each at most once)
  std::vector<EpisodeDetail>* out = nullptr;  // filled with one entry per slot, in `slots` order
};

// Throws std::invalid_argument for a slot of `slots` out of [0, total) or
// listed twice (in `slots` order: the first offending entry is named).
void check_detail_slots(const std::vector<int>& slots, int total);

// Prepares request.out (one entry per slot, its slot set; nothing without an
// `out`) and returns per result slot of a run of `total` its entry or -1.
// Throws std::invalid_argument for a slot out of range or listed twice.
std::vector<int> prepare_detail(const DetailRequest& request, int total);

// The agent kinds of an episode (EpisodeDetail::kinds) from its spec.
std::array<std::string, 2> detail_kinds(const EpisodeSpec& spec);

// The CEI internals of `state` after its decision this step.
CeiDetail cei_detail(const CeiState& state);

// The step that `rows` (what step_env appended for this step) and the state
// after that step describe.
DetailStep detail_step(const EnvState& state, const std::vector<TraceRow>& rows);

}  // namespace salsa
