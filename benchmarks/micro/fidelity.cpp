// bench-fidelity: the experiment bench of the replan backends' fidelity
// (issue 11 item 3, docs/planner.md). Runs pedestrian scenarios with one
// backend and SQP option overrides, prints salsa and collision counts with
// Wilson 95 % intervals, and, given --reference (the episodes.csv of an
// `salsa simulate --planner ipopt` run with the same seed), the two-proportion
// tests against it. Outcomes are the same for any --threads.
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <cxxopts.hpp>

#include "salsa/agents/cei_ipopt.hpp"
#include "salsa/eval/planner_fidelity.hpp"
#include "salsa/rl/pedestrian_scenarios.hpp"

using namespace salsa;

namespace {

// The outcomes of simulated records, in the shape scenario_outcomes reads.
std::vector<ScenarioOutcomes> outcomes_of(const std::vector<PedestrianScenario>& scenarios,
                                          const std::vector<EpisodeRecord>& records) {
  std::vector<ScenarioOutcomes> out;
  for (const auto& sc : scenarios) {
    ScenarioOutcomes o;
    o.scenario = sc.name;
    for (const auto& r : records) {
      if (r.scenario != sc.name) continue;
      o.add_episode(to_string(r.end_state), {r.cei[0]->switches, r.cei[1]->switches},
                    {r.cei[0]->replans, r.cei[1]->replans},
                    {r.cei[0]->solver_failures, r.cei[1]->solver_failures});
    }
    out.push_back(o);
  }
  return out;
}

// The planner named on the command line; false for an unknown (or unbuilt) one.
bool planner_named(const std::string& name, PlannerAlgorithm& out) {
  if (name == "sqp") out = PlannerAlgorithm::sqp;
  else if (name == "slsqp") out = PlannerAlgorithm::slsqp;
  else if (name == "ipopt" && ipopt_available()) out = PlannerAlgorithm::ipopt;
  else return false;
  return true;
}

// The shadow tally as a table (ReplanShadow).
void print_shadow(const std::string& main, const std::string& other, const ReplanShadow& t) {
  const auto pct = [&](long k) { return t.solves > 0 ? 100.0 * k / t.solves : 0.0; };
  std::printf("\nshadow: every replan solved by %s (in use) and by %s (shadow) from the same warm start\n\n",
              main.c_str(), other.c_str());
  std::printf("| outcome | replans | share |\n|---|---|---|\n");
  std::printf("| both succeed | %ld | %.1f %% |\n", t.both_ok, pct(t.both_ok));
  std::printf("| %s only | %ld | %.1f %% |\n", main.c_str(), t.main_only, pct(t.main_only));
  std::printf("| %s only | %ld | %.1f %% |\n", other.c_str(), t.shadow_only, pct(t.shadow_only));
  std::printf("| neither | %ld | %.1f %% |\n", t.neither, pct(t.neither));
  std::printf("| both succeed, %s > 1 %% cheaper | %ld | %.1f %% |\n", main.c_str(), t.main_cheaper,
              pct(t.main_cheaper));
  std::printf("| both succeed, %s > 1 %% cheaper | %ld | %.1f %% |\n", other.c_str(), t.shadow_cheaper,
              pct(t.shadow_cheaper));
  const char* const side[3] = {"left", "none", "right"};
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c)
      if (a != c && t.sides[a][c] > 0)
        std::printf("| both succeed, %s plans %s, %s plans %s | %ld | %.1f %% |\n", main.c_str(), side[a],
                    other.c_str(), side[c], t.sides[a][c], pct(t.sides[a][c]));
  // A base count of replans, then how often each backend plans the other side among them.
  const auto print_crossings = [&](const char* base, long n, const long(&k)[2], const char* what) {
    std::printf("| both succeed, %s | %ld | %.1f %% |\n", base, n, pct(n));
    const auto share = [&](long c) { return n > 0 ? 100.0 * c / n : 0.0; };
    std::printf("| of those, %s plans the other side%s | %ld | %.1f %% of them |\n", main.c_str(), what, k[0],
                share(k[0]));
    std::printf("| of those, %s plans the other side%s | %ld | %.1f %% of them |\n", other.c_str(), what,
                k[1], share(k[1]));
  };
  print_crossings("warm start on a side", t.warm_on_side, t.crosses, "");
  print_crossings("the pedestrian on a side", t.pedestrian_on_side, t.switches, " (a switch)");
  for (const auto& [kind, k] : t.main_failures)
    std::printf("| %s only: %s failed with %s | %ld | |\n", other.c_str(), main.c_str(), kind.c_str(), k);
  for (const auto& [kind, k] : t.shadow_failures)
    std::printf("| %s only: %s failed with %s | %ld | |\n", main.c_str(), other.c_str(), kind.c_str(), k);
}

}  // namespace

