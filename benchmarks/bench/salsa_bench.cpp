// salsa-bench: the trainer comparison on the risk-averse reward (DESIGN). For
// every trainer and seed it runs `salsa train` at the same episode budget and
// evaluates the final policy with the MODEL 7 protocol (`salsa evaluate`, mean
// action), both in-process; then writes curves.csv, final.csv, summary.md, the
// statistics over seeds (aggregate.csv, aggregate_curves.csv: bench_aggregate.hpp)
// and (scripts/plot_bench.py) figures/learning_curves.svg|png,
// learning_curves_ci.svg|png and performance_profiles.svg|png. docs/sweeps.md.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "bench_aggregate.hpp"
#include "bench_time_to_result.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "experiment.hpp"
#include "salsa/core/mpi.hpp"
#include "salsa/eval/csv.hpp"

namespace salsa::cli {
namespace {

namespace fs = std::filesystem;

// One entry of --trainers: NAME[@SPACE]; the label is the entry as written.
struct TrainerSpec {
  std::string label, name, space;
  std::string family;  // the registry entry's family ("reinforce", "search")
  std::vector<std::pair<std::string, std::string>> options;  // train options (name, value; "" = flag)
};

struct BenchArgs {
  std::vector<TrainerSpec> trainers;
  std::vector<std::uint64_t> seeds;
  fs::path out;
  int eval_episodes = 200;
  std::uint64_t eval_seed = 1;
  int threads = 0;
  int eval_every = 0;  // [-] --eval-every of every run (0: off; then no time to result)
  bool force = false, traces = false, plot = true;
  BootstrapOptions bootstrap;         // the intervals of aggregate.csv
  std::vector<std::string> command;   // the exact command line
  std::vector<std::string> failures;  // runs that failed (message), reported in summary.md
};

// --train-arg values taken out of argv before cxxopts sees them (cxxopts
// would split them at commas, and they start with "--").
std::vector<std::string> take_train_args(std::vector<std::string>& args) {
  std::vector<std::string> taken, rest;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--train-arg") {
      if (i + 1 >= args.size())
        throw UsageError("--train-arg: needs a value LABEL=OPTIONS, e.g. 'cmaes=--population 20'");
      taken.push_back(args[++i]);
    } else if (args[i].rfind("--train-arg=", 0) == 0) {
      taken.push_back(args[i].substr(12));
    } else {
      rest.push_back(args[i]);
    }
  }
  args = rest;
  return taken;
}

// "--population 20 --no-wall-time" -> {(population, 20), (no-wall-time, "")}.
std::vector<std::pair<std::string, std::string>> parse_option_words(const std::string& text,
                                                                    const std::string& where) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (words[i].rfind("--", 0) != 0 || words[i].size() < 3)
      throw UsageError(where + ": '" + words[i] + "' is not an option; write '--name value' pairs");
    std::string name = words[i].substr(2), value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    } else if (i + 1 < words.size() && words[i + 1].rfind("--", 0) != 0) {
      value = words[++i];
    }
    out.emplace_back(name, value);
  }
  return out;
}

// Sets option `name` (replacing an earlier value).
void set_option(std::vector<std::pair<std::string, std::string>>& options, const std::string& name,
                const std::string& value) {
  for (auto& [n, v] : options)
    if (n == name) {
      v = value;
      return;
    }
  options.emplace_back(name, value);
}

