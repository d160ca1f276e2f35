// `salsa fidelity --reference DIR --candidates DIR,...`: the fidelity table of
// the replan backends (docs/planner.md). Reads the episodes.csv and
// config.json of `salsa simulate` runs (one per backend, same scenarios,
// episodes and seed), writes fidelity.csv and fidelity.md. No model logic here.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <cxxopts.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/eval/planner_fidelity.hpp"
#include "salsa/eval/result_files.hpp"

namespace salsa::cli {
namespace {

namespace fs = std::filesystem;

// One simulate run: its backend's name, seed and outcomes.
struct BackendRun {
  fs::path dir;
  std::string planner;
  long seed = 0;
  std::vector<ScenarioOutcomes> outcomes;
};

BackendRun read_run(const fs::path& dir) {
  BackendRun run;
  run.dir = dir;
  const fs::path config = dir / "config.json", episodes = dir / "episodes.csv";
  for (const fs::path& p : {config, episodes})
    if (!fs::is_regular_file(p))
      throw UsageError(p.string() + " does not exist (give the --out folder of a `salsa simulate` run)");
  nlohmann::json j;
  try {
    std::ifstream in(config);
    j = nlohmann::json::parse(in);
    if (j.value("command", "") != "simulate")
      throw UsageError(config.string() + ": not a `salsa simulate` run (command is " +
                       j.value("command", std::string("missing")) + ")");
    run.planner = j.at("cei").at("planner").at("algorithm").get<std::string>();
    run.seed = j.at("seed").get<long>();
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(config.string() + ": " + e.what());
  }
  try {
    run.outcomes = scenario_outcomes(CsvTable::read(episodes));
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
  if (run.outcomes.empty()) throw UsageError(episodes.string() + " holds no episode");
  return run;
}

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string percent(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", 100.0 * x);
  return b;
}

std::string pvalue(double p) {
  char b[32];
  std::snprintf(b, sizeof b, p < 1e-3 ? "%.1e" : "%.3f", p);
  return b;
}

const RateComparison* find(const FidelityVerdict& v, const std::string& scenario, const std::string& rate) {
  for (const auto& c : v.comparisons)
    if (c.scenario == scenario && c.rate == rate) return &c;
  return nullptr;
}

void write_csv(const fs::path& path, const std::vector<BackendRun>& runs,
               const std::vector<FidelityVerdict>& verdicts) {
  CsvWriter w(path, {"planner",
                     "scenario",
                     "episodes",
                     "finished",
                     "collisions",
                     "out_of_bounds",
                     "timeouts",
                     "salsas",
                     "salsa_rate",
                     "salsa_lower95",
                     "salsa_upper95",
                     "collision_rate",
                     "collision_lower95",
                     "collision_upper95",
                     "switches_0",
                     "switches_1",
                     "switches_2",
                     "switches_3plus",
                     "solves",
                     "solver_failures",
                     "salsa_z",
                     "salsa_p",
                     "salsa_p_fisher",
                     "salsa_p_bonferroni",
                     "collision_z",
                     "collision_p",
                     "collision_p_fisher",
                     "collision_p_bonferroni"});
  for (std::size_t b = 0; b < runs.size(); ++b)
    for (const ScenarioOutcomes& o : runs[b].outcomes) {
      const ProportionInterval s = wilson_interval(o.salsas, o.episodes);
      const ProportionInterval c = wilson_interval(o.collisions, o.episodes);
      std::vector<CsvField> row = {runs[b].planner, o.scenario,      o.episodes,    o.finished,
                                   o.collisions,    o.out_of_bounds, o.timeouts,    o.salsas,
                                   s.estimate,      s.lower,         s.upper,       c.estimate,
                                   c.lower,         c.upper,         o.switches[0], o.switches[1],
                                   o.switches[2],   o.switches[3],   o.solves,      o.solver_failures};
      for (const char* rate : {"salsa", "collision"}) {
        const RateComparison* rc = b == 0 ? nullptr : find(verdicts[b - 1], o.scenario, rate);
        if (rc == nullptr) {
          for (int k = 0; k < 4; ++k) row.emplace_back(std::optional<double>{});
        } else {
          row.insert(row.end(), {rc->z.statistic, rc->z.p_value, rc->fisher.p_value, rc->p_bonferroni});
        }
      }
      w.write_row(row);
    }
  w.commit();
}

std::string markdown(const std::vector<BackendRun>& runs, const std::vector<FidelityVerdict>& verdicts) {
  std::string md =
      "| planner | scenario | finished | collisions [95 % CI] | timeouts | salsa [95 % CI] | "
      "switches 0/1/2/3+ | solver failures / solves | salsa vs " +
      runs[0].planner + ": z, p (Fisher p) | collisions vs " + runs[0].planner +
      ": z, p (Fisher p) |\n|---|---|---|---|---|---|---|---|---|---|\n";
  char line[1024];
  for (std::size_t b = 0; b < runs.size(); ++b)
    for (const ScenarioOutcomes& o : runs[b].outcomes) {
      const ProportionInterval s = wilson_interval(o.salsas, o.episodes);
      const ProportionInterval c = wilson_interval(o.collisions, o.episodes);
      std::string tests[2] = {"reference", "reference"};
      for (int k = 0; k < 2 && b > 0; ++k) {
        const RateComparison* rc = find(verdicts[b - 1], o.scenario, k == 0 ? "salsa" : "collision");
        char t[128];
        std::snprintf(t, sizeof t, "%+.2f, %s (%s)%s", rc->z.statistic, pvalue(rc->z.p_value).c_str(),
                      pvalue(rc->fisher.p_value).c_str(), rc->agrees ? "" : " **differs**");
        tests[k] = t;
      }
      std::snprintf(line, sizeof line,
                    "| %s | %s | %ld | %ld [%s, %s] %% | %ld | %ld [%s, %s] %% | %ld/%ld/%ld/%ld | %ld/%ld "
                    "(%s %%) | %s | %s |\n",
                    runs[b].planner.c_str(), o.scenario.c_str(), o.finished, o.collisions,
                    percent(c.lower).c_str(), percent(c.upper).c_str(), o.timeouts, o.salsas,
                    percent(s.lower).c_str(), percent(s.upper).c_str(), o.switches[0], o.switches[1],
                    o.switches[2], o.switches[3], o.solver_failures, o.solves,
                    percent(static_cast<double>(o.solver_failures) / static_cast<double>(o.solves)).c_str(),
                    tests[0].c_str(), tests[1].c_str());
      md += line;
    }
  md += "\n";
  for (std::size_t b = 1; b < runs.size(); ++b) {
    const FidelityVerdict& v = verdicts[b - 1];
    int differ = 0;
    for (const auto& c : v.comparisons) differ += c.agrees ? 0 : 1;
    std::snprintf(line, sizeof line,
                  "- **%s %s %s**: %d of %d comparisons differ at alpha %.2f after Bonferroni over %d "
                  "(pooled two-proportion z-test; p x %d < %.2f).\n",
                  runs[b].planner.c_str(), v.agrees ? "agrees with" : "does not agree with",
                  runs[0].planner.c_str(), differ, v.comparisons_count, v.alpha, v.comparisons_count,
                  v.comparisons_count, v.alpha);
    md += line;
  }
  return md;
}

}  // namespace

int run_fidelity(int argc, char** argv) {
  cxxopts::Options options(
      "salsa fidelity",
      "The fidelity table of the replan backends: per scenario and backend the outcomes, the salsa and "
      "collision rates with Wilson 95 % intervals, and for each candidate a pooled two-proportion z-test "
      "(and Fisher's exact test) against the reference on both rates, Bonferroni-corrected over all "
      "comparisons of that candidate. Reads the --out folders of `salsa simulate` runs with the same "
      "scenarios, episodes and seed; writes fidelity.csv and fidelity.md.\n\n"
      "usage: salsa fidelity --reference DIR --candidates DIR[,DIR...] [--out DIR]");
  // clang-format off
  options.add_options()
      ("reference", "simulate folder of the reference backend (ipopt)", cxxopts::value<std::string>())
      ("candidates", "simulate folders of the backends to compare, comma-separated", cxxopts::value<std::string>())
      ("alpha", "family-wise significance level", cxxopts::value<double>()->default_value("0.05"));
  // clang-format on
  add_common_options(options, "out/fidelity");
  const auto args = parse_or_throw(options, argc, argv);
  if (args.count("help")) {
    std::cout << options.help() << "\n";
    return 0;
  }
  const CommonArgs common = read_common(args);
  if (!args.count("reference") || !args.count("candidates"))
    throw UsageError("give --reference DIR and --candidates DIR[,DIR...] (see salsa fidelity --help)");
  const double alpha = args["alpha"].as<double>();
  if (!(alpha > 0.0 && alpha < 1.0)) throw UsageError("--alpha must be in (0, 1)");
  std::vector<BackendRun> runs = {read_run(args["reference"].as<std::string>())};
  for (const std::string& d : split_commas(args["candidates"].as<std::string>())) runs.push_back(read_run(d));
  if (runs.size() < 2) throw UsageError("--candidates names no folder");
  std::vector<FidelityVerdict> verdicts;
  for (std::size_t b = 1; b < runs.size(); ++b) {
    if (runs[b].seed != runs[0].seed)
      throw UsageError(runs[b].dir.string() + " was run with seed " + std::to_string(runs[b].seed) +
                       ", the reference with seed " + std::to_string(runs[0].seed) +
                       ": the backends must see the same noise streams");
    try {
      verdicts.push_back(compare_fidelity(runs[0].outcomes, runs[b].outcomes, alpha));
    } catch (const std::invalid_argument& e) {
      throw UsageError(runs[b].dir.string() + ": " + e.what());
    }
  }
  OutputFolder folder(common.out, "salsa fidelity");
  write_csv(folder.staging() / "fidelity.csv", runs, verdicts);
  const std::string md = markdown(runs, verdicts);
  write_text(folder.staging() / "fidelity.md", "# Replan backends against " + runs[0].planner + " (seed " +
                                                   std::to_string(runs[0].seed) + ")\n\n" + md);
  folder.commit();
  std::fputs(md.c_str(), stdout);
  std::printf("wrote %s and %s\n", (common.out / "fidelity.csv").string().c_str(),
              (common.out / "fidelity.md").string().c_str());
  return 0;
}

}  // namespace salsa::cli
