// bench-cei: the cost of the CEI pedestrian, measured on real episodes.
//   one CEI step without replanning (median), one replan (median, p95),
//   one symmetric episode (median wall), simulate throughput at 1 and 2 threads.
// Prints a markdown table; --out FILE also writes it as CSV.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <cxxopts.hpp>

#include "salsa/agents/cei_ipopt.hpp"
#include "salsa/core/atomic_file.hpp"
#include "salsa/rl/parallel.hpp"
#include "salsa/rl/pedestrian_scenarios.hpp"

using namespace salsa;

namespace {

double quantile(std::vector<float> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(pos);
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

// Episodes per second of `count` symmetric episodes on `threads` threads.
double throughput(const SidewalkParams& world, const CeiParams& cei, int count, int threads) {
  const PedestrianScenario& sc = find_pedestrian_scenario("symmetric");
  std::vector<EpisodeRecord> recs(count);
  const ParallelSummary s = parallel_for(
      count, threads, [&](int i) { recs[i] = run_pedestrian_episode(world, cei, sc, 1, i, nullptr); });
  return count / s.wall_s;
}

}  // namespace

// Long because it is a flat script: options, then one timed block per row of the table.
int main(int argc, char** argv) {
  cxxopts::Options options("bench-cei", "Cost of the CEI pedestrian on real episodes");
  // clang-format off
  options.add_options()("episodes", "episodes per scenario for step/replan timing",
                        cxxopts::value<int>()->default_value("40"))(
      "throughput-episodes", "episodes per throughput measurement",
      cxxopts::value<int>()->default_value("40"))(
      "planner", "replan solver: sqp, slsqp, ipopt", cxxopts::value<std::string>()->default_value("sqp"))(
      "out", "CSV output file",
                                                  cxxopts::value<std::string>())("h,help", "help");
  // clang-format on
  const auto args = options.parse(argc, argv);
  if (args.count("help")) {
    std::cout << options.help() << "\n";
    return 0;
  }
  const int episodes = args["episodes"].as<int>();
  SidewalkParams world;
  CeiParams cei;
  const std::string planner = args["planner"].as<std::string>();
  if (planner == "slsqp") cei.planner.algorithm = PlannerAlgorithm::slsqp;
  else if (planner == "sqp") cei.planner.algorithm = PlannerAlgorithm::sqp;
  else if (planner == "ipopt" && ipopt_available()) cei.planner.algorithm = PlannerAlgorithm::ipopt;
  else {
    std::cerr << "bench-cei: --planner '" << planner << "': unknown or not in this build; valid: sqp, slsqp"
              << (ipopt_available() ? ", ipopt" : "") << "\n";
    return 2;
  }
  std::vector<float> step_us, replan_us, symmetric_ms;
  for (const auto& sc : pedestrian_scenarios()) {
    for (int i = 0; i < episodes; ++i) {
      const EpisodeRecord r = run_pedestrian_episode(world, cei, sc, 1, i, nullptr);
      step_us.insert(step_us.end(), r.step_wall_us.begin(), r.step_wall_us.end());
      replan_us.insert(replan_us.end(), r.replan_wall_us.begin(), r.replan_wall_us.end());
      if (sc.name == "symmetric") symmetric_ms.push_back(static_cast<float>(r.wall_s * 1e3));
    }
  }
  const int n_tp = args["throughput-episodes"].as<int>();
  const double eps1 = throughput(world, cei, n_tp, 1);
  const double eps2 = throughput(world, cei, n_tp, 2);
  struct Row {
    std::string name;
    double value;
    std::string unit;
    std::string target;
  };
  const std::vector<Row> rows = {
      {"cei_step_no_replan_median", quantile(step_us, 0.5), "us", "< 10"},
      {"replan_median", quantile(replan_us, 0.5) / 1e3, "ms", "< 2"},
      {"replan_p95", quantile(replan_us, 0.95) / 1e3, "ms", ""},
      {"replans_measured", static_cast<double>(replan_us.size()), "count", ""},
      {"symmetric_episode_median", quantile(symmetric_ms, 0.5), "ms", "< 50"},
      {"simulate_throughput_1_thread", eps1, "episodes/s", ""},
      {"simulate_throughput_2_threads", eps2, "episodes/s", ""},
      {"speedup_2_threads", eps2 / eps1, "x", ">= 1.8"},
  };
  std::printf("planner %s, %d episodes per scenario (timing), %d symmetric episodes per throughput run\n\n",
              planner.c_str(), episodes, n_tp);
  std::printf("| quantity | value | unit | target |\n|---|---|---|---|\n");
  for (const auto& r : rows)
    std::printf("| %s | %.4g | %s | %s |\n", r.name.c_str(), r.value, r.unit.c_str(), r.target.c_str());
  if (args.count("out")) {
    const std::string path = args["out"].as<std::string>();
    write_file_atomically(path, [&](std::ostream& out) {
      out << "quantity,value,unit,target\n";
      for (const auto& r : rows) out << r.name << "," << r.value << "," << r.unit << "," << r.target << "\n";
    });
  }
  return 0;
}
