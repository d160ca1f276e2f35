// bench-train: the cost of REINFORCE with the default 13-[256,256,256]-2
// network: one update on a 20-episode batch (returns, gradient, AdamW step; the
// rollouts excluded), and the training throughput (episodes/s, rollouts and
// updates together) at 1 and 2 threads on each curriculum stage. Short runs
// from a fresh policy (which leaves the sidewalk often, so its episodes are
// shorter than a trained one's): the per-step figures carry over, the
// per-episode ones depend on episode length. Prints a markdown table;
// --out FILE also writes it as CSV.

// GCC 12 reports false -Wmaybe-uninitialized warnings inside Eigen's AVX-512
// packet code (GCC bug 105593).
#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <stdexcept>
#include <vector>

#include <cxxopts.hpp>

#include "salsa/core/atomic_file.hpp"
#include "salsa/train/reinforce.hpp"

using namespace salsa;

namespace {

// One measured configuration.
struct Row {
  std::string stage;            // none, stationary, cei
  int threads = 0;              // [-] threads used
  long episodes = 0;            // [-] episodes run
  long updates = 0;             // [-] updates done
  double mean_steps = 0.0;      // [-] mean episode length
  double wall_s = 0.0;          // [s] whole run
  double episodes_per_s = 0.0;  // [1/s] episodes / wall_s (rollouts and updates)
  double steps_per_s = 0.0;     // [1/s] environment steps / wall_s
  double update_ms = 0.0;       // [ms] mean update (returns, gradient, AdamW) per batch
  double rollout_ms = 0.0;      // [ms] mean rollout per batch
};

// Runs `episodes` training episodes on one stage with the default network.
Row measure(Opponent stage, long episodes, int threads, std::uint64_t seed, long gradient_chunk) {
  ReinforceOptions o;
  o.episodes = episodes;
  o.gradient_chunk = gradient_chunk;
  o.curriculum.none_episodes = stage == Opponent::none ? episodes : 0;
  o.curriculum.stationary_episodes = stage == Opponent::stationary ? episodes : 0;
  ReinforceTrainer trainer(o, seed);
  TrainState state;
  const TrainSummary s = train(trainer, training_env_params(), threads, state);
  Row r;
  r.stage = std::string(to_string(stage));
  r.threads = s.threads_used;
  r.episodes = s.episodes;
  r.updates = s.steps;
  r.mean_steps = static_cast<double>(s.env_steps) / static_cast<double>(s.episodes);
  r.wall_s = s.wall_s;
  r.episodes_per_s = static_cast<double>(s.episodes) / s.wall_s;
  r.steps_per_s = static_cast<double>(s.env_steps) / s.wall_s;
  r.update_ms = 1e3 * s.overhead_wall_s / static_cast<double>(s.steps);
  r.rollout_ms = 1e3 * s.rollout_wall_s / static_cast<double>(s.steps);
  return r;
}

// Writes the rows as CSV (plain: the benchmark does not link the eval layer's writer).
void write_csv(const std::string& path, const std::vector<Row>& rows) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "stage,threads,episodes,updates,mean_steps,wall_s,episodes_per_s,steps_per_s,update_ms,rollout_"
           "ms\n";
    for (const Row& r : rows)
      out << r.stage << ',' << r.threads << ',' << r.episodes << ',' << r.updates << ',' << r.mean_steps
          << ',' << r.wall_s << ',' << r.episodes_per_s << ',' << r.steps_per_s << ',' << r.update_ms << ','
          << r.rollout_ms << '\n';
  });
}

}  // namespace

int main(int argc, char** argv) {
  cxxopts::Options options("bench-train", "REINFORCE update cost and training throughput (default network)");
  // clang-format off
  options.add_options()
      ("episodes", "episodes per run on the none and stationary stages (multiple of 20)", cxxopts::value<long>()->default_value("100"))
      ("cei-episodes", "episodes per run on the CEI stage", cxxopts::value<long>()->default_value("40"))
      ("seed", "run seed", cxxopts::value<std::uint64_t>()->default_value("1"))
      ("gradient-chunk", "batch steps per gradient chunk (default: REINFORCE's)", cxxopts::value<long>()->default_value(std::to_string(ReinforceOptions{}.gradient_chunk)))
      ("out", "also write the table as CSV to this file", cxxopts::value<std::string>()->default_value(""))
      ("h,help", "show this help");
  // clang-format on
  const auto args = options.parse(argc, argv);
  if (args.count("help")) {
    std::cout << options.help() << "\n";
    return 0;
  }
  const long n = args["episodes"].as<long>(), n_cei = args["cei-episodes"].as<long>();
  const std::uint64_t seed = args["seed"].as<std::uint64_t>();
  const long chunk = args["gradient-chunk"].as<long>();
  std::vector<Row> rows;
  for (const Opponent stage : {Opponent::none, Opponent::stationary, Opponent::cei})
    for (const int threads : {1, 2}) {
      rows.push_back(measure(stage, stage == Opponent::cei ? n_cei : n, threads, seed, chunk));
      std::fprintf(stderr, "measured %s on %d threads\n", rows.back().stage.c_str(), threads);
    }
  std::printf(
      "| stage | threads | episodes | mean steps | wall s | episodes/s | steps/s | update ms (20 ep.) | "
      "rollout ms (20 ep.) |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows)
    std::printf("| %s | %d | %ld | %.0f | %.2f | %.1f | %.0f | %.1f | %.1f |\n", r.stage.c_str(), r.threads,
                r.episodes, r.mean_steps, r.wall_s, r.episodes_per_s, r.steps_per_s, r.update_ms,
                r.rollout_ms);
  const std::string out = args["out"].as<std::string>();
  if (!out.empty()) write_csv(out, rows);
  return 0;
}
