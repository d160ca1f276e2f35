#include "salsa/rl/pedestrian_scenarios.hpp"

#include <stdexcept>

#include "salsa/rl/distributed.hpp"
#include "salsa/rl/episode_loop.hpp"
#include "salsa/rl/record_codec.hpp"
#include "salsa/rl/seeding.hpp"

namespace salsa {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Agent i's parameters and start state in this scenario.
CeiParams agent_params(const CeiParams& base, const PedestrianScenario& sc, int i) {
  CeiParams p = base;
  p.cultural_bias = sc.cultural_bias[i];
  p.risk_threshold = sc.risk_threshold[i];
  p.preferred_heading_rad = i == 0 ? kPi / 2 : -kPi / 2;
  return p;
}

// Agent i's start state: its x offset, its end of the sidewalk, walking at v*.
PedestrianState agent_start(const SidewalkParams& world, const CeiParams& p, const PedestrianScenario& sc,
                            int i) {
  PedestrianState s;
  s.x = sc.offset_x_m[i];
  s.y = i == 0 ? 0.0 : world.length_m;
  s.psi = p.preferred_heading_rad;
  s.v_lon = p.preferred_speed_mps;
  return s;
}

// The environment both agents walk in: `world`, and every episode runs until
// both finish or one fails (MODEL 4). Agent 0's CEI parameters live in the state.
EnvParams pair_env_params(const SidewalkParams& world, const CeiParams& base) {
  EnvParams env;
  env.world = world;
  env.cei = base;
  env.end_when_robot_finishes = false;
  return env;
}

}  // namespace

const std::vector<PedestrianScenario>& pedestrian_scenarios() {
  static const std::vector<PedestrianScenario> table = {
      {"symmetric", {1.0, 1.0}, {0.65, 0.65}, {0.0, 0.0}},
      {"different_belief_bias", {0.7, 1.3}, {0.65, 0.65}, {0.0, 0.0}},
      {"same_belief_bias", {0.7, 0.7}, {0.65, 0.65}, {0.0, 0.0}},
      {"different_sides", {1.0, 1.0}, {0.65, 0.65}, {0.1, -0.1}},
      {"different_risk_thresholds", {1.0, 1.0}, {0.6, 0.7}, {0.0, 0.0}},
  };
  return table;
}

const PedestrianScenario& find_pedestrian_scenario(const std::string& name) {
  std::string valid;
  for (const auto& s : pedestrian_scenarios()) {
    if (s.name == name) return s;
    valid += (valid.empty() ? "" : ", ") + s.name;
  }
  throw std::invalid_argument("unknown scenario '" + name + "'; valid: " + valid + ", all");
}

EnvState reset_pedestrian_pair(const SidewalkParams& world, const CeiParams& base,
                               const PedestrianScenario& sc, std::uint64_t run_seed, int episode) {
  EnvState s;
  s.spec = {run_seed, episode, Opponent::cei, RobotKind::cei_pedestrian};
  s.seed = episode_seed(run_seed, static_cast<std::uint64_t>(episode));
  s.cei_params = agent_params(base, sc, 0);
  s.pedestrian = agent_start(world, s.cei_params, sc, 0);
  s.cei = make_cei_state(s.cei_params, world, s.pedestrian);
  s.cei_rng = make_rng(s.seed, RngStream::agent0);
  s.cei_metrics.threshold = s.cei_params.risk_threshold;
  s.robot_cei_params = agent_params(base, sc, 1);
  s.robot_cei = make_cei_state(s.robot_cei_params, world, agent_start(world, s.robot_cei_params, sc, 1));
  s.robot_cei_rng = make_rng(s.seed, RngStream::agent1);
  s.robot_cei_metrics.threshold = s.robot_cei_params.risk_threshold;
  s.status[0].finish = FinishLine::at_length;
  s.status[1].finish = FinishLine::at_zero;
  return s;
}

EpisodeRecord run_pedestrian_episode(const SidewalkParams& world, const CeiParams& base,
                                     const PedestrianScenario& sc, std::uint64_t run_seed, int episode,
                                     std::vector<TraceRow>* trace, std::vector<DetailStep>* detail) {
  const EnvParams env = pair_env_params(world, base);
  EnvState s = reset_pedestrian_pair(world, base, sc, run_seed, episode);
  EpisodeHooks hooks;
  hooks.trace = trace;
  hooks.detail = detail;
  run_episode(env, s, hooks);
  return episode_record(env, s, "cei", sc.name);
}

std::vector<EpisodeRecord> run_pedestrian_episodes(const SidewalkParams& world, const CeiParams& base,
                                                   const std::vector<PedestrianScenario>& scenarios,
                                                   int episodes, std::uint64_t run_seed, int threads,
                                                   std::vector<std::vector<TraceRow>>* traces,
                                                   const std::function<void(int)>& progress,
                                                   ParallelSummary* summary, const DetailRequest& detail) {
  return run_pedestrian_episode_slots(world, base, scenarios, episodes, run_seed, 0,
                                      episodes * static_cast<int>(scenarios.size()), threads, traces,
                                      progress, summary, detail);
}

std::vector<EpisodeRecord> run_pedestrian_episode_slots(
    const SidewalkParams& world, const CeiParams& base, const std::vector<PedestrianScenario>& scenarios,
    int episodes, std::uint64_t run_seed, int first_slot, int count, int threads,
    std::vector<std::vector<TraceRow>>* traces, const std::function<void(int)>& progress,
    ParallelSummary* summary, const DetailRequest& detail) {
  const long total = static_cast<long>(episodes) * static_cast<long>(scenarios.size());
  if (first_slot < 0 || count < 0 || first_slot + static_cast<long>(count) > total)
    throw std::invalid_argument("run_pedestrian_episode_slots: slots " + std::to_string(first_slot) + " .. " +
                                std::to_string(first_slot + static_cast<long>(count) - 1) +
                                " are not all in the run's " + std::to_string(total) + " slots");
  const std::vector<int> detail_entry = prepare_detail(detail, count);
  std::vector<EpisodeRecord> records(count);
  if (traces != nullptr) traces->assign(count, {});
  refuse_on_ranks(!detail.slots.empty(), "detailed traces (--trace-detail)");
  const EpisodeSlotCodec codec = episode_slot_codec(records, traces);
  const ParallelSummary run = distributed_for(
      count, threads,
      [&](int k) {
        const int slot = first_slot + k;
        EpisodeDetail* d = detail_entry[k] >= 0 ? &(*detail.out)[detail_entry[k]] : nullptr;
        records[k] = run_pedestrian_episode(world, base, scenarios[slot / episodes], run_seed,
                                            slot % episodes, traces != nullptr ? &(*traces)[k] : nullptr,
                                            d != nullptr ? &d->steps : nullptr);
        if (d != nullptr) d->kinds = {"cei", "cei"};
      },
      codec.pack, codec.unpack, progress);
  if (summary != nullptr) *summary = run;
  return records;
}

}  // namespace salsa