// "reinforce,cmaes@subspace:200" -> specs; unknown names list the registry's.
std::vector<TrainerSpec> parse_trainers(const std::string& text, const TrainerRegistry& registry) {
  std::vector<TrainerSpec> specs;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    TrainerSpec s;
    s.label = item;
    const auto at = item.find('@');
    s.name = item.substr(0, at);
    if (at != std::string::npos) s.space = item.substr(at + 1);
    const TrainerEntry* entry = registry.find(s.name);
    if (entry == nullptr) {
      std::string valid;
      for (const std::string& t : registry.names()) valid += (valid.empty() ? "" : ", ") + t;
      throw UsageError("--trainers: '" + s.name + "' is not a trainer; valid: " + valid);
    }
    s.family = entry->family;
    if (at != std::string::npos && s.space.empty())
      throw UsageError("--trainers: '" + item + "': name a space after '@', e.g. cmaes@subspace:200");
    for (const TrainerSpec& other : specs)
      if (other.label == s.label) throw UsageError("--trainers: '" + item + "' is listed twice");
    specs.push_back(s);
  }
  if (specs.empty()) throw UsageError("--trainers: list at least one trainer, e.g. reinforce,openai-es");
  return specs;
}

// "1,2,3" -> {1, 2, 3}; "3" -> {1, 2, 3}.
std::vector<std::uint64_t> parse_seeds(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    std::size_t used = 0;
    unsigned long long v = 0;
    try {
      v = std::stoull(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || item[0] == '-')
      throw UsageError("--seeds '" + text + "': expected a count such as 3 or a list such as 1,2,3");
    seeds.push_back(v);
  }
  if (seeds.size() == 1 && text.find(',') == std::string::npos) {
    const std::uint64_t count = seeds[0];
    if (count == 0) throw UsageError("--seeds 0: give a count >= 1 or a list such as 1,2,3");
    seeds.clear();
    for (std::uint64_t s = 1; s <= count; ++s) seeds.push_back(s);
  }
  if (seeds.empty())
    throw UsageError("--seeds '" + text + "': expected a count such as 3 or a list such as 1,2,3");
  return seeds;
}

void add_bench_options(cxxopts::Options& o, const TrainerRegistry& registry) {
  std::string names;
  for (const TrainerEntry& e : registry.entries()) names += (names.empty() ? "" : ", ") + e.display_name();
  // clang-format off
  o.add_options()
      ("trainers", "comma-separated NAME[@SPACE] (SPACE: the trainer's --space); names: " + names,
                   cxxopts::value<std::string>()->default_value("reinforce,sep-cmaes,openai-es"))
      ("reward", "reward of every run: basic or risk-averse", cxxopts::value<std::string>()->default_value("risk-averse"))
      ("budget-episodes", "training episodes of every run (MODEL 7: 12000)", cxxopts::value<long>()->default_value("12000"))
      ("seeds", "training seeds: a count N (1..N) or a list such as 1,2,3", cxxopts::value<std::string>()->default_value("3"))
      ("space", "--space of every trainer without its own @SPACE (empty: train's default)", cxxopts::value<std::string>()->default_value(""))
      ("hidden", "--hidden of every run (empty: train's default, 256,256,256)", cxxopts::value<std::string>()->default_value(""))
      ("train-arg", "LABEL=OPTIONS: extra train options for the trainers with that label or name ('all': "
                    "every run, 'search': every search-family trainer), e.g. 'cmaes=--hidden 16,16 --population "
                    "20'; repeatable; applied all, search, name, label (a later value wins)", cxxopts::value<std::string>())
      ("eval-every", "pass --eval-every K to every trainer (periodic evaluation every K updates or generations) "
                     "and report the wall time to the paper's result (time_to_result.csv; 0: off)",
                     cxxopts::value<int>()->default_value("0"))
      ("eval-episodes", "evaluation episodes of the final policy (MODEL 7: 200)", cxxopts::value<int>()->default_value("200"))
      ("eval-seed", "evaluation seed (the same evaluation worlds for every run)", cxxopts::value<std::uint64_t>()->default_value("1"))
      ("bootstrap-resamples", "resamples of every bootstrap interval of aggregate.csv (>= 10)", cxxopts::value<int>()->default_value("2000"))
      ("bootstrap-seed", "seed of the bootstrap resamples", cxxopts::value<std::uint64_t>()->default_value("1"))
      ("threads", "OpenMP threads (0: all cores)", cxxopts::value<int>()->default_value("0"))
      ("out", "output folder (created)", cxxopts::value<std::string>()->default_value("results/bench"))
      ("force", "rerun runs whose outputs exist (otherwise they are reused)")
      ("traces", "also write traces.csv of every evaluation")
      ("no-plot", "do not draw figures/learning_curves.svg|png")
      ("dry-run", "list the runs and their train options; run nothing")
      ("h,help", "show this help");
  // clang-format on
}

