// The pedestrian-pedestrian scenarios that validate the CEI port (MODEL 4).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "salsa/agents/cei_params.hpp"
#include "salsa/rl/episode_detail.hpp"
#include "salsa/rl/episode_record.hpp"
#include "salsa/rl/parallel.hpp"
#include "salsa/rl/robot_env.hpp"
#include "salsa/world/sidewalk.hpp"

namespace salsa {

// One row of the MODEL 4 table.
struct PedestrianScenario {
  std::string name;
  double cultural_bias[2] = {1.0, 1.0};     // [-] b of agents 0 and 1
  double risk_threshold[2] = {0.65, 0.65};  // [-] theta of agents 0 and 1
  double offset_x_m[2] = {0.0, 0.0};        // [m] start offset in x of agents 0 and 1
};

// The five scenarios of MODEL 4, in its order.
const std::vector<PedestrianScenario>& pedestrian_scenarios();

// The scenario called `name`; throws std::invalid_argument listing the valid names.
const PedestrianScenario& find_pedestrian_scenario(const std::string& name);

// A fresh scenario episode for the episode loop: two CEI pedestrians, agent 0
// from (x0, 0) towards +y, agent 1 (RobotKind::cei_pedestrian) from (x1, L)
// towards -y, each with its own stream (RngStream::agent0, agent1). `base`
// holds every CEI parameter that the scenario does not set.
EnvState reset_pedestrian_pair(const SidewalkParams& world, const CeiParams& base,
                               const PedestrianScenario& scenario, std::uint64_t run_seed, int episode);

// Runs one scenario episode on the episode loop until both finish or one
// fails. Appends the per-step trace to `trace` and the detailed trace to
// `detail` when given.
EpisodeRecord run_pedestrian_episode(const SidewalkParams& world, const CeiParams& base,
                                     const PedestrianScenario& scenario, std::uint64_t run_seed, int episode,
                                     std::vector<TraceRow>* trace, std::vector<DetailStep>* detail = nullptr);

// Runs episodes 0 .. episodes - 1 of every scenario on the one parallel loop;
// slot s * episodes + e holds episode e of scenarios[s]. traces (optional)
// gets one slot per episode; `progress(done)` (optional) counts finished episodes;
// the slots of `detail` record their detailed trace.
std::vector<EpisodeRecord> run_pedestrian_episodes(const SidewalkParams& world, const CeiParams& base,
                                                   const std::vector<PedestrianScenario>& scenarios,
                                                   int episodes, std::uint64_t run_seed, int threads,
                                                   std::vector<std::vector<TraceRow>>* traces,
                                                   const std::function<void(int)>& progress = {},
                                                   ParallelSummary* summary = nullptr,
                                                   const DetailRequest& detail = {});

// Runs slots first_slot .. first_slot + count - 1 of that run (slot s * episodes
// + e: episode e of scenarios[s]): records[k] and (*traces)[k] belong to slot
// first_slot + k, and the slots of `detail` count from first_slot (0: slot
// first_slot). Each slot's episode is the one of a whole run. Throws
// std::invalid_argument for a range outside the run's slots.
std::vector<EpisodeRecord> run_pedestrian_episode_slots(
    const SidewalkParams& world, const CeiParams& base, const std::vector<PedestrianScenario>& scenarios,
    int episodes, std::uint64_t run_seed, int first_slot, int count, int threads,
    std::vector<std::vector<TraceRow>>* traces, const std::function<void(int)>& progress = {},
    ParallelSummary* summary = nullptr, const DetailRequest& detail = {});

}  // namespace salsa
