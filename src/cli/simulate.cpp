// `salsa simulate`: the pedestrian-pedestrian scenarios of MODEL 4.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "episode_stream.hpp"
#include "salsa/core/mpi.hpp"
#include "salsa/eval/result_files.hpp"
#include "salsa/eval/statistics.hpp"
#include "salsa/rl/pedestrian_scenarios.hpp"
#include "trace_detail_option.hpp"

namespace salsa::cli {

namespace {

// "%.1f" of a wall time in ms.
std::string format_ms(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", ms);
  return buf;
}

// The per-scenario summary table of MODEL 4 (markdown); without `wall_time` the
// wall-time column shows "-" so that runs compare byte for byte.
std::string summary_table(const std::vector<PedestrianScenario>& scenarios,
                          const std::vector<EpisodeRecord>& records, bool wall_time) {
  std::string out;
  char line[512];
  std::snprintf(
      line, sizeof line,
      "| scenario | episodes | finished | collision | out_of_bounds | timeout | salsa | "
      "switches per pedestrian (0/1/2/3+) | median replans | median solver failures | "
      "solver failures / solves | median wall ms |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  out += line;
  for (const auto& sc : scenarios) {
    std::map<EndState, int> ends;
    int salsa_count = 0, n = 0;
    int switch_hist[4] = {0, 0, 0, 0};
    std::vector<double> replans, failures, wall_ms;
    int solves = 0, failed = 0;
    for (const auto& r : records) {
      if (r.scenario != sc.name) continue;
      ++n;
      ++ends[r.end_state];
      const int s0 = r.cei[0]->switches, s1 = r.cei[1]->switches;
      salsa_count += (s0 >= 2 && s1 >= 2) ? 1 : 0;
      ++switch_hist[std::min(s0, 3)];
      ++switch_hist[std::min(s1, 3)];
      replans.push_back(r.cei[0]->replans + r.cei[1]->replans);
      solves += r.cei[0]->replans + r.cei[1]->replans + 2;  // + each agent's first plan
      failed += r.cei[0]->solver_failures + r.cei[1]->solver_failures;
      failures.push_back(r.cei[0]->solver_failures + r.cei[1]->solver_failures);
      wall_ms.push_back(r.wall_s * 1e3);
    }
    if (n == 0) continue;
    std::snprintf(line, sizeof line,
                  "| %s | %d | %d | %d | %d | %d | %d | %d/%d/%d/%d | %.1f | %.1f | %d/%d (%.1f %%) | %s |\n",
                  sc.name.c_str(), n, ends[EndState::finished], ends[EndState::collision],
                  ends[EndState::out_of_bounds], ends[EndState::timeout], salsa_count, switch_hist[0],
                  switch_hist[1], switch_hist[2], switch_hist[3], median(replans), median(failures), failed,
                  solves, 100.0 * failed / std::max(solves, 1),
                  wall_time ? format_ms(median(wall_ms)).c_str() : "-");
    out += line;
  }
  return out;
}

}  // namespace

// Long because it is the command's script, in the order a reader checks it:
// options, every refusal before the first write, config.json, the run, the files.
int run_simulate(int argc, char** argv) {
  cxxopts::Options options("salsa simulate",
                           "Two CEI pedestrians meet on the sidewalk (MODEL 4). Writes episodes.csv, "
                           "traces.csv and config.json to --out.");
  // clang-format off
  options.add_options()
      ("scenario", "symmetric, different_belief_bias, same_belief_bias, different_sides, "
                   "different_risk_thresholds, or all", cxxopts::value<std::string>()->default_value("all"))
      ("episodes", "episodes per scenario", cxxopts::value<int>()->default_value("100"))
      ("no-perception-noise", "switch the CEI perception noise off")
      ("ipopt-restarts", "with --planner ipopt: after a failed solve, IPOPT again from the SQP's restart points "
                         "(walk on, brake, sidestep left, right) until one succeeds, 0..4; 0 is the original "
                         "model (docs/planner.md section 7)", cxxopts::value<int>()->default_value("0"));
  // clang-format on
  add_episode_output_options(options);
  add_trace_detail_option(options);
  add_common_options(options, "out/simulate");
  const auto args = parse_or_throw(options, argc, argv);
  if (args.count("help")) {
    std::cout << options.help() << "\n";
    return 0;
  }
  const CommonArgs common = read_common(args);
  const int episodes = read_positive(args, "episodes");
  const std::string scenario = args["scenario"].as<std::string>();
  const std::vector<int> detail_episodes = read_trace_detail_option(args, episodes);
  std::vector<PedestrianScenario> scenarios;
  try {
    if (scenario == "all") scenarios = pedestrian_scenarios();
    else scenarios.push_back(find_pedestrian_scenario(scenario));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--scenario: ") + e.what());
  }
  SidewalkParams world;
  CeiParams cei;
  cei.planner.algorithm = parse_planner(args["planner"].as<std::string>());
  cei.perception_noise = args.count("no-perception-noise") == 0;
  cei.planner.ipopt.restarts = args["ipopt-restarts"].as<int>();
  if (cei.planner.ipopt.restarts != 0 && cei.planner.algorithm != PlannerAlgorithm::ipopt)
    throw UsageError("--ipopt-restarts " + std::to_string(cei.planner.ipopt.restarts) +
                     ": needs --planner ipopt (the SQP has its own restarts)");
  std::string error;
  if (!world.is_valid(&error) || !cei.is_valid(&error)) throw UsageError(error);
  const bool traces = args.count("no-traces") == 0;
  const long total_long = static_cast<long>(episodes) * static_cast<long>(scenarios.size());
  if (total_long > std::numeric_limits<int>::max())
    throw UsageError("--episodes " + std::to_string(episodes) + ": " + std::to_string(scenarios.size()) +
                     " scenarios x " + std::to_string(episodes) + " = " + std::to_string(total_long) +
                     " episodes, more than the " + std::to_string(std::numeric_limits<int>::max()) +
                     " one run can count; lower --episodes");
  const int chunk = episode_chunk();
  check_episode_memory("--episodes " + std::to_string(episodes), total_long, chunk, world.max_steps(),
                       traces);
  OutputFolder folder(common.out, "salsa simulate");
  const std::filesystem::path& stage = folder.staging();

  nlohmann::json config = {{"command", "simulate"},
                           {"scenario", scenario},
                           {"episodes", episodes},
                           {"seed", common.seed},
                           {"threads_given", common.threads},
                           {"threads_used", resolve_threads(common.threads)},
                           {"world", to_json(world)},
                           {"cei", to_json(cei)},
                           {"build", build_json()}};
  if (!detail_episodes.empty()) config["trace_detail"] = args["trace-detail"].as<std::string>();
  if (mpi::is_root()) write_json(stage / "config.json", config);  // rank 0 alone writes

  const int total = static_cast<int>(total_long);
  ResultFileOptions file_options;
  file_options.wall_time = args.count("no-wall-time") == 0;
  EpisodeFileStream files(stage, total, traces, file_options);
  Progress progress("simulate", total);
  std::vector<EpisodeDetail> details;
  DetailRequest detail{{}, &details};
  for (std::size_t s = 0; s < scenarios.size(); ++s)
    for (int e : detail_episodes) detail.slots.push_back(static_cast<int>(s) * episodes + e);
  const ParallelSummary run = run_in_chunks(
      total, chunk, traces, detail,
      [&](int first, int count, std::vector<std::vector<TraceRow>>* trace_slots,
          const std::function<void(int)>& done, ParallelSummary* summary, const DetailRequest& chunk_detail) {
        return run_pedestrian_episode_slots(world, cei, scenarios, episodes, common.seed, first, count,
                                            common.threads, trace_slots, done, summary, chunk_detail);
      },
      [&](EpisodeChunk& c) { files.consume(c); }, [&](int done) { progress.update(done); });
  progress.finish();
  if (!mpi::is_root()) return 0;  // rank 0 alone wrote the rows and kept the records

  const std::vector<EpisodeRecord>& records = files.commit();
  write_trace_detail_file(stage, trace_detail_header(world, cei, BicycleParams{}.wheelbase_m), records,
                          details);
  const std::string table = summary_table(scenarios, records, file_options.wall_time);
  write_text(stage / "summary.md", "# salsa simulate: " + scenario + ", " + std::to_string(episodes) +
                                       " episodes per scenario, seed " + std::to_string(common.seed) +
                                       "\n\n" + table);
  folder.commit();
  std::fputs(table.c_str(), stdout);
  std::printf("%d episodes in %.1f s on %d threads; wrote %s\n", total, run.wall_s, run.threads_used,
              (common.out / "episodes.csv").string().c_str());
  return 0;
}

}  // namespace salsa::cli