// The train options of every trainer: common ones, then --train-arg 'all',
// then by name, then by label (a later value replaces an earlier one).
void resolve_trainer_options(BenchArgs& b, const cxxopts::ParseResult& args,
                             const std::vector<std::string>& train_args, const TrainerRegistry& registry) {
  const std::vector<std::string> known = train_option_names(registry);
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, std::string>>>> extra;
  for (const std::string& t : train_args) {
    const auto eq = t.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError("--train-arg '" + t +
                       "': expected LABEL=OPTIONS, e.g. 'cmaes=--population 20' or 'all=--batch 40'");
    const std::string label = t.substr(0, eq);
    bool matches = label == "all" || label == "search";
    for (const TrainerSpec& s : b.trainers) matches = matches || s.label == label || s.name == label;
    if (!matches)
      throw UsageError("--train-arg '" + t + "': '" + label +
                       "' is none of --trainers (nor 'all' or 'search')");
    extra.emplace_back(label, parse_option_words(t.substr(eq + 1), "--train-arg '" + t + "'"));
    for (const auto& [name, value] : extra.back().second)
      check_train_option(name, known, "--train-arg '" + t + "'");
  }
  const std::string reward = args["reward"].as<std::string>();
  const long budget = args["budget-episodes"].as<long>();
  if (budget <= 0) throw UsageError("--budget-episodes " + std::to_string(budget) + ": must be >= 1");
  b.eval_every = args["eval-every"].as<int>();
  if (b.eval_every < 0) throw UsageError("--eval-every " + std::to_string(b.eval_every) + ": must be >= 0");
  for (TrainerSpec& s : b.trainers) {
    set_option(s.options, "trainer", s.name);
    set_option(s.options, "reward", reward);
    set_option(s.options, "episodes", std::to_string(budget));
    if (b.eval_every > 0) set_option(s.options, "eval-every", std::to_string(b.eval_every));
    if (!args["hidden"].as<std::string>().empty())
      set_option(s.options, "hidden", args["hidden"].as<std::string>());
    const std::string space = s.space.empty() ? args["space"].as<std::string>() : s.space;
    if (!space.empty()) set_option(s.options, "space", space);
    const std::string p_all = "all", p_search = "search", p_name = "name";
    for (const std::string& pass : {p_all, p_search, p_name, std::string("label")})
      for (const auto& [label, opts] : extra) {
        const bool hit = pass == p_all      ? label == "all"
                         : pass == p_search ? label == "search" && s.family == "search"
                         : pass == p_name   ? label == s.name && label != s.label
                                            : label == s.label;
        if (hit)
          for (const auto& [n, v] : opts) set_option(s.options, n, v);
      }
  }
}

// Reads and validates every option before any run starts.
BenchArgs read_bench_args(const cxxopts::ParseResult& args, const std::vector<std::string>& train_args,
                          const TrainerRegistry& registry) {
  BenchArgs b;
  b.trainers = parse_trainers(args["trainers"].as<std::string>(), registry);
  b.seeds = parse_seeds(args["seeds"].as<std::string>());
  b.out = args["out"].as<std::string>();
  b.eval_episodes = read_positive(args, "eval-episodes");
  b.eval_seed = args["eval-seed"].as<std::uint64_t>();
  b.threads = args["threads"].as<int>();
  check_threads(b.threads);
  const std::string reward = args["reward"].as<std::string>();
  if (reward != "basic" && reward != "risk-averse")
    throw UsageError("--reward '" + reward + "': unknown; valid: basic, risk-averse");
  b.force = args.count("force") > 0;
  b.traces = args.count("traces") > 0;
  b.plot = args.count("no-plot") == 0;
  b.bootstrap.resamples = args["bootstrap-resamples"].as<int>();
  b.bootstrap.seed = args["bootstrap-seed"].as<std::uint64_t>();
  if (std::string error; !b.bootstrap.is_valid(&error)) throw UsageError("--bootstrap-resamples: " + error);
  resolve_trainer_options(b, args, train_args, registry);
  return b;
}

