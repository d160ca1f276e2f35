// `salsa train --trainer NAME --reward basic|risk-averse`: trains a robot policy
// (MODEL 7) with any trainer of the registry (REINFORCE, cmaes, sep-cmaes,
// openai-es, nlopt:ALGORITHM, or one a caller added) through the one trainer
// loop, and writes config.json (first), curve.csv, policy.bin and
// train_state.bin (everything --resume needs). No model logic here.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <unistd.h>

#include "cli_common.hpp"
#include "commands.hpp"
#include "salsa/core/mpi.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/eval/result_files.hpp"
#include "salsa/nn/checkpoint.hpp"
#include "salsa/rl/reward_terms.hpp"
#include "salsa/rl/parallel.hpp"
#include "salsa/train/reinforce.hpp"
#include "salsa/train/reward_scale.hpp"
#include "salsa/train/trainer_registry.hpp"

namespace salsa::cli {

namespace {

// The one value a signal handler may set: the first stop signal's number (0:
// none). It is the only non-const static of src/: a POSIX signal handler can
// reach nothing else (STYLE rule 1 exception).
std::atomic<int> g_interrupted{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be lock-free");

// SIGINT or SIGTERM (Slurm, timeout): ask the trainer to stop between updates
// and checkpoint. A second one exits at once, saying what the folder keeps.
extern "C" void on_stop_signal(int signal_number) {
  int none = 0;
  if (g_interrupted.compare_exchange_strong(none, signal_number)) return;
  static const char kMessage[] =
      "\nsalsa train: second interrupt: exiting now, without a final checkpoint; --out keeps the last "
      "checkpoint (taken every --checkpoint-every updates); continue with --resume\n";
  const ssize_t written = write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
  static_cast<void>(written);
  _exit(128 + signal_number);
}

// Everything the command resolved from its arguments.
struct TrainArgs {
  CommonArgs common;
  const TrainerEntry* entry = nullptr;  // the registry entry of --trainer
  TrainerConfig config;                 // what the entry's factory gets
  bool risk_averse = false;
  std::string reward_scale_text;  // --reward-scale as given
  RewardScale reward_scale;
  EnvParams env = training_env_params();
  int checkpoint_every = 10;  // [-] steps (updates, generations) between checkpoints
  bool resume = false;
  bool wall_time = true;
};

// "reinforce, cmaes, ..., nlopt:GN_ESCH|GN_CRS2_LM|..." for --trainer's help.
std::string trainer_list(const TrainerRegistry& registry) {
  std::string out;
  for (const TrainerEntry& e : registry.entries()) {
    std::string name = e.name;
    for (std::size_t i = 0; i < e.variants.size(); ++i) name += (i == 0 ? ":" : "|") + e.variants[i];
    out += (out.empty() ? "" : ", ") + name;
  }
  return out;
}

// The command's options, then every option of the registry's trainers (grouped by family).
void add_train_options(cxxopts::Options& options, const TrainerRegistry& registry) {
  const ReinforceOptions d;
  const std::string first = registry.entries().empty() ? "" : registry.entries().front().name;
  // clang-format off
  options.add_options()
      ("trainer", "trainer: " + trainer_list(registry), cxxopts::value<std::string>()->default_value(first))
      ("reward", "reward: basic or risk-averse (adds the CEI perceived-risk term, MODEL 6)", cxxopts::value<std::string>()->default_value("basic"))
      ("reward-scale", "scale MODEL 6 reward terms, TERM=FACTOR[,TERM=FACTOR...]; terms: " + reward_term_list(),
                       cxxopts::value<std::string>()->default_value(""))
      ("episodes", "training budget in episodes (MODEL 7: 12000)", cxxopts::value<long>()->default_value(std::to_string(d.episodes)))
      ("budget-env-steps", "also stop once this many environment steps are done, checked between updates "
                           "or generations (0: none)", cxxopts::value<long>()->default_value("0"))
      ("budget-wall-s", "also stop at the first update or generation boundary after this many seconds of "
                        "training wall time, summed over resumed sessions (0: none; the result then depends "
                        "on the machine)", cxxopts::value<double>()->default_value("0"))
      ("hidden", "hidden layer widths, comma-separated (MODEL 7: 256,256,256)", cxxopts::value<std::string>()->default_value("256,256,256"))
      ("init-std", "policy std at initialisation", cxxopts::value<double>()->default_value("0.55"))
      ("curriculum-none", "first episodes without a pedestrian (MODEL 7: 1000)", cxxopts::value<long>()->default_value("1000"))
      ("curriculum-stationary", "then episodes with a standing pedestrian (MODEL 7: 1000); CEI after", cxxopts::value<long>()->default_value("1000"))
      ("planner", "CEI replan solver: sqp, slsqp, mma, ccsaq, ipopt", cxxopts::value<std::string>()->default_value("sqp"))
      ("checkpoint-every", "updates (generations) between checkpoints (policy.bin, train_state.bin, curve.csv)", cxxopts::value<int>()->default_value("10"))
      ("resume", "continue the run in --out from its train_state.bin (same options)")
      ("no-wall-time", "leave curve.csv's wall_s empty so that runs compare byte for byte");
  // clang-format on
  for (const TrainerOption& o : registry.options()) {
    std::string group;
    for (const TrainerEntry& e : registry.entries())
      if (group.empty() && e.reads(o.name)) group = e.family;
    const auto value = o.default_text.empty() ? cxxopts::value<std::string>()
                                              : cxxopts::value<std::string>()->default_value(o.default_text);
    options.add_options(group)(o.name, o.help, value);
  }
  add_common_options(options, "out/train");
}

// The help groups: the command's, each trainer family's, then the common options.
std::vector<std::string> help_groups(const TrainerRegistry& registry) {
  std::vector<std::string> groups = {""};
  for (const TrainerEntry& e : registry.entries())
    if (std::find(groups.begin(), groups.end(), e.family) == groups.end()) groups.push_back(e.family);
  groups.push_back("common");
  return groups;
}

// "64,64" -> {64, 64}; UsageError for anything else.
std::vector<int> parse_hidden(const std::string& text) {
  std::vector<int> widths;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    std::size_t used = 0;
    int w = 0;
    try {
      w = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || w <= 0)
      throw UsageError("--hidden '" + text + "': expected comma-separated positive widths such as 64,64");
    widths.push_back(w);
  }
  if (widths.empty() || text.back() == ',')
    throw UsageError("--hidden '" + text + "': expected comma-separated positive widths such as 64,64");
  return widths;
}

// The registry entry of --trainer; UsageError listing the valid names.
const TrainerEntry& parse_trainer(const TrainerRegistry& registry, const std::string& name) {
  if (const TrainerEntry* e = registry.find(name)) return *e;
  std::string valid;
  for (const std::string& t : registry.names()) valid += (valid.empty() ? "" : ", ") + t;
  throw UsageError("--trainer '" + name + "': unknown; valid: " + valid);
}

// The trainer options given on the command line (name -> text); UsageError
// when one belongs to other trainers than `entry`.
std::map<std::string, std::string> given_trainer_options(const cxxopts::ParseResult& args,
                                                         const TrainerRegistry& registry,
                                                         const TrainerEntry& entry) {
  std::map<std::string, std::string> given;
  for (const TrainerOption& o : registry.options()) {
    if (args.count(o.name) == 0) continue;
    if (!entry.reads(o.name))
      throw UsageError("--" + o.name + " applies to " + registry.where_option_applies(o.name));
    given[o.name] = args[o.name].as<std::string>();
  }
  return given;
}

// The settings every trainer shares (network, curriculum, budgets).
void read_shared_settings(const cxxopts::ParseResult& args, TrainerConfig& c) {
  c.episodes = args["episodes"].as<long>();
  c.env_steps_budget = args["budget-env-steps"].as<long>();
  c.wall_s_budget = args["budget-wall-s"].as<double>();
  c.policy.hidden_sizes = parse_hidden(args["hidden"].as<std::string>());
  c.policy.init_std = args["init-std"].as<double>();
  c.curriculum.none_episodes = args["curriculum-none"].as<long>();
  c.curriculum.stationary_episodes = args["curriculum-stationary"].as<long>();
}

// Refuses a network whose training state would not fit in memory (before any allocation).
void check_network_memory(const PolicyOptions& policy, const std::string& hidden_text) {
  const double params = static_cast<double>(Policy(policy).num_params());
  check_memory("--hidden " + hidden_text, params * 32.0,
               std::to_string(static_cast<long long>(params)) +
                   " parameters, at least 4 copies of 8 bytes each: weights, gradient, 2 optimiser moments",
               "use fewer or narrower layers");
}

// Reads and validates every option; throws UsageError before any file exists.
TrainArgs read_train_args(const cxxopts::ParseResult& args, const TrainerRegistry& registry) {
  TrainArgs a;
  a.common = read_common(args);
  a.config.trainer = args["trainer"].as<std::string>();
  a.entry = &parse_trainer(registry, a.config.trainer);
  const std::map<std::string, std::string> given = given_trainer_options(args, registry, *a.entry);
  const std::string reward = args["reward"].as<std::string>();
  if (reward != "basic" && reward != "risk-averse")
    throw UsageError("--reward '" + reward + "': unknown; valid: basic, risk-averse");
  a.risk_averse = reward == "risk-averse";
  a.reward_scale_text = args["reward-scale"].as<std::string>();
  try {
    a.reward_scale = parse_reward_scale(a.reward_scale_text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  a.config.seed = a.common.seed;
  read_shared_settings(args, a.config);
  a.config.values = option_values(*a.entry, given);
  a.env.reward.risk_averse = a.risk_averse;
  a.env.reward = scale_reward_weights(a.env.reward, a.reward_scale);
  a.env.cei.planner.algorithm = parse_planner(args["planner"].as<std::string>());
  a.checkpoint_every = args["checkpoint-every"].as<int>();
  if (a.checkpoint_every <= 0)
    throw UsageError("--checkpoint-every " + std::to_string(a.checkpoint_every) + ": must be >= 1 (updates)");
  a.resume = args.count("resume") > 0;
  a.wall_time = args.count("no-wall-time") == 0;
  std::string error;
  if (!a.config.policy.is_valid(&error)) throw UsageError("--hidden / --init-std: " + error);
  check_network_memory(a.config.policy, args["hidden"].as<std::string>());
  error = a.entry->is_valid ? a.entry->is_valid(a.config) : "";
  if (!error.empty() || !a.env.is_valid(&error)) throw UsageError(error);
  return a;
}

nlohmann::json to_json(const PolicyOptions& p) {
  return {{"obs_size", p.obs_size},
          {"hidden_sizes", p.hidden_sizes},
          {"action_size", p.action_size},
          {"leaky_slope", p.leaky_slope},
          {"layer_norm_eps", p.layer_norm_eps},
          {"mean_squash", to_string(p.mean_squash)},
          {"std_squash", to_string(p.std_squash)},
          {"min_std", p.min_std},
          {"log_std_min", p.log_std_min},
          {"log_std_max", p.log_std_max},
          {"init_std", p.init_std},
          {"hidden_init_gain", p.hidden_init_gain},
          {"head_init_gain", p.head_init_gain},
          {"num_params", Policy(p).num_params()}};
}

nlohmann::json to_json(const EnvParams& e) {
  const BicycleParams& b = e.bicycle;
  return {{"world", salsa::to_json(e.world)},
          {"cei", salsa::to_json(e.cei)},
          {"bicycle",
           {{"wheelbase_m", b.wheelbase_m},
            {"max_acc_mps2", b.max_acc_mps2},
            {"max_steering_rad", b.max_steering_rad},
            {"initial_speed_mps", b.initial_speed_mps}}},
          {"reward", salsa::to_json(e.reward)},
          {"threshold", {e.threshold.min, e.threshold.max}},
          {"offset_x_m", {e.offset_x_m.min, e.offset_x_m.max}},
          {"offset_y_m", {e.offset_y_m.min, e.offset_y_m.max}},
          {"end_when_robot_finishes", e.end_when_robot_finishes}};
}

// config.json: every resolved option. The keys under "run" must match on --resume.
nlohmann::json train_config(const TrainArgs& a, const Trainer& trainer) {
  nlohmann::json run = {{"trainer", a.config.trainer},
                        {"reward", a.risk_averse ? "risk-averse" : "basic"},
                        {"seed", a.common.seed},
                        {"policy", to_json(a.config.policy)},
                        {"env", to_json(a.env)}};
  nlohmann::json scale = nlohmann::json::object();
  for (const auto& [term, factor] : a.reward_scale) scale[term] = factor;
  nlohmann::json config = {{"command", "train"},
                           {"run", run},
                           {"episodes", a.config.episodes},
                           {"budget_env_steps", a.config.env_steps_budget},
                           {"reward_scale", scale},
                           {"threads_given", a.common.threads},
                           {"threads_used", resolve_threads(a.common.threads)},
                           {"checkpoint_every", a.checkpoint_every},
                           {"resume", a.resume},
                           {"wall_time", a.wall_time}};
  if (a.config.wall_s_budget != 0.0) config["budget_wall_s"] = a.config.wall_s_budget;  // absent when off
  trainer.describe(config);
  config["build"] = build_json();
  return config;
}

// "" when equal; else the path of the first difference with both values.
std::string json_difference(const nlohmann::json& saved, const nlohmann::json& now, const std::string& path) {
  if (saved.is_object() && now.is_object()) {
    for (const auto& [key, value] : now.items()) {
      const std::string p = path.empty() ? key : path + "." + key;
      if (!saved.contains(key)) return p + " is missing in the saved config";
      const std::string d = json_difference(saved[key], value, p);
      if (!d.empty()) return d;
    }
    for (const auto& [key, value] : saved.items())  // an option on in the saved run, at its default now
      if (!now.contains(key))
        return (path.empty() ? key : path + "." + key) + " is " + value.dump() +
               " in the saved run but absent (off) now";
    return "";
  }
  if (saved == now) return "";
  return path + " is " + saved.dump() + " in the saved run but " + now.dump() + " now";
}

// ---- files ------------------------------------------------------------------

// Column names of curve.csv: DESIGN's five first, the step counter, the stage,
// the mean length, the reward terms, the CEI risks, then the trainer's own.
std::vector<std::string> curve_columns(const CurveLayout& layout) {
  std::vector<std::string> columns = {"episodes",     "env_steps",    "wall_s", "mean_return",
                                      "success_rate", layout.counter, "stage",  "mean_steps"};
  for (const RewardTerm& t : reward_terms()) columns.push_back("reward_" + std::string(t.name));
  columns.insert(columns.end(), {"mean_max_norm_risk", "mean_cei_risk"});
  columns.insert(columns.end(), layout.extra_columns.begin(), layout.extra_columns.end());
  return columns;
}

// An empty field for NaN or inf (not applicable).
CsvField value_or_empty(double v) { return std::isfinite(v) ? CsvField(v) : CsvField(std::nullopt); }

// One row of curve.csv, in curve_columns' order; the stage is "cei", or
// "stationary+cei" across a boundary.
std::vector<CsvField> curve_fields(const CurveRow& r, bool wall_time) {
  const BatchMeans& m = r.means;
  std::string stage(to_string(m.stage_first));
  if (m.stage_last != m.stage_first) {
    stage += '+';
    stage += to_string(m.stage_last);
  }
  std::vector<CsvField> fields = {
      r.episodes,    r.env_steps,    wall_time ? CsvField(r.wall_s) : CsvField(std::nullopt),
      m.mean_return, m.success_rate, r.step,
      stage,         m.mean_steps};
  for (const RewardTerm& term : reward_terms()) fields.push_back(m.mean_rewards.*term.total);
  fields.insert(fields.end(), {value_or_empty(m.mean_max_norm_risk), value_or_empty(m.mean_cei_risk)});
  for (double v : r.extra) fields.push_back(value_or_empty(v));
  return fields;
}

// Writes curve.csv from the log, one row per step (atomically).
void write_curve(const std::filesystem::path& path, const CurveLayout& layout,
                 const std::vector<CurveRow>& log, bool wall_time) {
  CsvWriter out(path, curve_columns(layout));
  for (const CurveRow& r : log) out.write_row(curve_fields(r, wall_time));
  out.commit();
}

// Writes train_state.bin (for --resume), then policy.bin (for evaluate: the
// deployed parameters), policy_best.bin (when the trainer selected a best
// checkpoint: REINFORCE with --eval-every), then curve.csv.
void write_checkpoint(const TrainArgs& a, const Trainer& trainer, const TrainState& state) {
  if (!mpi::is_root()) return;  // under mpirun every rank holds the state; rank 0 alone writes
  const std::filesystem::path& out = a.common.out;
  save_train_state((out / "train_state.bin").string(), trainer, state);
  save_policy((out / "policy.bin").string(), trainer.policy(), trainer.deployed_params());
  if (const std::optional<PolicyVector> best = trainer.best_params())
    save_policy((out / "policy_best.bin").string(), trainer.policy(), *best);
  write_curve(out / "curve.csv", trainer.layout(), state.log, a.wall_time);
}

// Refuses --resume with another --trainer, --seed or --reward than the saved run's, naming both.
void check_same_identity(const nlohmann::json& saved, const nlohmann::json& now,
                         const std::filesystem::path& out) {
  for (const char* key : {"trainer", "seed", "reward"}) {
    if (!saved.contains(key) || saved[key] == now[key]) continue;
    const auto text = [](const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); };
    throw UsageError("--resume: the run in " + out.string() + " was made with --" + key + " " +
                     text(saved[key]) + ", not " + text(now[key]) + "; pass --" + key + " " +
                     text(saved[key]) + " to continue it, or choose another --out");
  }
}

// Checks a fresh run's folder, or --resume's saved options; returns true when resuming.
bool check_resume(const TrainArgs& a, const nlohmann::json& config) {
  const std::filesystem::path state_path = a.common.out / "train_state.bin";
  if (!a.resume) {
    // Rank 0 alone: under mpirun the others could already see the files it writes (its refusal ends the job).
    if (mpi::is_root() && std::filesystem::exists(state_path))
      throw UsageError("--out " + a.common.out.string() +
                       " already holds a training run (train_state.bin); "
                       "pass --resume to continue it or choose another --out");
    return false;
  }
  if (!std::filesystem::exists(state_path))
    throw UsageError("--resume: " + state_path.string() + " does not exist; start without --resume");
  const std::filesystem::path config_path = a.common.out / "config.json";
  if (!std::filesystem::exists(config_path))
    throw UsageError("--resume: " + config_path.string() +
                     " is missing, so the options of the run in --out cannot be checked; "
                     "start afresh in another --out");
  nlohmann::json saved;
  try {
    std::ifstream in(config_path);
    saved = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw UsageError("--resume: " + config_path.string() + " is not valid JSON (" + e.what() +
                     "); start afresh in another --out");
  }
  const nlohmann::json saved_run = saved.value("run", nlohmann::json::object());
  check_same_identity(saved_run, config["run"], a.common.out);
  const std::string diff = json_difference(saved_run, config["run"], "");
  if (!diff.empty()) throw UsageError("--resume: option " + diff + "; pass the options of the original run");
  return true;
}

// The starting state: fresh, or --resume's (loaded into the trainer).
TrainState starting_state(const TrainArgs& a, const nlohmann::json& config, Trainer& trainer) {
  if (!check_resume(a, config)) return {};
  TrainState state;
  try {
    state = load_train_state((a.common.out / "train_state.bin").string(), trainer);
  } catch (const std::exception& e) {
    throw UsageError(std::string("--resume: ") + e.what());
  }
  const long budget = trainer.budget().episodes;
  if (state.episodes > budget)
    throw UsageError("--resume: the run in " + a.common.out.string() + " has already trained " +
                     std::to_string(state.episodes) + " episodes, more than --episodes " +
                     std::to_string(budget) + "; pass --episodes " + std::to_string(state.episodes) +
                     " or more");
  return state;
}

// Why a resumed run has nothing left to do ("" when it has): the reason the
// loop would stop before its first step, other than a stop request.
std::string already_complete(const Trainer& trainer, const TrainState& s) {
  TrainTermination t = TrainTermination::not_run;
  const std::string own = trainer.stop_reason(t);
  if (!own.empty()) return own;
  const TrainBudget budget = trainer.budget();
  const long remaining = budget.episodes - s.episodes;
  if (remaining <= 0) return "it has trained its budget of " + std::to_string(budget.episodes) + " episodes";
  if (budget.env_steps > 0 && s.env_steps >= budget.env_steps)
    return "it has run its budget of " + std::to_string(budget.env_steps) + " env steps";
  if (budget.wall_s > 0 && s.wall_s >= budget.wall_s) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "it has trained for its wall-time budget of %g s (%.3f s)", budget.wall_s,
                  s.wall_s);
    return buf;
  }
  if (trainer.next_step_episodes(s, remaining) > remaining)
    return "its next " + trainer.layout().counter + " needs more than the " + std::to_string(remaining) +
           " episodes left of --episodes " + std::to_string(budget.episodes);
  return "";
}

// "update 12  return -3.21  success 45%" (and "  best -1.02" when the trainer has a best) for the progress
// line.
std::string progress_extra(const Trainer& trainer, const TrainState& s) {
  if (s.log.empty()) return "";
  const CurveRow& r = s.log.back();
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s %ld  return %.2f", trainer.layout().counter.c_str(), r.step,
                r.means.mean_return);
  std::string out = buf;
  if (!trainer.layout().best_label.empty()) {
    std::snprintf(buf, sizeof buf, "  best %.2f", trainer.best_return());
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "  success %.0f%%", 100.0 * r.means.success_rate);
  return out + buf;
}

