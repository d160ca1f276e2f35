// bench-search: what each gradient-free trainer costs beyond the rollouts. For
// every trainer and space it runs generations of ask -> map z to theta (the
// search space) -> tell with a synthetic fitness (a fixed random number per
// candidate: the strategy's arithmetic does not depend on the values), on the
// default 13-[256,256,256]-2 network, and reports the wall time per
// generation and per training episode (a generation is population x K
// episodes, K = 10 as `salsa train` uses). REINFORCE's own overhead (returns,
// gradient, AdamW per batch of 20) is measured by bench-train. Prints a
// markdown table; --out FILE also writes it as CSV.

// GCC 12 reports false -Wmaybe-uninitialized warnings inside Eigen's AVX-512
// packet code (GCC bug 105593).
#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <cxxopts.hpp>

#include "salsa/train/search_trainer.hpp"
#include "salsa/core/clock.hpp"
#include "salsa/train/trainer_registry.hpp"

using namespace salsa;

namespace {

struct Row {
  std::string trainer, space;
  int dimension = 0;            // [-] d of the search space
  int population = 0;           // [-] candidates per ask()
  long generations = 0;         // [-] measured generations
  double median_ms = 0.0;       // [ms] median per generation: ask + map + tell
  double mean_ms = 0.0;         // [ms] mean per generation
  double per_episode_ms = 0.0;  // [ms] mean per generation / (population x K)
};

// Runs generations until `max_seconds` or `max_generations` (after one warm-up).
Row measure(const std::string& trainer, const std::string& space, int k, double max_seconds,
            long max_generations) {
  TrainerConfig c;
  c.trainer = trainer;
  c.values = {{"space", space}, {"eval-episodes", std::to_string(k)}};
  c.episodes = 1L << 40;  // no budget stop while measuring
  const TrainerRegistry registry = builtin_trainers();
  const TrainerEntry* entry = registry.find(trainer);
  if (entry == nullptr) throw std::invalid_argument("bench-search: unknown trainer " + trainer);
  std::unique_ptr<Trainer> made = entry->make(c);
  SearchTrainer& run = dynamic_cast<SearchTrainer&>(*made);
  SearchStrategy& s = run.strategy();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise;
  Eigen::MatrixXf theta(run.policy().num_params(), s.population());
  Eigen::MatrixXd z;
  std::vector<double> ms;
  const auto start = std::chrono::steady_clock::now();
  for (long g = 0; g <= max_generations && !s.stop(); ++g) {
    const auto t0 = std::chrono::steady_clock::now();
    s.ask_into(z);  // as SearchTrainer::step: one buffer for every generation
    if (theta.cols() != z.cols()) theta.resize(theta.rows(), z.cols());
    run.space().to_params(z, theta);
    Eigen::VectorXd f(z.cols());
    for (Eigen::Index c = 0; c < f.size(); ++c) f(c) = noise(rng);
    s.tell(f);
    if (g > 0) ms.push_back(1e3 * seconds_since(t0));  // generation 0 is the warm-up
    if (seconds_since(start) > max_seconds && ms.size() >= 3) break;
  }
  Row r;
  r.trainer = trainer;
  r.space = space;
  r.dimension = run.space().dimension();
  r.population = s.population();
  r.generations = static_cast<long>(ms.size());
  if (ms.empty()) return r;
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  r.median_ms = sorted[sorted.size() / 2];
  double sum = 0.0;
  for (double v : ms) sum += v;
  r.mean_ms = sum / static_cast<double>(ms.size());
  r.per_episode_ms = r.mean_ms / (static_cast<double>(r.population) * k);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  cxxopts::Options options("bench-search",
                           "Per-generation and per-episode cost of each search trainer beyond the rollouts");
  // clang-format off
  options.add_options()
      ("seconds", "measuring time per trainer", cxxopts::value<double>()->default_value("4"))
      ("generations", "at most this many measured generations per trainer", cxxopts::value<long>()->default_value("200"))
      ("out", "also write the table as CSV to this file", cxxopts::value<std::string>()->default_value(""))
      ("h,help", "show this help");
  // clang-format on
  const auto args = options.parse(argc, argv);
  if (args.count("help")) {
    std::cout << options.help() << "\n";
    return 0;
  }
  const int k = 10;  // salsa train's --eval-episodes default
  const std::vector<std::pair<std::string, std::string>> configs = {{"sep-cmaes", "full"},
                                                                    {"openai-es", "full"},
                                                                    {"ars", "full"},
                                                                    {"snes", "full"},
                                                                    {"nlopt:LN_SBPLX", "full"},
                                                                    {"nlopt:GN_ESCH", "full"},
                                                                    {"nlopt:LN_BOBYQA", "subspace:200"},
                                                                    {"cmaes", "subspace:200"},
                                                                    {"sep-cmaes", "subspace:200"},
                                                                    {"openai-es", "subspace:200"}};
  std::vector<Row> rows;
  for (const auto& [trainer, space] : configs) {
    std::fprintf(stderr, "measuring %s in %s ...\n", trainer.c_str(), space.c_str());
    rows.push_back(measure(trainer, space, k, args["seconds"].as<double>(), args["generations"].as<long>()));
  }
  std::ostringstream md;
  md << "| trainer | space | d | population | generations | median ms / generation | mean ms / generation | "
        "ms / episode (K = 10) |\n"
        "|---|---|---|---|---|---|---|---|\n";
  char buf[256];
  for (const Row& r : rows) {
    std::snprintf(buf, sizeof buf, "| %s | %s | %d | %d | %ld | %.3f | %.3f | %.4f |\n", r.trainer.c_str(),
                  r.space.c_str(), r.dimension, r.population, r.generations, r.median_ms, r.mean_ms,
                  r.per_episode_ms);
    md << buf;
  }
  std::fputs(md.str().c_str(), stdout);
  const std::string out = args["out"].as<std::string>();
  if (!out.empty()) {
    std::ofstream csv(out);
    csv << "trainer,space,dimension,population,generations,median_ms_per_generation,mean_ms_per_generation,"
           "ms_per_episode\n";
    for (const Row& r : rows)
      csv << r.trainer << "," << r.space << "," << r.dimension << "," << r.population << "," << r.generations
          << "," << r.median_ms << "," << r.mean_ms << "," << r.per_episode_ms << "\n";
    if (!csv) {
      std::fprintf(stderr, "bench-search: cannot write %s\n", out.c_str());
      return 1;
    }
  }
  return 0;
}