// The train argument list of a trainer.
std::vector<std::string> train_args_of(const TrainerSpec& s) {
  std::vector<std::string> a;
  for (const auto& [n, v] : s.options) {
    a.push_back("--" + n);
    if (!v.empty()) a.push_back(v);
  }
  return a;
}

// One finished run.
struct BenchRun {
  const TrainerSpec* trainer;
  std::uint64_t seed;
  fs::path dir;
  RunOutcome outcome;
};

// curves.csv: every run's curve.csv rows under its trainer and seed.
void write_curves(const fs::path& path, const std::vector<BenchRun>& runs) {
  const std::vector<std::string> cols = {"episodes",    "env_steps",    "wall_s",
                                         "mean_return", "success_rate", "mean_max_norm_risk"};
  std::vector<std::string> header = {"trainer", "seed"};
  header.insert(header.end(), cols.begin(), cols.end());
  CsvWriter out(path, header);
  for (const BenchRun& r : runs) {
    const CsvTable t = CsvTable::read(r.dir / "train" / "curve.csv");
    for (std::size_t i = 0; i < t.row_count(); ++i) {
      std::vector<CsvField> row = {r.trainer->label, r.seed};
      for (const std::string& c : cols) row.emplace_back(t.has_column(c) ? t.column(c)[i] : std::string());
      out.write_row(row);
    }
  }
  out.commit();
}

// A double or an empty field.
CsvField field(double v) { return std::isfinite(v) ? CsvField(v) : CsvField(std::nullopt); }

// Training episodes per second of wall time.
double episodes_per_s(const RunMetrics& m) {
  return m.train_wall_s > 0 ? m.train_episodes / m.train_wall_s : std::numeric_limits<double>::quiet_NaN();
}

// final.csv: one row per trainer and seed.
void write_final(const fs::path& path, const std::vector<BenchRun>& runs) {
  std::vector<std::string> header = {"trainer", "algorithm", "space", "seed"};
  for (const MetricInfo& m : run_metric_infos()) header.push_back(m.name);
  header.insert(header.end(), {"episodes_per_s", "eval_wall_s", "run_dir"});
  CsvWriter out(path, header);
  for (const BenchRun& r : runs) {
    std::string space;
    for (const auto& [n, v] : r.trainer->options)
      if (n == "space") space = v;
    std::vector<CsvField> row = {r.trainer->label, r.trainer->name, space, r.seed};
    for (const MetricInfo& m : run_metric_infos()) row.push_back(field(r.outcome.metrics.*(m.field)));
    row.insert(row.end(),
               {field(episodes_per_s(r.outcome.metrics)), field(r.outcome.eval_wall_s), r.dir.string()});
    out.write_row(row);
  }
  out.commit();
}

// "0.95 [0.9, 1]" (median [q25, q75] across seeds).
std::string spread_text(const std::vector<double>& v) {
  const Spread s = spread_of(v);
  if (s.count == 0) return "-";
  if (s.count == 1) return format_number(s.median);
  return format_number(s.median) + " [" + format_number(s.q25) + ", " + format_number(s.q75) + "]";
}

// The paper's result for the risk-averse agent (MODEL 7), for the final policy and in time.
bool meets_paper_result(const RunMetrics& m) {
  return ResultCriterion{}.met(m.success_rate, m.threshold_reached_rate);
}