// Installs the stop-signal flag (SIGINT, SIGTERM) for the scope of a train command.
struct SignalScope {
  SignalScope() {
    g_interrupted.store(0);
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
  }
  ~SignalScope() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  SignalScope(const SignalScope&) = delete;
  SignalScope& operator=(const SignalScope&) = delete;
};

// Trains with progress and periodic checkpoints until a budget, a stop or the
// stop-signal flag; the folder is kept (committed) once a step's checkpoint is written.
TrainSummary run_training(const TrainArgs& a, Trainer& trainer, TrainState& state, OutputFolder& folder) {
  const long start = state.episodes;
  const std::string label =
      "train " + a.config.trainer + (start > 0 ? " (resumed at " + std::to_string(start) + ")" : "");
  Progress progress(label, std::max(0L, trainer.budget().episodes - start));
  std::string extra = progress_extra(trainer, state);
  TrainHooks hooks;
  hooks.on_episode = [&](long done) { progress.update(done - start, extra); };
  hooks.on_step = [&](const TrainState& s) {
    extra = progress_extra(trainer, s);
    if (s.steps % a.checkpoint_every == 0) {
      write_checkpoint(a, trainer, s);
      folder.commit();
    }
  };
  // Under mpirun the ranks agree (any rank signalled): they stop after the same step.
  hooks.stop_requested = [] { return mpi::any_rank(g_interrupted.load() != 0); };
  const TrainSummary summary = train(trainer, a.env, a.common.threads, state, hooks);
  progress.finish(extra);
  return summary;
}

