// The pedestrian-pedestrian scenarios that validate the CEI port (MODEL 4).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "salsa/agents/cei_params.hpp"
#include "salsa/rl/episode_record.hpp"
#include "salsa/world/sidewalk.hpp"

namespace salsa {

// One row of the MODEL 4 table.
struct PedestrianScenario {
  std::string name;
  double cultural_bias[2] = {1.0, 1.0};    // [-] b of agents 0 and 1
  double risk_threshold[2] = {0.65, 0.65};  // [-] theta of agents 0 and 1
  double offset_x_m[2] = {0.0, 0.0};        // [m] start offset in x of agents 0 and 1
};

// The five scenarios of MODEL 4, in its order.
const std::vector<PedestrianScenario>& pedestrian_scenarios();

// The scenario called `name`; throws std::invalid_argument listing the valid names.
const PedestrianScenario& find_pedestrian_scenario(const std::string& name);

// Runs one episode of two CEI pedestrians (agent 0 from (x0, 0) towards +y,
// agent 1 from (x1, L) towards -y) until both finish or one fails.
// `base` holds every CEI parameter that the scenario does not set. Appends
// the per-step trace to `trace` when given.
EpisodeRecord run_pedestrian_episode(const SidewalkParams& world, const CeiParams& base,
                                     const PedestrianScenario& scenario, std::uint64_t run_seed,
                                     int episode, std::vector<TraceRow>* trace);

}  // namespace salsa