// The per-trainer table of summary.md (and stdout).
std::string summary_table(const BenchArgs& b, const std::vector<BenchRun>& runs) {
  std::string md =
      "| trainer | seeds | success rate | normalised max risk | CEI effort | paper's result | "
      "episodes to 95 % success | train wall s | env steps | episodes/s |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const TrainerSpec& t : b.trainers) {
    std::vector<double> success, risk, effort, to95, wall, steps, rate;
    int reached = 0, paper = 0;
    for (const BenchRun& r : runs) {
      if (r.trainer != &t) continue;
      const RunMetrics& m = r.outcome.metrics;
      success.push_back(m.success_rate);
      risk.push_back(m.max_norm_risk);
      effort.push_back(m.cei_effort);
      to95.push_back(m.episodes_to_target);
      reached += std::isfinite(m.episodes_to_target);
      wall.push_back(m.train_wall_s);
      steps.push_back(m.env_steps);
      rate.push_back(episodes_per_s(m));
      paper += meets_paper_result(m);
    }
    if (success.empty()) continue;
    md += "| " + t.label + " | " + std::to_string(success.size()) + " | " + spread_text(success) + " | " +
          spread_text(risk) + " | " + spread_text(effort) + " | " + std::to_string(paper) + "/" +
          std::to_string(success.size()) + " | " + spread_text(to95) + " (" + std::to_string(reached) + "/" +
          std::to_string(success.size()) + " reached) | " + spread_text(wall) + " | " + spread_text(steps) +
          " | " + spread_text(rate) + " |\n";
  }
  return md;
}

// summary.md: the table, the definitions, the statistics over seeds and the exact commands.
void write_summary(const BenchArgs& b, const std::vector<BenchRun>& runs, const std::string& intervals) {
  std::string md =
      "# Trainer comparison (salsa-bench)\n\nCommand:\n\n    " + shell_join(b.command) + "\n\n" +
      summary_table(b, runs) + "\nMedian [q25, q75] across seeds. Per run: success rate = fraction of the " +
      std::to_string(b.eval_episodes) +
      " evaluation episodes (MODEL 7 protocol, mean action, evaluation seed " + std::to_string(b.eval_seed) +
      ") that ended `finished`; normalised max risk and CEI effort (steer_input_0 + "
      "sidestep_input_0) are medians over those episodes; paper's result = seeds whose final policy "
      "finishes >= 95 % of the evaluation episodes with the CEI pedestrian at its threshold in <= 10 % "
      "of them (the risk-averse agent of MODEL 7); episodes to 95 % success = `episodes` "
      "of the first curve.csv row (one batch or generation) with success_rate >= 0.95 (medians "
      "over the seeds that reached it); train wall s, env steps and episodes/s from the last curve.csv row. "
      "Per-run numbers: final.csv; learning curves: curves.csv, figures/learning_curves.svg.\n\n" +
      intervals +
      "\nTraining commands (each run adds --seed S --threads T --out runs/<trainer>/seed-S/train; its "
      "run.json "
      "holds the exact train and evaluate commands):\n\n";
  for (const TrainerSpec& t : b.trainers) md += "    salsa train " + shell_join(train_args_of(t)) + "\n";
  if (!b.failures.empty()) {
    md += "\nFailed runs (left out of the table):\n\n";
    for (const std::string& f : b.failures) md += "- " + f + "\n";
  }
  write_text(b.out / "summary.md", md);
}

// The finished runs grouped by trainer, in --trainers order (trainers without a run left out).
std::vector<TrainerRuns> runs_by_trainer(const BenchArgs& b, const std::vector<BenchRun>& runs) {
  std::vector<TrainerRuns> out;
  for (const TrainerSpec& t : b.trainers) {
    TrainerRuns g;
    g.label = t.label;
    for (const BenchRun& r : runs) {
      if (r.trainer != &t) continue;
      g.metrics.push_back(r.outcome.metrics);
      g.paper.push_back(meets_paper_result(r.outcome.metrics));
      g.curve_files.push_back(r.dir / "train" / "curve.csv");
    }
    if (!g.metrics.empty()) out.push_back(std::move(g));
  }
  return out;
}