// Ends a run stopped by SIGINT or SIGTERM: says what was kept; the exit code.
int report_interrupt(const TrainArgs& a, const Trainer& trainer, const TrainState& state, long steps_run,
                     OutputFolder& folder) {
  const int code = 128 + g_interrupted.load();
  const std::string counter = trainer.layout().counter;
  if (steps_run == 0 && !a.resume) {  // nothing trained: leave --out as it was (the destructor)
    std::fprintf(stderr, "salsa train: interrupted before the first %s; nothing kept, %s is as it was\n",
                 counter.c_str(), a.common.out.string().c_str());
    return code;
  }
  folder.commit();
  std::fprintf(stderr,
               "salsa train: interrupted; checkpoint written at %s %ld (%ld episodes); "
               "continue with --resume\n",
               counter.c_str(), state.steps, state.episodes);
  return code;
}

// Trains from the starting state to the end; the exit code.
int train_session(const TrainArgs& a, Trainer& trainer, const nlohmann::json& config, OutputFolder& folder) {
  TrainState state = starting_state(a, config, trainer);
  mpi::any_rank(false);  // under mpirun: every rank has read --out before rank 0 writes to it
  if (a.resume) {
    const std::string done = already_complete(trainer, state);
    if (!done.empty()) {
      folder.commit();
      std::printf("the run in %s is already complete: %s (%ld episodes, %ld env steps); nothing to do\n",
                  a.common.out.string().c_str(), done.c_str(), state.episodes, state.env_steps);
      return 0;
    }
  }
  if (mpi::is_root()) write_json(a.common.out / "config.json", config);
  write_checkpoint(a, trainer, state);
  const TrainSummary summary = run_training(a, trainer, state, folder);
  if (summary.termination == TrainTermination::stop_requested && summary.steps == 0)
    return report_interrupt(a, trainer, state, 0, folder);
  write_checkpoint(a, trainer, state);
  folder.commit();
  const std::string counter = trainer.layout().counter;
  if (summary.termination == TrainTermination::non_finite ||
      summary.termination == TrainTermination::trainer_failed)
    throw std::runtime_error(summary.message + "; " + (a.common.out / "policy.bin").string() +
                             " keeps the last good checkpoint (" + counter + " " +
                             std::to_string(state.steps) + ")");
  std::printf("%s\nwrote %s%s\n", summary.brief_report().c_str(),
              (a.common.out / "policy.bin").string().c_str(),
              trainer.best_params() ? (" and " + (a.common.out / "policy_best.bin").string()).c_str() : "");
  if (summary.termination == TrainTermination::stop_requested)
    return report_interrupt(a, trainer, state, summary.steps, folder);
  return 0;
}

