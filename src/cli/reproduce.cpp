// `salsa reproduce [--quick]`: the paper's whole result (MODEL 7) in one
// command: train the basic and the risk-averse REINFORCE agents, evaluate them
// and the social forces robot, run the statistics, draw the figures and write
// report.md. Each stage runs the same code as its own command (salsa train,
// salsa evaluate, salsa stats, scripts/plot_paper.py) and is skipped when its
// outputs exist and were made with the same options and inputs (stages.json).
// No model logic here.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli_common.hpp"
#include "commands.hpp"
#include "salsa/core/hash.hpp"
#include "salsa/core/clock.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/eval/paper_claims.hpp"
#include "salsa/eval/result_files.hpp"
#include "salsa/eval/run_metrics.hpp"
#include "salsa/eval/seed_claims.hpp"
#include "salsa/rl/parallel.hpp"
#include "salsa/train/reinforce.hpp"
#include "experiment.hpp"
#include "stats.hpp"

namespace salsa::cli {

namespace {

namespace fs = std::filesystem;

// The paper's protocol (MODEL 7) and the quick smoke version.
constexpr long kPaperTrainEpisodes = 12000;
constexpr int kPaperEvalEpisodes = 200;
constexpr long kQuickTrainEpisodes = 3000;
constexpr int kQuickEvalEpisodes = 50;

struct ReproduceArgs {
  CommonArgs common;
  bool quick = false;
  bool force = false;
  bool figures = true;
  bool replay = true;  // the replay page (replay.html)
  int seeds = 1;       // [-] training seeds: seed, seed + 1, ..., seed + seeds - 1
  long train_episodes = kPaperTrainEpisodes;
  int eval_episodes = kPaperEvalEpisodes;
  std::string hidden = "256,256,256";
  std::string planner = "sqp";
  std::string policy_choice = "best";  // "best" (policy_best.bin, train --eval-every) or "final" (policy.bin)
  int best_eval_size = 500;  // [-] episodes of each periodic evaluation when policy_choice is "best"
};

// Updates between the periodic evaluations of training when --policy-choice best
// (fewer when the run has fewer updates, so that there is a best checkpoint).
// Every 50 updates of 500 episodes: 12 evaluations that can tell a policy that
// collides in 0.5 % of its episodes from one that does not (results/reinforce/report.md).
constexpr int kBestEvalEvery = 50;

// --eval-every for a training of `episodes` in batches of 20.
long best_eval_every(long episodes) {
  return std::clamp(episodes / 20, 1L, static_cast<long>(kBestEvalEvery));
}

// One robot of the comparison: its label, how it is trained (if at all) and evaluated.
struct Robot {
  std::string label;   // "social-forces", "basic", "risk-averse"
  std::string reward;  // "" for social forces (not trained)
};

const Robot kRobots[] = {{"social-forces", ""}, {"basic", "basic"}, {"risk-averse", "risk-averse"}};

// What a stage did, for the report.
struct StageRecord {
  std::string name;
  std::string command;   // the equivalent command line
  double wall_s = 0.0;   // [s] of the run that made the outputs
  bool skipped = false;  // outputs were up to date
  long work = 0;         // [-] episodes it ran (0: not an episode stage)
};

// FNV-1a 64 over a file's bytes: whether an input changed since the stage ran.
std::string file_digest(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return "missing";
  std::uint64_t h = kFnv1a64OffsetBasis;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    h = fnv1a64(buf, static_cast<std::size_t>(in.gcount()), h);
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

// The stage key of a command: its words without --threads (no result depends on it).
std::string stage_key(const std::vector<std::string>& words) {
  std::string key = SALSA_VERSION;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (words[i] == "--threads") {
      ++i;
      continue;
    }
    key += ' ' + words[i];
  }
  return key;
}

// Runs `run` with stdout going to `log` (the stage's own summary), so that
// the terminal shows the stages' progress (stderr) and reproduce's summary.
int with_stdout_to(const fs::path& log, const std::function<int()>& run) {
  fs::create_directories(log.parent_path());
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write the stage log " + log.string());
  RedirectStdout redirect(fd);
  close(fd);  // stdout holds its own duplicate
  return run();
}

// stages.json: per stage the key (options + input digests) of the run that
// made its outputs and that run's wall time.
class StageLedger {
 public:
  explicit StageLedger(fs::path path) : path_(std::move(path)) {
    if (!fs::exists(path_)) return;
    try {
      std::ifstream in(path_);
      json_ = nlohmann::json::parse(in);
    } catch (const std::exception&) {
      json_ = nlohmann::json::object();  // unreadable: every stage reruns
    }
  }
  bool up_to_date(const std::string& stage, const std::string& key,
                  const std::vector<fs::path>& outputs) const {
    if (!json_.contains(stage) || json_[stage].value("key", "") != key) return false;
    for (const auto& o : outputs)
      if (!fs::exists(o)) return false;
    return true;
  }
  double wall_s(const std::string& stage) const {
    return json_.contains(stage) ? json_[stage].value("wall_s", 0.0) : 0.0;
  }
  void record(const std::string& stage, const std::string& key, double wall_s) {
    json_[stage] = {{"key", key}, {"wall_s", wall_s}};
    write_json(path_, json_);
  }
  void forget(const std::string& stage) {
    if (json_.contains(stage)) json_.erase(stage);
    write_json(path_, json_);
  }

 private:
  fs::path path_;
  nlohmann::json json_ = nlohmann::json::object();
};

// Runs one stage unless it is up to date; `run` returns the command's exit code.
class StageRunner {
 public:
  StageRunner(const ReproduceArgs& a, int total)
      : a_(a), total_(total), ledger_(a.common.out / "stages.json") {}