// Each trainer's time to the paper's result, from its runs' curve.csv (--eval-every on).
std::vector<TrainerTimes> times_by_trainer(const BenchArgs& b, const std::vector<BenchRun>& runs) {
  std::vector<TrainerTimes> out;
  for (const TrainerSpec& t : b.trainers) {
    TrainerTimes g;
    g.label = t.label;
    for (const BenchRun& r : runs) {
      if (r.trainer != &t) continue;
      g.seeds.push_back(r.seed);
      g.runs.push_back(read_time_to_result(CsvTable::read(r.dir / "train" / "curve.csv"), ResultCriterion{}));
    }
    if (!g.runs.empty()) out.push_back(std::move(g));
  }
  return out;
}

// Writes curves.csv, final.csv, aggregate.csv, aggregate_curves.csv, summary.md (and, with
// --eval-every, time_to_result.csv) from the finished runs.
void write_outputs(const BenchArgs& b, const std::vector<BenchRun>& runs) {
  write_curves(b.out / "curves.csv", runs);
  write_final(b.out / "final.csv", runs);
  std::string sections = write_aggregates(b.out, runs_by_trainer(b, runs), b.bootstrap);
  if (b.eval_every > 0)
    sections += "\n" + write_time_to_result(b.out, times_by_trainer(b, runs), ResultCriterion{}, b.bootstrap);
  write_summary(b, runs, sections);
}

// Draws the figures with scripts/plot_bench.py; a warning when it cannot.
void draw_figures(const fs::path& out) {
  const std::string src = SALSA_SOURCE_DIR;
  const std::string cmd = "py=$(bash '" + src + "/scripts/find_python.sh') && \"$py\" '" + src +
                          "/scripts/plot_bench.py' '" + out.string() + "' 1>&2";
  if (std::system(cmd.c_str()) != 0)
    std::fprintf(stderr,
                 "salsa-bench: warning: the figures were not drawn; run: $(bash scripts/find_python.sh) "
                 "scripts/plot_bench.py %s\n",
                 out.string().c_str());
}

// Every trainer for every seed (seed-major), rewriting the tables after each
// run; returns 0, or the exit code of an interrupted training (130).
int run_comparison(BenchArgs& b, std::vector<BenchRun>& runs) {
  const auto spec_of = [&](std::uint64_t seed, const TrainerSpec& t) {
    return RunSpec{t.label,
                   train_args_of(t),
                   seed,
                   b.out / "runs" / safe_name(t.label) / ("seed-" + std::to_string(seed)),
                   b.eval_episodes,
                   b.eval_seed,
                   b.threads,
                   b.traces};
  };
  std::vector<RunSpec> all;
  for (std::uint64_t seed : b.seeds)
    for (const TrainerSpec& t : b.trainers) all.push_back(spec_of(seed, t));
  const bool ranks = salsa::mpi::size() > 1;
  if (!run_specs_on_ranks(all, RunContext{b.force, 0.95})) return 0;  // rank 0 goes on alone
  std::optional<salsa::mpi::SoloScope> solo;  // rank 0 reads the runs' files as one process
  if (ranks) solo.emplace();
  const RunContext context{b.force && !ranks, 0.95};  // the runs the ranks just made are reused
  const std::size_t total = b.seeds.size() * b.trainers.size();
  std::size_t started = 0;
  for (std::uint64_t seed : b.seeds) {
    for (const TrainerSpec& t : b.trainers) {
      const RunSpec spec = spec_of(seed, t);
      std::fprintf(stderr, "[salsa-bench] run %zu/%zu: %s seed %llu\n", ++started, total, t.label.c_str(),
                   static_cast<unsigned long long>(seed));
      RunOutcome outcome;
      try {
        outcome = run_or_reuse(spec, context);
      } catch (const UsageError&) {
        throw;
      } catch (const std::exception& e) {  // e.g. a NaN stop: the comparison goes on without this run
        std::fprintf(stderr, "salsa-bench: run failed: %s\n", e.what());
        b.failures.push_back(e.what());
        continue;
      }
      if (outcome.exit_code != 0) {
        if (!runs.empty()) write_outputs(b, runs);
        std::fprintf(stderr,
                     "salsa-bench: interrupted during %s seed %llu; rerun the same command to continue "
                     "(finished runs are reused, the unfinished training resumes)\n",
                     t.label.c_str(), static_cast<unsigned long long>(seed));
        return outcome.exit_code;
      }
      runs.push_back({&t, seed, spec.dir, outcome});
      write_outputs(b, runs);
    }
  }
  return 0;
}