// Long because it is a flat script: options, overrides, the run, the table.
int main(int argc, char** argv) {
  cxxopts::Options options("bench-fidelity", "Replan backend outcomes against a reference run");
  // clang-format off
  options.add_options()
      ("planner", "sqp, slsqp, ipopt", cxxopts::value<std::string>()->default_value("sqp"))
      ("scenario", "comma-separated scenarios, or all", cxxopts::value<std::string>()->default_value("all"))
      ("episodes", "episodes per scenario", cxxopts::value<int>()->default_value("200"))
      ("seed", "run seed", cxxopts::value<long>()->default_value("1"))
      ("threads", "threads", cxxopts::value<int>()->default_value("2"))
      ("shadow", "also solve every replan with this planner and tally both outcomes", cxxopts::value<std::string>())
      ("reference", "episodes.csv of the reference run (same seed and episodes)", cxxopts::value<std::string>())
      ("sqp-restarts", "SqpOptions::restarts", cxxopts::value<int>())
      ("ipopt-restarts", "IpoptOptions::restarts", cxxopts::value<int>())
      ("sqp-max-iterations", "SqpOptions::max_iterations", cxxopts::value<int>())
      ("sqp-step-tolerance", "SqpOptions::step_tolerance", cxxopts::value<double>())
      ("sqp-reduction-tolerance", "SqpOptions::reduction_tolerance", cxxopts::value<double>())
      ("sqp-feasibility-fraction", "SqpOptions::feasibility_fraction", cxxopts::value<double>())
      ("h,help", "help");
  // clang-format on
  const auto args = options.parse(argc, argv);
  if (args.count("help")) {
    std::cout << options.help() << "\n";
    return 0;
  }
  SidewalkParams world;
  CeiParams cei;
  const std::string planner = args["planner"].as<std::string>();
  if (!planner_named(planner, cei.planner.algorithm)) {
    std::cerr << "bench-fidelity: unknown --planner " << planner << "\n";
    return 2;
  }
  ReplanShadow shadow;
  const std::string shadow_name = args.count("shadow") ? args["shadow"].as<std::string>() : "";
  if (!shadow_name.empty()) {
    if (!planner_named(shadow_name, shadow.algorithm)) {
      std::cerr << "bench-fidelity: unknown --shadow " << shadow_name << "\n";
      return 2;
    }
    cei.planner.shadow = &shadow;
  }
  SqpOptions& sqp = cei.planner.sqp;
  if (args.count("sqp-restarts")) sqp.restarts = args["sqp-restarts"].as<int>();
  if (args.count("ipopt-restarts")) cei.planner.ipopt.restarts = args["ipopt-restarts"].as<int>();
  if (args.count("sqp-max-iterations")) sqp.max_iterations = args["sqp-max-iterations"].as<int>();
  if (args.count("sqp-step-tolerance")) sqp.step_tolerance = args["sqp-step-tolerance"].as<double>();
  if (args.count("sqp-reduction-tolerance"))
    sqp.reduction_tolerance = args["sqp-reduction-tolerance"].as<double>();
  if (args.count("sqp-feasibility-fraction"))
    sqp.feasibility_fraction = args["sqp-feasibility-fraction"].as<double>();
  std::string error;
  if (!cei.is_valid(&error)) {
    std::cerr << "bench-fidelity: " << error << "\n";
    return 2;
  }
  std::vector<PedestrianScenario> scenarios;
  const std::string names = args["scenario"].as<std::string>();
  if (names == "all") scenarios = pedestrian_scenarios();
  else {
    std::stringstream in(names);
    for (std::string n; std::getline(in, n, ',');) scenarios.push_back(find_pedestrian_scenario(n));
  }
  const int episodes = args["episodes"].as<int>();
  ParallelSummary run;
  const auto records = run_pedestrian_episodes(world, cei, scenarios, episodes, args["seed"].as<long>(),
                                               args["threads"].as<int>(), nullptr, {}, &run);
  const auto outcomes = outcomes_of(scenarios, records);
  std::vector<ScenarioOutcomes> reference;
  if (args.count("reference")) {
    for (const auto& o : scenario_outcomes(CsvTable::read(args["reference"].as<std::string>())))
      for (const auto& sc : scenarios)
        if (o.scenario == sc.name) reference.push_back(o);
  }
  std::printf(
      "| scenario | salsa [95 %% CI] | collisions | timeouts | failures / solves | ref salsa | z, p | "
      "ref collisions | z, p |\n|---|---|---|---|---|---|---|---|---|\n");
  FidelityVerdict verdict;
  if (!reference.empty()) verdict = compare_fidelity(reference, outcomes);
  for (std::size_t s = 0; s < outcomes.size(); ++s) {
    const ScenarioOutcomes& o = outcomes[s];
    const ProportionInterval ci = wilson_interval(o.salsas, o.episodes);
    std::printf("| %s | %ld [%.1f, %.1f] %% | %ld | %ld | %ld/%ld (%.1f %%) |", o.scenario.c_str(), o.salsas,
                100 * ci.lower, 100 * ci.upper, o.collisions, o.timeouts, o.solver_failures, o.solves,
                100.0 * o.solver_failures / o.solves);
    if (!reference.empty()) {
      const RateComparison& a = verdict.comparisons[2 * s];
      const RateComparison& b = verdict.comparisons[2 * s + 1];
      std::printf(" %ld | %+.2f, %.3g | %ld | %+.2f, %.3g |\n", a.reference_k, a.z.statistic, a.z.p_value,
                  b.reference_k, b.z.statistic, b.z.p_value);
    } else {
      std::printf(" | | | |\n");
    }
  }
  std::printf(
      "%s sqp(restarts %d, max_iterations %d, step_tolerance %g, reduction_tolerance %g, "
      "feasibility_fraction %g): %.1f s on %d threads\n",
      planner.c_str(), sqp.restarts, sqp.max_iterations, sqp.step_tolerance, sqp.reduction_tolerance,
      sqp.feasibility_fraction, run.wall_s, run.threads_used);
  if (!shadow_name.empty()) print_shadow(planner, shadow_name, shadow);
  return 0;
}
