// `salsa evaluate`: the evaluation protocol of MODEL 7 for one robot.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "episode_stream.hpp"
#include "salsa/core/mpi.hpp"
#include "salsa/eval/evaluation_summary.hpp"
#include "salsa/eval/result_files.hpp"
#include "salsa/rl/robot_registry.hpp"
#include "trace_detail_option.hpp"

namespace salsa::cli {

namespace {

// The file --policy-choice picks: `final` reads --policy as given (the run's
// policy.bin); `best` reads the policy_best.bin beside it (or in it, a folder).
// UsageError for another choice or a missing best checkpoint.
std::string chosen_policy_path(const std::string& policy, const std::string& choice) {
  if (choice != "final" && choice != "best")
    throw UsageError("--policy-choice '" + choice +
                     "': unknown; valid: final (policy.bin), best (policy_best.bin)");
  if (policy.empty()) return policy;
  const std::filesystem::path p(policy);
  const bool folder = std::filesystem::is_directory(p);
  if (choice == "final") return policy;
  const std::filesystem::path best = (folder ? p : p.parent_path()) / "policy_best.bin";
  if (!std::filesystem::exists(best))
    throw UsageError("--policy-choice best: " + best.string() +
                     " does not exist; train with --eval-every K (it writes policy_best.bin) or pass "
                     "--policy-choice final");
  return best.string();
}

}  // namespace

// Long because it is the command's script, in the order a reader checks it:
// options, every refusal before the first write, config.json, the run, the files.
int run_evaluate(int argc, char** argv) {
  cxxopts::Options options("salsa evaluate",
                           "The evaluation protocol (MODEL 7): a robot meets the CEI pedestrian "
                           "(theta ~ U[0.6, 0.7], start offsets ~ U[-0.1, 0.1] m) until both finish "
                           "or fail. Writes episodes.csv, traces.csv, summary.md and config.json.");
  // clang-format off
  options.add_options()
      ("robot", "robot to evaluate: social-forces, policy", cxxopts::value<std::string>()->default_value("social-forces"))
      ("policy", "policy checkpoint (robot policy)", cxxopts::value<std::string>()->default_value(""))
      ("policy-choice", "which policy of a training run: final (policy.bin) or best (policy_best.bin, the best "
                        "periodic evaluation of train --eval-every)", cxxopts::value<std::string>()->default_value("final"))
      ("episodes", "evaluation episodes", cxxopts::value<int>()->default_value("200"));
  // clang-format on
  add_episode_output_options(options);
  add_trace_detail_option(options);
  add_common_options(options, "out/evaluate");
  const auto args = parse_or_throw(options, argc, argv);
  if (args.count("help")) {
    std::cout << options.help() << "\n";
    return 0;
  }
  const CommonArgs common = read_common(args);
  const int episodes = read_positive(args, "episodes");
  const std::vector<int> detail_episodes = read_trace_detail_option(args, episodes);
  RobotOptions robot_options;
  const std::string policy_choice = args["policy-choice"].as<std::string>();
  const std::string robot = args["robot"].as<std::string>();
  if (!args["policy"].as<std::string>().empty() && robot != "policy")
    throw UsageError("--policy applies to --robot policy only (the " + robot +
                     " robot reads no policy); remove --policy or pass --robot policy");
  if (args.count("policy-choice") && robot != "policy")
    throw UsageError("--policy-choice applies to --robot policy only; remove it or pass --robot policy");
  robot_options.policy_path = chosen_policy_path(args["policy"].as<std::string>(), policy_choice);
  RobotDriver driver;
  try {
    driver = make_robot_driver(robot, robot_options);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--robot: ") + e.what());
  }
  EnvParams env = evaluation_env_params();
  env.cei.planner.algorithm = parse_planner(args["planner"].as<std::string>());
  std::string error;
  if (!env.is_valid(&error)) throw UsageError(error);
  const bool traces = args.count("no-traces") == 0;
  const int chunk = episode_chunk();
  check_episode_memory("--episodes " + std::to_string(episodes), episodes, chunk, env.world.max_steps(),
                       traces);
  if (driver.name == "policy") warn_if_other_build(robot_options.policy_path, "evaluate");
  OutputFolder folder(common.out, "salsa evaluate");
  const std::filesystem::path& stage = folder.staging();
  nlohmann::json config = {{"command", "evaluate"},
                           {"robot", driver.name},
                           {"policy", robot_options.policy_path},
                           {"episodes", episodes},
                           {"seed", common.seed},
                           {"threads_given", common.threads},
                           {"threads_used", resolve_threads(common.threads)},
                           {"world", to_json(env.world)},
                           {"cei", to_json(env.cei)},
                           {"threshold", {env.threshold.min, env.threshold.max}},
                           {"offset_x_m", {env.offset_x_m.min, env.offset_x_m.max}},
                           {"offset_y_m", {env.offset_y_m.min, env.offset_y_m.max}},
                           {"build", build_json()}};
  if (!detail_episodes.empty()) config["trace_detail"] = args["trace-detail"].as<std::string>();
  if (policy_choice != "final")
    config["policy_choice"] = policy_choice;                      // the default's config keeps its bytes
  if (mpi::is_root()) write_json(stage / "config.json", config);  // rank 0 alone writes

  ResultFileOptions file_options;
  file_options.wall_time = args.count("no-wall-time") == 0;
  EpisodeFileStream files(stage, episodes, traces, file_options);
  Progress progress("evaluate " + driver.name, episodes);
  std::vector<EpisodeDetail> details;
  const ParallelSummary run = run_in_chunks(
      episodes, chunk, traces, DetailRequest{detail_episodes, &details},
      [&](int first, int count, std::vector<std::vector<TraceRow>>* trace_slots,
          const std::function<void(int)>& done, ParallelSummary* summary, const DetailRequest& chunk_detail) {
        return run_robot_episodes(env, driver, Opponent::cei, common.seed, first, count, common.threads,
                                  "evaluation", trace_slots, done, summary, chunk_detail);
      },
      [&](EpisodeChunk& c) { files.consume(c); }, [&](int done) { progress.update(done); });
  progress.finish();
  if (!mpi::is_root()) return 0;  // rank 0 alone wrote the rows and kept the records

  const std::vector<EpisodeRecord>& records = files.commit();
  write_trace_detail_file(stage, trace_detail_header(env.world, env.cei, env.bicycle.wheelbase_m), records,
                          details);
  EvaluationSummary summary = summarise_evaluation(records);
  if (!file_options.wall_time)  // --no-wall-time covers summary.md: no wall_s row
    std::erase_if(summary.metrics, [](const MetricSummary& m) { return m.name == "wall_s"; });
  write_text(stage / "summary.md", "# Evaluation of " + driver.name + "\n\n" + summary.brief_report() +
                                       "\n\n" + summary.markdown());
  folder.commit();
  std::printf("%s\n\n%s\n%d episodes in %.1f s on %d threads; wrote %s\n", summary.brief_report().c_str(),
              summary.markdown().c_str(), episodes, run.wall_s, run.threads_used,
              (common.out / "episodes.csv").string().c_str());
  return 0;
}

}  // namespace salsa::cli