int run_bench(int argc, char** argv, const TrainerRegistry& registry) {
  std::vector<std::string> all = argv_strings(argc, argv);
  std::vector<std::string> rest(all.begin() + 1, all.end());
  const std::vector<std::string> train_args = take_train_args(rest);
  cxxopts::Options options("salsa-bench",
                           "The trainer comparison: trains every trainer for every seed at the same episode "
                           "budget (salsa train), evaluates each final policy with the MODEL 7 protocol "
                           "(salsa evaluate, mean action), writes curves.csv, final.csv, summary.md and "
                           "figures/learning_curves.svg|png. Finished runs are reused (--force reruns).");
  add_bench_options(options, registry);
  std::vector<std::string> storage = {"salsa-bench"};
  storage.insert(storage.end(), rest.begin(), rest.end());
  std::vector<char*> cargv;
  for (std::string& s : storage) cargv.push_back(s.data());
  const auto args = parse_or_throw(options, static_cast<int>(cargv.size()), cargv.data());
  if (args.count("help")) {
    std::cout << options.help() << "\n";
    return 0;
  }
  BenchArgs b = read_bench_args(args, train_args, registry);
  b.command = all;
  b.command[0] = "salsa-bench";
  if (args.count("dry-run")) {
    for (const TrainerSpec& t : b.trainers)
      std::printf("%s: salsa train %s\n", t.label.c_str(), shell_join(train_args_of(t)).c_str());
    std::printf("%zu trainers x %zu seeds, %d evaluation episodes each, into %s\n", b.trainers.size(),
                b.seeds.size(), b.eval_episodes, b.out.string().c_str());
    return 0;
  }
  OutputFolder folder(b.out, "salsa-bench");
  folder.commit();  // finished runs are results: a later failure keeps them (rerun to continue)
  std::vector<BenchRun> runs;
  if (const int code = run_comparison(b, runs); code != 0) return code;
  if (!salsa::mpi::is_root()) return 0;  // the other ranks ran their share; rank 0 writes
  if (runs.empty()) throw std::runtime_error("every run failed; see the messages above");
  write_outputs(b, runs);
  if (b.plot) draw_figures(b.out);
  std::printf("%s\nwrote %s, %s, %s\n", summary_table(b, runs).c_str(),
              (b.out / "summary.md").string().c_str(), (b.out / "final.csv").string().c_str(),
              (b.out / "curves.csv").string().c_str());
  if (!b.failures.empty()) {
    std::fprintf(stderr, "salsa-bench: %zu run(s) failed; see %s\n", b.failures.size(),
                 (b.out / "summary.md").string().c_str());
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace salsa::cli

namespace {

// The comparison; its exit code.
int run_main(int argc, char** argv) {
  try {
    return salsa::cli::run_bench(argc, argv, salsa::builtin_trainers());
  } catch (const salsa::cli::UsageError& e) {
    if (salsa::mpi::is_root()) std::fprintf(stderr, "salsa-bench: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(salsa::mpi::error_stream(), "salsa-bench%s: failed: %s\n", salsa::mpi::rank_tag().c_str(),
                 e.what());
    return 1;
  }
}

}  // namespace

// MPI starts here when the build has it and mpirun (or srun) started the process.
int main(int argc, char** argv) {
  const salsa::mpi::Session mpi_session(&argc, &argv);
  return salsa::mpi::finish(run_main(argc, argv));
}
