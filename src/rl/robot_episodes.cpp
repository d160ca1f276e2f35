#include "salsa/rl/robot_episodes.hpp"

#include "salsa/rl/distributed.hpp"
#include "salsa/rl/episode_loop.hpp"
#include "salsa/rl/record_codec.hpp"

namespace salsa {

EpisodeRecord run_robot_episode(const EnvParams& params, const EpisodeSpec& spec, const RobotDriver& driver,
                                const std::string& scenario, std::vector<TraceRow>* trace,
                                std::vector<DetailStep>* detail) {
  EnvState s = reset_env(params, spec);
  EpisodeHooks hooks;
  hooks.trace = trace;
  hooks.detail = detail;
  if (driver.make_policy)
    hooks.act = [policy = driver.make_policy()](int, const float* obs) { return policy(obs); };
  run_episode(params, s, hooks);
  return episode_record(params, s, driver.name, scenario);
}

std::vector<EpisodeRecord> run_robot_episodes(const EnvParams& params, const RobotDriver& driver,
                                              Opponent opponent, std::uint64_t run_seed, int first_index,
                                              int count, int threads, const std::string& scenario,
                                              std::vector<std::vector<TraceRow>>* traces,
                                              const std::function<void(int)>& progress,
                                              ParallelSummary* summary, const DetailRequest& detail) {
  const std::vector<int> detail_entry = prepare_detail(detail, count);
  std::vector<EpisodeRecord> records(count);
  if (traces != nullptr) traces->assign(count, {});
  refuse_on_ranks(!detail.slots.empty(), "detailed traces (--trace-detail)");
  const EpisodeSlotCodec codec = episode_slot_codec(records, traces);
  const ParallelSummary s = distributed_for(
      count, threads,
      [&](int k) {
        EpisodeSpec spec;
        spec.run_seed = run_seed;
        spec.index = first_index + k;
        spec.opponent = opponent;
        spec.robot = driver.kind;
        EpisodeDetail* d = detail_entry[k] >= 0 ? &(*detail.out)[detail_entry[k]] : nullptr;
        records[k] =
            run_robot_episode(params, spec, driver, scenario, traces != nullptr ? &(*traces)[k] : nullptr,
                              d != nullptr ? &d->steps : nullptr);
        if (d != nullptr) d->kinds = detail_kinds(spec);
      },
      codec.pack, codec.unpack, progress);
  if (summary != nullptr) *summary = s;
  return records;
}

}  // namespace salsa