  // `key` identifies options and inputs; `outputs` must exist afterwards.
  void stage(const std::string& name, const std::string& command, const std::string& key,
             const std::vector<fs::path>& outputs, long work, const std::function<int()>& run) {
    ++index_;
    StageRecord r{name, command, 0.0, false, work};
    if (!a_.force && ledger_.up_to_date(name, key, outputs)) {
      r.skipped = true;
      r.wall_s = ledger_.wall_s(name);
      std::fprintf(stderr, "[%d/%d] %s: up to date (made in %.1f s), skipped; --force reruns it\n", index_,
                   total_, name.c_str(), r.wall_s);
      records_.push_back(r);
      return;
    }
    std::fprintf(stderr, "[%d/%d] %s: %s\n", index_, total_, name.c_str(), command.c_str());
    ledger_.forget(name);
    const auto t0 = std::chrono::steady_clock::now();
    const int code = with_stdout_to(a_.common.out / "logs" / (name + ".log"), run);
    r.wall_s = seconds_since(t0);
    if (code != 0)
      throw std::runtime_error("stage " + name + " stopped with exit code " + std::to_string(code) +
                               "; rerun `salsa reproduce` with the same options to continue");
    for (const auto& o : outputs)
      if (!fs::exists(o)) throw std::runtime_error("stage " + name + " did not write " + o.string());
    ledger_.record(name, key, r.wall_s);
    std::fprintf(stderr, "[%d/%d] %s: done in %.1f s (its output: logs/%s.log)\n", index_, total_,
                 name.c_str(), r.wall_s, name.c_str());
    records_.push_back(r);
  }
  const std::vector<StageRecord>& records() const { return records_; }