// The trainer of the arguments; UsageError when it cannot run (the refusal says why).
std::unique_ptr<Trainer> make_trainer(const TrainArgs& a) {
  try {
    return a.entry->make(a.config);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

// The command's options for `registry`.
cxxopts::Options train_options(const TrainerRegistry& registry) {
  cxxopts::Options options("salsa train",
                           "Trains a robot policy against the curriculum of MODEL 7 (none, stationary, "
                           "then the CEI pedestrian; training randomisation) with REINFORCE or a "
                           "gradient-free search trainer. Writes config.json, curve.csv, policy.bin and "
                           "train_state.bin (for --resume). docs/training.md, docs/search.md.");
  add_train_options(options, registry);
  return options;
}

}  // namespace

int run_train(int argc, char** argv, const TrainerRegistry& registry) {
  cxxopts::Options options = train_options(registry);
  const auto args = parse_or_throw(options, argc, argv);
  if (args.count("help")) {
    std::cout << options.help(help_groups(registry)) << "\n";
    return 0;
  }
  const SignalScope signals;  // from the start: a signal during the setup stops before the first update
  const TrainArgs a = read_train_args(args, registry);
  const std::unique_ptr<Trainer> trainer = make_trainer(a);
  const nlohmann::json config = train_config(a, *trainer);
  if (a.resume && !std::filesystem::is_directory(a.common.out))
    throw UsageError("--resume: --out " + a.common.out.string() + " is not a folder of an earlier run");
  OutputFolder folder(a.common.out, "salsa train");
  return train_session(a, *trainer, config, folder);
}

int run_train(int argc, char** argv) { return run_train(argc, argv, builtin_trainers()); }

void check_train_args(const std::vector<std::string>& args) {
  const TrainerRegistry registry = builtin_trainers();
  cxxopts::Options options = train_options(registry);
  std::vector<std::string> words = {"salsa train"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  const auto parsed = parse_or_throw(options, static_cast<int>(argv.size()), argv.data());
  const TrainArgs a = read_train_args(parsed, registry);
  const std::unique_ptr<Trainer> trainer = make_trainer(a);
  train_config(a, *trainer);
}

std::vector<std::string> train_option_names(const TrainerRegistry& registry) {
  const cxxopts::Options options = train_options(registry);
  std::vector<std::string> names;
  for (const std::string& group : options.groups())
    for (const cxxopts::HelpOptionDetails& o : options.group_help(group).options)
      for (const std::string& name : o.l) names.push_back(name);
  return names;
}

}  // namespace salsa::cli
