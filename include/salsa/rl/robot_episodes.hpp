// Robot-pedestrian episodes for evaluation: a robot chosen by name (its
// driver) on the one episode loop (rl/episode_loop), and the parallel runner
// `salsa evaluate` uses. Training runs the same loop through run_rollouts.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "salsa/rl/episode_detail.hpp"
#include "salsa/rl/parallel.hpp"
#include "salsa/rl/robot_env.hpp"

namespace salsa {

// A robot's decision rule for one episode: observation (kObservationSize) ->
// action. Made fresh per episode so it may own its workspace (thread-safe).
using RobotPolicy = std::function<BicycleInput(const float* observation)>;

// A robot as the evaluator sees it: how it moves and, for a policy-driven
// one, how to make its decision rule.
struct RobotDriver {
  std::string name;  // "social-forces", "policy", ...
  RobotKind kind = RobotKind::bicycle;
  std::function<RobotPolicy()> make_policy;  // empty for self-driven robots (social forces)
};

// Runs one episode to its end; appends its trace when `trace` is given and
// its detailed trace when `detail` is.
EpisodeRecord run_robot_episode(const EnvParams& params, const EpisodeSpec& spec, const RobotDriver& driver,
                                const std::string& scenario, std::vector<TraceRow>* trace,
                                std::vector<DetailStep>* detail = nullptr);

// Runs episodes first_index .. first_index + count - 1 of a run in parallel.
// traces (optional) gets one slot per episode; the slots of `detail` record
// their detailed trace (slot k: episode first_index + k).
std::vector<EpisodeRecord> run_robot_episodes(const EnvParams& params, const RobotDriver& driver,
                                              Opponent opponent, std::uint64_t run_seed, int first_index,
                                              int count, int threads, const std::string& scenario,
                                              std::vector<std::vector<TraceRow>>* traces,
                                              const std::function<void(int)>& progress = {},
                                              ParallelSummary* summary = nullptr,
                                              const DetailRequest& detail = {});

}  // namespace salsa