 private:
  const ReproduceArgs& a_;
  int total_;
  int index_ = 0;
  StageLedger ledger_;
  std::vector<StageRecord> records_;
};

ReproduceArgs read_reproduce_args(const cxxopts::ParseResult& args) {
  ReproduceArgs a;
  a.common = read_common(args);
  a.quick = args.count("quick") > 0;
  a.force = args.count("force") > 0;
  a.figures = args.count("no-figures") == 0;
  a.replay = args.count("no-replay") == 0;
  if (args.count("seeds")) a.seeds = read_positive(args, "seeds");
  a.train_episodes = a.quick ? kQuickTrainEpisodes : kPaperTrainEpisodes;
  a.eval_episodes = a.quick ? kQuickEvalEpisodes : kPaperEvalEpisodes;
  if (args.count("train-episodes")) {
    a.train_episodes = args["train-episodes"].as<long>();
    if (a.train_episodes <= 0)
      throw UsageError("--train-episodes " + std::to_string(a.train_episodes) +
                       ": must be a positive number");
  }
  if (args.count("eval-episodes")) a.eval_episodes = read_positive(args, "eval-episodes");
  a.hidden = args["hidden"].as<std::string>();
  a.planner = args["planner"].as<std::string>();
  parse_planner(a.planner);  // validate before any stage runs
  a.policy_choice = args["policy-choice"].as<std::string>();
  if (a.policy_choice != "final" && a.policy_choice != "best")
    throw UsageError("--policy-choice '" + a.policy_choice +
                     "': unknown; valid: final (policy.bin), best (policy_best.bin)");
  a.best_eval_size = read_positive(args, "best-eval-size");
  return a;
}

// Where the CEI pedestrian's maximum risk occurs in an evaluation: episodes in
// which no later step exceeds the risk of the first (traces.csv, agent 0). A
// robot cannot lower that first value, which the start positions set.
struct RiskPeak {
  int episodes = 0;       // [-] episodes with a CEI risk in the traces
  int at_first_step = 0;  // [-] of which the maximum is the first step's risk
};

RiskPeak read_risk_peak(const fs::path& traces) {
  const CsvTable t = CsvTable::read(traces);
  const auto& episode = t.column("episode");
  const auto& agent = t.column("agent");
  const auto risk = t.numeric_column("risk_before");
  std::map<std::string, std::pair<double, double>> first_and_max;  // episode -> (first, max)
  for (std::size_t row = 0; row < t.row_count(); ++row) {
    if (agent[row] != "0" || !risk[row]) continue;
    auto [it, fresh] = first_and_max.try_emplace(episode[row], *risk[row], *risk[row]);
    if (!fresh) it->second.second = std::max(it->second.second, *risk[row]);
  }
  RiskPeak p;
  for (const auto& [ep, v] : first_and_max) {
    ++p.episodes;
    p.at_first_step += v.second <= v.first;
  }
  return p;
}

// The episodes of an evaluation with the median, the highest and the lowest
// normalised max risk (ties: the lower index), sorted by index, each once.
std::vector<int> representative_episodes(const fs::path& episodes_csv) {
  const CsvTable t = CsvTable::read(episodes_csv);
  const auto risk = t.numeric_column("max_norm_risk_0");
  const auto index = t.numeric_column("episode");
  std::vector<std::pair<double, int>> ranked;
  for (std::size_t r = 0; r < t.row_count(); ++r)
    if (risk[r] && index[r]) ranked.emplace_back(*risk[r], static_cast<int>(*index[r]));
  if (ranked.empty()) throw std::runtime_error(episodes_csv.string() + ": no episode with a max_norm_risk_0");
  std::sort(ranked.begin(), ranked.end());
  std::vector<int> out = {ranked[(ranked.size() - 1) / 2].second, ranked.back().second,
                          ranked.front().second};
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Throws unless the rerun's rows of `episodes` hold the evaluation's end states and max risks.
void check_same_episodes(const fs::path& evaluation, const fs::path& rerun,
                         const std::vector<int>& episodes) {
  const CsvTable a = CsvTable::read(evaluation), b = CsvTable::read(rerun);
  for (int e : episodes)
    for (const char* c : {"seed", "end_state", "max_norm_risk_0"})
      if (a.column(c).at(e) != b.column(c).at(e))
        throw std::runtime_error("the replay rerun of episode " + std::to_string(e) + " differs from " +
                                 evaluation.string() + " in " + c + " (" + b.column(c).at(e) + " vs " +
                                 a.column(c).at(e) + "): the evaluation is stale; rerun with --force");
}

// `words` with the value of `option` set to `value` (appended when absent).
std::vector<std::string> with_option(std::vector<std::string> words, const std::string& option,
                                     const std::string& value) {
  const auto it = std::find(words.begin(), words.end(), option);
  if (it != words.end() && it + 1 != words.end()) *(it + 1) = value;
  else words.insert(words.end(), {option, value});
  return words;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// report.md: set-up, per-robot table, statistics, figures, paper comparison, stage times.
// Long because it is the report's text, section by section; split, the
// template would be scattered over functions that each print one paragraph.
std::string report_markdown(const ReproduceArgs& a, const std::vector<std::string>& argv_words,
                            const EvaluationComparison& c, const std::vector<RunMetrics>& training,
                            const std::vector<RiskPeak>& peaks, const std::vector<StageRecord>& stages,
                            double total_wall_s) {
  std::ostringstream md;
  md << "# salsa reproduce: the paper's evaluation (MODEL 7)\n\n";
  if (a.quick || a.train_episodes != kPaperTrainEpisodes || a.eval_episodes != kPaperEvalEpisodes)
    md << "> **Reduced run" << (a.quick ? " (`--quick`)" : "") << ":** " << a.train_episodes
       << " training episodes per agent (paper: 12,000) and " << a.eval_episodes
       << " evaluation episodes per robot (paper: 200). A smoke test of the pipeline; its numbers are not "
          "the paper's "
          "protocol.\n\n";
  md << "Produced by `" << shell_join(argv_words) << "` (salsa " << SALSA_VERSION << "). "
     << "Every stage below lists the command it is equivalent to; every option used is in the stage's "
        "`config.json`.\n\n"
     << "> **One training seed:** this run is an example. Whether a claim holds depends on the seed; "
        "`salsa reproduce --seeds N` counts, per claim, the seeds in which it holds (docs/reproduce.md).\n\n";
  md << "## Set-up\n\n"
     << "- Training (MODEL 7): REINFORCE, AdamW, batches of 20 episodes, gamma 0.99, " << a.train_episodes
     << " episodes per agent, curriculum 1000 episodes without a pedestrian, 1000 with a stationary one, "
        "then the CEI "
        "pedestrian; threshold ~ U[0.6, 0.9], start offsets ~ U[-0.4, 0.4] m; network 13-["
     << a.hidden << "]-2; seed " << a.common.seed << ". The learning rate is "
     << fmt("%g", reinforce_adamw_defaults().lr) << ", not the paper's 1e-3 (docs/training.md).\n"
     << (a.policy_choice == "best"
             ? "- Evaluated policy: each training's best checkpoint (`policy_best.bin`: every " +
                   std::to_string(best_eval_every(a.train_episodes)) + " updates, " +
                   std::to_string(a.best_eval_size) +
                   " mean-action CEI episodes of their own seed stream, the latest of the evaluations "
                   "with the highest success; the criterion is in `train-*/config.json`), not its final "
                   "`policy.bin`.\n"
             : std::string())
     << "- Rewards (MODEL 6): `basic`; `risk-averse` adds -0.1 x the CEI pedestrian's perceived risk per "
        "step.\n"
     << "- Evaluation (MODEL 7): " << a.eval_episodes
     << " episodes per robot, mean action, threshold ~ U[0.6, 0.7], start offsets ~ U[-0.1, 0.1] m, until "
        "both "
        "agents finish or fail; CEI replan solver `"
     << a.planner << "`; seed " << a.common.seed << ".\n"
     << "- Statistics: Kruskal-Wallis H (tie corrected, chi-square p) across the three robots, Dunn pairs "
        "with "
        "Bonferroni correction (docs/statistics.md).\n\n";

  md << "## Training\n\n| agent | episodes | env steps | training wall time | last batch: mean return | last "
        "batch: success |\n"
        "|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < training.size(); ++i) {
    const auto& t = training[i];
    md << "| " << kRobots[i + 1].label << " | " << fmt("%.0f", t.train_episodes) << " | "
       << fmt("%.0f", t.env_steps) << " | "
       << (std::isfinite(t.train_wall_s) ? fmt("%.1f s", t.train_wall_s) : "") << " | "
       << fmt("%.2f", t.final_train_return) << " | " << fmt("%.0f %%", 100.0 * t.final_train_success)
       << " |\n";
  }
  md << "\nLearning curves: `train-basic/curve.csv`, `train-risk-averse/curve.csv`.\n\n";

  md << "## Evaluation per robot\n\nMedian [q25, q75] over the episodes where the metric applies.\n\n"
        "| robot | finished | collision | out of bounds | timeout | CEI at its threshold |";
  for (const auto& m : c.metrics)
    md << " " << m.metric.title << (m.metric.unit == "-" ? "" : " [" + m.metric.unit + "]") << " |";
  md << "\n|---|---|---|---|---|---|";
  for (std::size_t k = 0; k < c.metrics.size(); ++k) md << "---|";
  md << "\n";
  for (std::size_t g = 0; g < c.samples.size(); ++g) {
    const auto& s = c.samples[g];
    md << "| " << s.label << " | " << s.finished << "/" << s.episodes << " | " << s.collision << " | "
       << s.out_of_bounds << " | " << s.timeout << " | " << s.threshold_reached << "/" << s.episodes << " |";
    for (const auto& m : c.metrics)
      md << " " << fmt("%.3g", m.median[g]) << " [" << fmt("%.3g", m.q25[g]) << ", " << fmt("%.3g", m.q75[g])
         << "] |";
    md << "\n";
  }

  md << "\n## Statistics\n\n| metric | Kruskal-Wallis | ";
  const auto& pairs0 = c.metrics.front().dunn.pairs;
  for (const auto& p : pairs0)
    md << c.samples[p.i].label << " vs " << c.samples[p.j].label << ": z, p (Bonferroni) | ";
  md << "\n|---|---|";
  for (std::size_t k = 0; k < pairs0.size(); ++k) md << "---|";
  md << "\n";
  for (const auto& m : c.metrics) {
    const auto& kw = m.kruskal_wallis;
    md << "| " << m.metric.title << " | "
       << (kw.defined ? "H(" + std::to_string(kw.df) + ") = " + fmt("%.2f", kw.h) + ", p = " +
                            format_p_value(kw.p_value) + ", eps^2 = " + fmt("%.3f", kw.epsilon_squared)
                      : "undefined: " + kw.message)
       << " | ";
    for (const auto& p : m.dunn.pairs)
      md << fmt("%.2f", p.z) << ", " << format_p_value(p.p_adjusted) << " | ";
    md << "\n";
  }
  md << "\nThe paper's metric, normalised max risk, is the headline and the one its claims are checked on. "
        "The last three rows are metrics beside it (docs/statistics.md): the max after the first second "
        "(the start-position floor left out), the mean until the agents pass, and the max as the public "
        "reference code records it (the risk after the replan on replan steps).\n"
        "\nThe full tables (medians, IQRs, median differences) are in `stats.md` and `stats.json`.\n\n";

  md << "## Figures\n\n";
  if (a.figures) {
    md << "Drawn by `$(bash scripts/find_python.sh) scripts/plot_paper.py " << a.common.out.string()
       << "`.\n\n"
       << "![position traces](figures/traces.png)\n\n*Position traces per robot: the CEI pedestrian and the "
          "robot, "
          "coloured until they pass, grey after.*\n\n"
       << "![normalised max risk](figures/risk.png)\n\n*Normalised max risk of the CEI pedestrian per robot: "
          "every "
          "episode a dot, the IQR dashed, its threshold at 1.0.*\n\n"
       << "![CEI effort](figures/effort.png)\n\n*The CEI pedestrian's cumulative steering and sidestepping "
          "input "
          "per robot.*\n\n";
  } else {
    md << "Not drawn (`--no-figures`).\n\n";
  }
  if (a.replay)
    md << "**Replay:** [replay.html](replay.html) animates, per robot, the episodes with the median, the "
          "highest "
          "and the lowest normalised max risk: both agents, the CEI pedestrian's plan, belief and risk step "
          "by "
          "step (one self-contained page; docs/replay.md).\n\n";

  // The paper comparison: each claim checked against our numbers, not asserted (eval/paper_claims).
  md << paper_claims_markdown(check_paper_claims(c));

  md << "## Where the maximum risk occurs\n\nThe normalised max risk is max_t risk_before / theta. Episodes "
        "in which "
        "no later step exceeds the CEI pedestrian's risk at its first step (from each `traces.csv`, agent "
        "0): there "
        "the maximum is set by the start positions, before the robot has acted, and no policy can lower "
        "it.\n\n"
        "| robot | episodes | maximum at the first step |\n|---|---|---|\n";
  for (std::size_t g = 0; g < peaks.size() && g < c.samples.size(); ++g)
    md << "| " << c.samples[g].label << " | " << peaks[g].episodes << " | " << peaks[g].at_first_step << " ("
       << fmt("%.0f %%", 100.0 * peaks[g].at_first_step / std::max(1, peaks[g].episodes)) << ") |\n";
  md << "\nWhere both learned agents' maximum is their first step's risk, no reward can separate them on "
        "this "
        "metric; the risk-averse reward can only act on the episodes in which the risk rises later.\n\n";

  md << "## Wall time\n\nOn " << resolve_threads(a.common.threads) << " threads.\n\n"
     << "| stage | command | wall time | per episode |\n|---|---|---|---|\n";
  const StageRecord* dominant = nullptr;
  for (const auto& s : stages) {
    md << "| " << s.name << " | `" << s.command << "` | " << fmt("%.1f s", s.wall_s)
       << (s.skipped ? " (earlier run)" : "") << " | "
       << (s.work > 0 ? fmt("%.2f ms", 1e3 * s.wall_s / s.work) : "") << " |\n";
    if (!dominant || s.wall_s > dominant->wall_s) dominant = &s;
  }
  double stage_sum = 0.0;
  for (const auto& s : stages) stage_sum += s.wall_s;
  md << "\nSum of the stages: " << fmt("%.1f s", stage_sum) << " (" << fmt("%.1f", stage_sum / 60.0)
     << " min; target: under 10 min for the default run). This invocation took "
     << fmt("%.1f s", total_wall_s) << " end to end (stages skipped as up to date cost nothing).";
  if (dominant)
    md << " The dominant stage is " << dominant->name << " ("
       << fmt("%.0f %%", 100.0 * dominant->wall_s / std::max(stage_sum, 1e-9)) << " of the sum"
       << (dominant->work > 0
               ? ", " + fmt("%.2f ms", 1e3 * dominant->wall_s / dominant->work) + " per episode"
               : "")
       << ").";
  md << "\n";
  return md.str();
}

// Runs scripts/SCRIPT on `out` with Debian's interpreter (scripts/find_python.sh); its exit code.
int run_plot_script(const std::string& script, const fs::path& out) {
  const fs::path scripts = fs::path(SALSA_SOURCE_DIR) / "scripts";
  std::fflush(stdout);
  const int status =
      std::system(("PY=\"$(bash '" + (scripts / "find_python.sh").string() + "')\" && \"$PY\" '" +
                   (scripts / script).string() + "' '" + out.string() + "'")
                      .c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

// What one seed's pipeline measured.
struct SeedOutcome {
  std::uint64_t seed = 1;
  EvaluationComparison comparison;
  std::vector<RunMetrics> evaluation;  // per robot (kRobots order): medians of risk and effort
  double wall_s = 0.0;                 // [s] sum of its stages (of the runs that made them)
};

// Long because it lists the pipeline's stages in their order (train, evaluate,
// statistics, replay, figures, report), each a call and its up-to-date check.
SeedOutcome run_pipeline(const ReproduceArgs& a, const std::vector<std::string>& argv_words) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path& out = a.common.out;
  const std::string seed = std::to_string(a.common.seed), threads = std::to_string(a.common.threads);
  fs::create_directories(out);
  StageRunner runner(a, 6 + (a.replay ? 1 : 0) + (a.figures ? 1 : 0));
  std::vector<fs::path> eval_dirs;
  std::vector<std::vector<std::string>> eval_words;

  // Training: the basic and the risk-averse agent.
  for (const Robot& r : kRobots) {
    if (r.reward.empty()) continue;
    const fs::path dir = out / ("train-" + r.label);
    std::vector<std::string> words = {"train",
                                      "--trainer",
                                      "reinforce",
                                      "--reward",
                                      r.reward,
                                      "--episodes",
                                      std::to_string(a.train_episodes),
                                      "--hidden",
                                      a.hidden,
                                      "--planner",
                                      a.planner,
                                      "--seed",
                                      seed,
                                      "--threads",
                                      threads,
                                      "--out",
                                      dir.string()};
    std::vector<fs::path> outputs = {dir / "policy.bin", dir / "curve.csv"};
    if (a.policy_choice == "best") {
      // The latest of the most successful evaluations: a tie on success broken by the
      // return picks an early checkpoint that has not learned the reward's risk term.
      words.insert(words.end(),
                   {"--eval-every", std::to_string(best_eval_every(a.train_episodes)), "--eval-size",
                    std::to_string(a.best_eval_size), "--best-tie-break", "latest"});
      outputs.push_back(dir / "policy_best.bin");
    }
    runner.stage("train-" + r.label, "salsa " + shell_join(words), stage_key(words), outputs,
                 a.train_episodes, [&] {
                   fs::remove_all(dir);  // a stale or partial run: start afresh
                   return run_in_process(run_train, words);
                 });
  }
  for (const Robot& r : kRobots)  // a training stage that another build made
    if (!r.reward.empty()) warn_if_other_build(out / ("train-" + r.label) / "policy.bin", "reproduce");
  // Evaluation of the three robots (MODEL 7 protocol).
  for (const Robot& r : kRobots) {
    const fs::path dir = out / ("eval-" + r.label);
    std::vector<std::string> words = {"evaluate"};
    std::string inputs;
    if (r.reward.empty()) {
      words.insert(words.end(), {"--robot", "social-forces"});
    } else {
      const fs::path policy =
          out / ("train-" + r.label) / (a.policy_choice == "best" ? "policy_best.bin" : "policy.bin");
      words.insert(words.end(), {"--robot", "policy", "--policy", policy.string()});
      inputs = file_digest(policy);
    }
    words.insert(words.end(), {"--episodes", std::to_string(a.eval_episodes), "--planner", a.planner,
                               "--seed", seed, "--threads", threads, "--out", dir.string()});
    runner.stage("eval-" + r.label, "salsa " + shell_join(words), stage_key(words) + inputs,
                 {dir / "episodes.csv", dir / "traces.csv"}, a.eval_episodes,
                 [&] { return run_in_process(run_evaluate, words); });
    eval_dirs.push_back(dir);
    eval_words.push_back(words);
  }
  // Statistics.
  std::vector<std::string> labels;
  for (const Robot& r : kRobots) labels.push_back(r.label);
  std::string stats_inputs;
  for (const auto& d : eval_dirs) stats_inputs += file_digest(d / "episodes.csv");
  std::vector<std::string> stats_words = {"stats"};
  for (const auto& d : eval_dirs) stats_words.push_back(d.string());
  stats_words.insert(stats_words.end(),
                     {"--labels", "social-forces,basic,risk-averse", "--out", out.string()});
  runner.stage("stats", "salsa " + shell_join(stats_words), stage_key(stats_words) + stats_inputs,
               {out / "stats.json", out / "stats.md"}, 0, [&] {
                 write_stats(eval_dirs, labels, out);
                 return 0;
               });
  // The replay page: each robot's representative episodes rerun with --trace-detail
  // (an episode is a function of (seed, index), so the rerun is the same episode).
  std::string replay_inputs;
  for (const auto& d : eval_dirs) replay_inputs += file_digest(d / "episodes.csv");
  std::vector<std::string> replay_words = {"replay"};
  for (const auto& d : eval_dirs) replay_words.push_back((out / "replay" / d.filename()).string());
  replay_words.insert(replay_words.end(), {"--title",
                                           "salsa reproduce: per robot the episodes of median, highest and "
                                           "lowest normalised max risk",
                                           "--out", (out / "replay.html").string()});
  if (a.replay)
    runner.stage("replay", "salsa " + shell_join(replay_words), stage_key(replay_words) + replay_inputs,
                 {out / "replay.html"}, 0, [&] {
                   for (std::size_t i = 0; i < eval_dirs.size(); ++i) {
                     const std::vector<int> picked = representative_episodes(eval_dirs[i] / "episodes.csv");
                     std::string list;
                     for (int e : picked) list += (list.empty() ? "" : ",") + std::to_string(e);
                     if (picked.size() == 1) list += "-" + list;
                     std::vector<std::string> w =
                         with_option(eval_words[i], "--episodes", std::to_string(picked.back() + 1));
                     w = with_option(w, "--out", replay_words[1 + i]);
                     w.insert(w.end(), {"--trace-detail", list, "--no-traces"});
                     if (const int code = run_in_process(run_evaluate, w); code != 0) return code;
                     check_same_episodes(eval_dirs[i] / "episodes.csv",
                                         fs::path(replay_words[1 + i]) / "episodes.csv", picked);
                   }
                   return run_in_process(run_replay, replay_words);
                 });
  // Figures (matplotlib, Debian's interpreter).
  if (a.figures) {
    const fs::path scripts = fs::path(SALSA_SOURCE_DIR) / "scripts";
    std::string figure_inputs = file_digest(scripts / "plot_paper.py") + file_digest(out / "stats.json");
    for (const auto& d : eval_dirs) figure_inputs += file_digest(d / "traces.csv");
    std::vector<fs::path> figures;
    for (const char* name : {"traces", "risk", "effort"})
      for (const char* ext : {".png", ".svg"}) figures.push_back(out / "figures" / (std::string(name) + ext));
    runner.stage("figures", "python3 scripts/plot_paper.py " + out.string(), figure_inputs, figures, 0,
                 [&] { return run_plot_script("plot_paper.py", out); });
  }
  // The report.
  std::vector<EvaluationSample> samples;
  for (std::size_t i = 0; i < eval_dirs.size(); ++i)
    samples.push_back(read_evaluation(eval_dirs[i], labels[i]));
  const EvaluationComparison comparison = compare_evaluations(std::move(samples));
  std::vector<RunMetrics> training;
  for (const Robot& r : kRobots)
    if (!r.reward.empty()) {
      RunMetrics m;
      read_training_metrics(CsvTable::read(out / ("train-" + r.label) / "curve.csv"), 0.95, m);
      training.push_back(m);
    }
  const double total = seconds_since(t0);
  std::vector<RiskPeak> peaks;
  for (const auto& d : eval_dirs) peaks.push_back(read_risk_peak(d / "traces.csv"));
  write_text(out / "report.md",
             report_markdown(a, argv_words, comparison, training, peaks, runner.records(), total));
  std::fprintf(stderr, "[report] wrote %s\n", (out / "report.md").string().c_str());
  SeedOutcome outcome{a.common.seed, comparison, {}, 0.0};
  for (const auto& r : runner.records()) outcome.wall_s += r.wall_s;
  for (const auto& d : eval_dirs) {
    RunMetrics m;
    read_evaluation_metrics(CsvTable::read(d / "episodes.csv"), m);
    outcome.evaluation.push_back(m);
  }
  return outcome;
}

// The command that one seed's run of `salsa reproduce --seeds` is equal to.
std::vector<std::string> seed_command(const ReproduceArgs& b) {
  return {"salsa",
          "reproduce",
          "--seed",
          std::to_string(b.common.seed),
          "--train-episodes",
          std::to_string(b.train_episodes),
          "--eval-episodes",
          std::to_string(b.eval_episodes),
          "--hidden",
          b.hidden,
          "--planner",
          b.planner,
          "--policy-choice",
          b.policy_choice,
          "--best-eval-size",
          std::to_string(b.best_eval_size),
          "--no-replay",
          "--no-figures",
          "--threads",
          std::to_string(b.common.threads),
          "--out",
          b.common.out.string()};
}

// seeds.csv: per seed and robot the end states and the medians of risk and effort.
void write_seeds_csv(const fs::path& path, const std::vector<SeedOutcome>& outcomes,
                     const std::vector<std::vector<PaperClaim>>& claims) {
  CsvWriter w(path,
              {"seed", "robot", "episodes", "finished", "collision", "out_of_bounds", "timeout",
               "threshold_reached", "max_norm_risk_median", "cei_effort_median", "claims_held", "claims"});
  for (std::size_t s = 0; s < outcomes.size(); ++s) {
    int held = 0;
    for (const auto& k : claims[s]) held += k.agrees;
    const auto& o = outcomes[s];
    for (std::size_t g = 0; g < o.comparison.samples.size(); ++g) {
      const auto& x = o.comparison.samples[g];
      w.write_row({o.seed, x.label, x.episodes, x.finished, x.collision, x.out_of_bounds, x.timeout,
                   x.threshold_reached, o.evaluation[g].max_norm_risk, o.evaluation[g].cei_effort, held,
                   static_cast<int>(claims[s].size())});
    }
  }
  w.commit();
}

// claims.csv: per claim the seeds in which it holds and the Wilson interval.
void write_claims_csv(const fs::path& path, const std::vector<ClaimTally>& tallies) {
  CsvWriter w(path, {"claim", "paper", "holds", "seeds", "wilson_lower", "wilson_upper"});
  for (const auto& t : tallies)
    w.write_row({t.claim, t.paper, t.holds, t.seeds, t.interval.lower, t.interval.upper});
  w.commit();
}

// report.md of `salsa reproduce --seeds N`: the claims counted over seeds, the
// per-seed table, the pooled statistics, the figure and the wall time.
// Long because it is the report's text, section by section, as report_markdown.
std::string seeds_report_markdown(const ReproduceArgs& a, const std::vector<std::string>& argv_words,
                                  const std::vector<SeedOutcome>& outcomes,
                                  const std::vector<std::vector<PaperClaim>>& claims,
                                  const std::vector<ClaimTally>& tallies, const EvaluationComparison& pooled,
                                  const std::vector<double>& seed_wall_s, double total_wall_s) {
  const std::size_t n = outcomes.size();
  std::ostringstream md;
  md << "# salsa reproduce --seeds " << n << ": the paper's evaluation (MODEL 7) over " << n
     << " training seeds\n\n";
  md << "Produced by `" << shell_join(argv_words) << "` (salsa " << SALSA_VERSION << ").\n\n"
     << "Seed S trains both agents with seed S and evaluates the three robots (" << a.eval_episodes
     << " episodes each) with seed S; its run is in `seed-S/`, with its own report.md, and is the same as `"
     << shell_join(seed_command([&] {
          ReproduceArgs b = a;
          b.common.seed = outcomes.front().seed;
          b.common.out = a.common.out / ("seed-" + std::to_string(b.common.seed));
          return b;
        }()))
     << "`. Training: " << a.train_episodes << " episodes per agent, network 13-[" << a.hidden
     << "]-2, CEI replan solver `" << a.planner << "`, evaluated policy `"
     << (a.policy_choice == "best" ? "policy_best.bin" : "policy.bin") << "`.\n\n";
  md << "## The paper's claims over seeds\n\n"
     << "Each claim of the single-seed report (\"Beside the paper\"), checked in every seed's run, and "
        "counted. "
        "A claim that holds in k of "
     << n << " seeds has the Wilson 95 % interval of k/" << n
     << " beside it: the range of the probability that the claim holds for a seed not drawn here.\n\n"
     << claim_tally_markdown(tallies) << "\nThe table is in `claims.csv`.\n\n";
  md << "## Per seed\n\nMedians over each seed's evaluation episodes (`seeds.csv`); effort is the CEI "
        "pedestrian's steering plus sidestepping input [s].\n\n"
     << "| seed | finished (SF, basic, RA) | collisions (basic, RA) | risk median (SF, basic, RA) | effort "
        "median (SF, basic, RA) | Kruskal-Wallis H on the risk | claims held "
        "|\n|---|---|---|---|---|---|---|\n";
  for (std::size_t s = 0; s < n; ++s) {
    const auto& o = outcomes[s];
    const auto& x = o.comparison.samples;
    int held = 0;
    for (const auto& k : claims[s]) held += k.agrees;
    const auto& kw = o.comparison.metric("max_norm_risk_0").kruskal_wallis;
    md << "| " << o.seed << " | " << x[0].finished << ", " << x[1].finished << ", " << x[2].finished << " of "
       << x[0].episodes << " | " << x[1].collision << ", " << x[2].collision << " | "
       << fmt("%.3f", o.evaluation[0].max_norm_risk) << ", " << fmt("%.3f", o.evaluation[1].max_norm_risk)
       << ", " << fmt("%.3f", o.evaluation[2].max_norm_risk) << " | "
       << fmt("%.3g", o.evaluation[0].cei_effort) << ", " << fmt("%.3g", o.evaluation[1].cei_effort) << ", "
       << fmt("%.3g", o.evaluation[2].cei_effort) << " | "
       << (kw.defined ? fmt("%.1f", kw.h) : std::string("undefined")) << " | " << held << "/"
       << claims[s].size() << " |\n";
  }
  if (a.figures)
    md << "\n![per-seed medians](figures/seeds.png)\n\n*Per-seed medians of the normalised max risk and of "
          "the CEI effort, one line per seed; drawn by `$(bash scripts/find_python.sh) scripts/plot_seeds.py "
       << a.common.out.string() << "`.*\n\n";
  md << "\n## Pooled over seeds\n\nThe episodes of all " << n
     << " seeds pooled per robot. Pooling treats every episode as independent and ignores how much the "
        "result varies from one training seed to the next, so its p-values say nothing about another seed; "
        "the count above does. The full pooled tables are in `stats.md` and `stats.json`.\n\n"
     << [&] {
          // The single-seed claim table, as a subsection of this one.
          std::string t = paper_claims_markdown(check_paper_claims(pooled));
          return "### The claims on the pooled episodes" + t.substr(t.find('\n'));
        }();
  md << "## Wall time\n\nOn " << resolve_threads(a.common.threads)
     << " threads.\n\n| seed | wall time (sum of "
        "its stages) |\n|---|---|\n";
  double sum = 0.0;
  for (std::size_t s = 0; s < n; ++s) {
    md << "| " << outcomes[s].seed << " | " << fmt("%.1f s", seed_wall_s[s]) << " |\n";
    sum += seed_wall_s[s];
  }
  md << "\nSum: " << fmt("%.1f s", sum) << " (" << fmt("%.1f", sum / 60.0) << " min). This invocation took "
     << fmt("%.1f s", total_wall_s) << " end to end (stages skipped as up to date cost nothing).\n";
  return md.str();
}

// `--seeds N`: the pipeline once per seed into OUT/seed-S (no figures, no
// replay), then the claims counted over seeds and the pooled statistics.
int run_seeds(const ReproduceArgs& a, const std::vector<std::string>& argv_words) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path& out = a.common.out;
  std::vector<SeedOutcome> outcomes;
  std::vector<double> seed_wall_s;
  for (int k = 0; k < a.seeds; ++k) {
    ReproduceArgs b = a;
    b.seeds = 1;
    b.figures = false;
    b.replay = false;
    b.common.seed = a.common.seed + static_cast<std::uint64_t>(k);
    b.common.out = out / ("seed-" + std::to_string(b.common.seed));
    std::fprintf(stderr, "[seed %d/%d] seed %llu into %s\n", k + 1, a.seeds,
                 static_cast<unsigned long long>(b.common.seed), b.common.out.string().c_str());
    outcomes.push_back(run_pipeline(b, seed_command(b)));
    seed_wall_s.push_back(outcomes.back().wall_s);
  }
  std::vector<std::vector<PaperClaim>> claims;
  for (const auto& o : outcomes) claims.push_back(check_paper_claims(o.comparison));
  std::vector<EvaluationSample> pooled_samples;
  for (std::size_t g = 0; g < outcomes.front().comparison.samples.size(); ++g) {
    std::vector<EvaluationSample> of_robot;
    for (const auto& o : outcomes) of_robot.push_back(o.comparison.samples[g]);
    pooled_samples.push_back(pool_samples(of_robot, of_robot.front().label));
  }
  const EvaluationComparison pooled = compare_evaluations(std::move(pooled_samples));
  write_text(out / "stats.md", pooled.markdown());
  write_json(out / "stats.json", pooled.to_json());
  write_seeds_csv(out / "seeds.csv", outcomes, claims);
  const std::vector<ClaimTally> tallies = tally_claims(claims);
  write_claims_csv(out / "claims.csv", tallies);
  if (a.figures && run_plot_script("plot_seeds.py", out) != 0)
    throw std::runtime_error("scripts/plot_seeds.py failed; rerun with --no-figures to skip the figure");
  const double total = seconds_since(t0);
  write_text(out / "report.md",
             seeds_report_markdown(a, argv_words, outcomes, claims, tallies, pooled, seed_wall_s, total));
  int all_held = 0;
  for (const auto& t : tallies) all_held += t.holds == t.seeds;
  std::printf("%d seeds; %d of %zu claims hold in every seed; wrote %s\n", a.seeds, all_held, tallies.size(),
              (out / "report.md").string().c_str());
  return 0;
}

}  // namespace

// Options, then one seed (the paper's run) or several (run_seeds).
int run_reproduce(int argc, char** argv) {
  cxxopts::Options options(
      "salsa reproduce",
      "The paper's result (MODEL 7) in one command: trains the basic and the risk-averse REINFORCE agents, "
      "evaluates them and the social forces robot, runs the statistics, draws the three figures and writes "
      "report.md. A stage whose outputs exist and were made with the same options and inputs is skipped "
      "(stages.json); --force reruns everything. --quick: 3000 training and 50 evaluation episodes.");
  // clang-format off
  options.add_options()
      ("quick", "smoke run: 3000 training episodes per agent, 50 evaluation episodes per robot")
      ("force", "rerun every stage, even those that are up to date")
      ("train-episodes", "training episodes per agent (default 12000, --quick 3000)", cxxopts::value<long>())
      ("eval-episodes", "evaluation episodes per robot (default 200, --quick 50)", cxxopts::value<int>())
      ("hidden", "hidden layer widths of the policy (MODEL 7: 256,256,256)", cxxopts::value<std::string>()->default_value("256,256,256"))
      ("planner", "CEI replan solver: sqp, slsqp, mma, ccsaq, ipopt", cxxopts::value<std::string>()->default_value("sqp"))
      ("policy-choice", "which policy of each training the evaluation uses: best (policy_best.bin: training "
                        "evaluates every 50 updates, train --eval-every, and keeps the latest of the most "
                        "successful) or final (policy.bin)", cxxopts::value<std::string>()->default_value("best"))
      ("best-eval-size", "episodes of each periodic evaluation of --policy-choice best (train --eval-size)",
                         cxxopts::value<int>()->default_value("500"))
      ("seeds", "training seeds per agent: --seed, --seed + 1, ...; each seed's run goes into OUT/seed-S and "
                "report.md counts the seeds in which each claim holds (default 1: the paper's single run in OUT)", cxxopts::value<int>())
      ("no-replay", "skip the replay page (replay.html)")
      ("no-figures", "skip the figures (no Python needed)");
  // clang-format on
  add_common_options(options, "results/paper");
  const auto args = parse_or_throw(options, argc, argv);
  if (args.count("help")) {
    std::cout << options.help() << "\n";
    return 0;
  }
  const ReproduceArgs a = read_reproduce_args(args);
  std::vector<std::string> argv_words = argv_strings(argc, argv);
  argv_words.insert(argv_words.begin(), "salsa");
  OutputFolder folder(a.common.out, "salsa reproduce");
  folder.commit();  // finished stages are results: a later failure keeps them (rerun to continue)
  if (a.seeds > 1) return run_seeds(a, argv_words);
  const SeedOutcome o = run_pipeline(a, argv_words);
  const EvaluationComparison& comparison = o.comparison;
  const fs::path& out = a.common.out;
  const MetricComparison& risk = comparison.metric("max_norm_risk_0");
  std::printf(
      "normalised max risk medians: social-forces %.3f, basic %.3f, risk-averse %.3f; %s\n"
      "finished: %d/%d, %d/%d, %d/%d; wrote %s\n",
      risk.median[0], risk.median[1], risk.median[2], risk.kruskal_wallis.brief_report().c_str(),
      comparison.samples[0].finished, comparison.samples[0].episodes, comparison.samples[1].finished,
      comparison.samples[1].episodes, comparison.samples[2].finished, comparison.samples[2].episodes,
      (out / "report.md").string().c_str());
  return 0;
}

}  // namespace salsa::cli
