// `salsa train --trainer NAME --reward basic|risk-averse`: trains a robot policy
// (MODEL 7) with REINFORCE or a gradient-free search trainer (cmaes, sep-cmaes,
// openai-es, nlopt:ALGORITHM) and writes config.json (first), curve.csv,
// policy.bin and train_state.bin (everything --resume needs). No model logic here.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/eval/result_files.hpp"
#include "salsa/nn/checkpoint.hpp"
#include "salsa/rl/parallel.hpp"
#include "salsa/train/reinforce.hpp"
#include "salsa/train/reward_scale.hpp"
#include "salsa/train/search_trainer.hpp"

namespace salsa::cli {

namespace {

// The one flag a signal handler may set. It is the only non-const static of
// src/: a POSIX signal handler can reach nothing else (STYLE rule 1 exception).
std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the SIGINT flag must be lock-free");

// SIGINT: ask the trainer to stop between updates; a second SIGINT kills as usual.
extern "C" void on_sigint(int) {
  g_interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);
}

// The trainers `salsa train` knows: reinforce, then the search trainers.
std::vector<std::string> trainer_names() {
  std::vector<std::string> names = {"reinforce"};
  for (const std::string& n : search_trainer_names()) names.push_back(n);
  return names;
}

// Everything the command resolved from its arguments.
struct TrainArgs {
  CommonArgs common;
  std::string trainer;
  bool risk_averse = false;
  std::string reward_scale_text;  // --reward-scale as given
  RewardScale reward_scale;
  ReinforceOptions reinforce;
  SearchTrainerOptions search;
  EnvParams env = training_env_params();
  int checkpoint_every = 10;  // [-] updates (generations) between checkpoints
  bool resume = false;
  bool wall_time = true;

  bool is_search() const { return trainer != "reinforce"; }
};

void add_train_options(cxxopts::Options& options) {
  const ReinforceOptions d;
  const SearchTrainerOptions s;
  options.add_options()
      ("trainer", "trainer: reinforce, cmaes, sep-cmaes, openai-es, nlopt:GN_ESCH|GN_CRS2_LM|GN_ISRES|LN_SBPLX|"
                  "LN_NELDERMEAD|LN_BOBYQA|LN_COBYLA", cxxopts::value<std::string>()->default_value("reinforce"))
      ("reward", "reward: basic or risk-averse (adds the CEI perceived-risk term, MODEL 6)", cxxopts::value<std::string>()->default_value("basic"))
      ("reward-scale", "scale MODEL 6 reward terms, TERM=FACTOR[,TERM=FACTOR...]; terms: progress, speed, heading, "
                       "input, input_change, collision, out_of_bounds, finish, timeout, perceived_risk",
                       cxxopts::value<std::string>()->default_value(""))
      ("episodes", "training budget in episodes (MODEL 7: 12000)", cxxopts::value<long>()->default_value(std::to_string(d.episodes)))
      ("budget-env-steps", "also stop once this many environment steps are done, checked between updates "
                           "or generations (0: none)", cxxopts::value<long>()->default_value("0"))
      ("hidden", "hidden layer widths, comma-separated (MODEL 7: 256,256,256)", cxxopts::value<std::string>()->default_value("256,256,256"))
      ("init-std", "policy std at initialisation", cxxopts::value<double>()->default_value("0.55"))
      ("curriculum-none", "first episodes without a pedestrian (MODEL 7: 1000)", cxxopts::value<long>()->default_value("1000"))
      ("curriculum-stationary", "then episodes with a standing pedestrian (MODEL 7: 1000); CEI after", cxxopts::value<long>()->default_value("1000"))
      ("planner", "CEI replan solver: sqp, slsqp, mma, ccsaq, ipopt", cxxopts::value<std::string>()->default_value("sqp"))
      ("checkpoint-every", "updates (generations) between checkpoints (policy.bin, train_state.bin, curve.csv)", cxxopts::value<int>()->default_value("10"))
      ("resume", "continue the run in --out from its train_state.bin (same options)")
      ("no-wall-time", "leave curve.csv's wall_s empty so that runs compare byte for byte");
  options.add_options("reinforce")
      ("batch", "reinforce: episodes per update (MODEL 7: 20)", cxxopts::value<int>()->default_value(std::to_string(d.batch_episodes)))
      ("lr", "learning rate: reinforce AdamW (MODEL 7: 1e-3; default 3e-4, see docs/training.md), openai-es Adam (default 0.01)", cxxopts::value<double>())
      ("weight-decay", "reinforce: AdamW decoupled weight decay (default 0.01); openai-es: L2 coefficient (default 0.005)", cxxopts::value<double>())
      ("gamma", "reinforce: discount of the returns-to-go (MODEL 7: 0.99)", cxxopts::value<double>()->default_value("0.99"))
      ("variance-reduction", "reinforce: normalise (batch return normalisation) or baseline (running average)", cxxopts::value<std::string>()->default_value("normalise"))
      ("baseline-decay", "reinforce: running baseline: b <- decay b + (1 - decay) mean G", cxxopts::value<double>()->default_value("0.9"))
      ("max-grad-norm", "reinforce: clip the gradient to this L2 norm (0: no clipping)", cxxopts::value<double>()->default_value("0"))
      ("entropy-coef", "reinforce: weight of the per-step entropy bonus", cxxopts::value<double>()->default_value("0"));
  options.add_options("search")
      ("space", "search space: full, layers:LIST (hidden-layer indices from 0, ranges A-B, 'head'; e.g. layers:head), "
                "subspace:D (theta = theta0 + P z, P random n x D)", cxxopts::value<std::string>()->default_value("full"))
      ("eval-episodes", "episodes per candidate, mean-action policy, the same for every candidate of a generation",
                        cxxopts::value<int>()->default_value(std::to_string(s.eval_episodes)))
      ("population", "candidates per generation (0: the strategy's default; nlopt: its GN_* population)", cxxopts::value<int>()->default_value("0"))
      ("sigma", "initial step in z units (0: auto, 0.02 per parameter; 0.02 sqrt(n/D) in subspace:D)", cxxopts::value<double>()->default_value("0"))
      ("box", "nlopt: bounds z0 -/+ this (0: auto, 10 sigma)", cxxopts::value<double>()->default_value("0"))
      ("ipop", "cmaes, sep-cmaes: IPOP restarts with doubled population after a convergence stop", cxxopts::value<int>()->default_value("0"))
      ("max-memory-mb", "refuse a strategy whose working memory exceeds this", cxxopts::value<double>()->default_value("4096"))
      ("max-dense-mb", "subspace:D: store P (4 n D bytes) up to this size, else regenerate it at every use (slow)", cxxopts::value<double>()->default_value("1024"));
  add_common_options(options, "out/train");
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

// The trainer name, checked against trainer_names().
std::string parse_trainer(const std::string& name) {
  std::string valid;
  for (const std::string& t : trainer_names()) {
    if (name == t) return name;
    valid += (valid.empty() ? "" : ", ") + t;
  }
  throw UsageError("--trainer '" + name + "': unknown; valid: " + valid);
}

// UsageError when an option of another trainer family was given.
void refuse_foreign_options(const cxxopts::ParseResult& args, bool search) {
  const std::vector<const char*> reinforce_only = {"batch", "gamma", "variance-reduction", "baseline-decay",
                                                   "max-grad-norm", "entropy-coef"};
  const std::vector<const char*> search_only = {"space", "eval-episodes", "population", "sigma", "box", "ipop",
                                                "max-memory-mb", "max-dense-mb"};
  for (const char* name : search ? reinforce_only : search_only)
    if (args.count(name) > 0)
      throw UsageError(std::string("--") + name + " applies to " +
                       (search ? "--trainer reinforce only" : "the search trainers only (cmaes, sep-cmaes, openai-es, nlopt:...)"));
  if (search && args["trainer"].as<std::string>() != "openai-es")
    for (const char* name : {"lr", "weight-decay"})
      if (args.count(name) > 0)
        throw UsageError(std::string("--") + name + " applies to --trainer reinforce and openai-es only");
}

// The REINFORCE options of the arguments.
void read_reinforce_args(const cxxopts::ParseResult& args, TrainArgs& a) {
  ReinforceOptions& r = a.reinforce;
  r.batch_episodes = args["batch"].as<int>();
  if (args.count("lr")) r.adamw.lr = args["lr"].as<double>();
  if (args.count("weight-decay")) r.adamw.weight_decay = args["weight-decay"].as<double>();
  r.gamma = args["gamma"].as<double>();
  try {
    r.variance_reduction = parse_variance_reduction(args["variance-reduction"].as<std::string>());
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--variance-reduction: ") + e.what());
  }
  r.baseline_decay = args["baseline-decay"].as<double>();
  r.max_grad_norm = args["max-grad-norm"].as<double>();
  r.entropy_coef = args["entropy-coef"].as<double>();
  r.init_seed = reinforce_init_seed(r, a.common.seed);
}

// The search-trainer options of the arguments (network, curriculum, budgets copied from REINFORCE's).
void read_search_args(const cxxopts::ParseResult& args, TrainArgs& a) {
  SearchTrainerOptions& o = a.search;
  o.trainer = a.trainer;
  o.policy = a.reinforce.policy;
  o.curriculum = a.reinforce.curriculum;
  o.episodes = a.reinforce.episodes;
  o.env_steps = a.reinforce.env_steps_budget;
  try {
    o.space = parse_search_space(args["space"].as<std::string>());
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  o.eval_episodes = args["eval-episodes"].as<int>();
  o.population = args["population"].as<int>();
  o.sigma = args["sigma"].as<double>();
  o.box_half_width = args["box"].as<double>();
  o.ipop_restarts = args["ipop"].as<int>();
  o.max_memory_mb = args["max-memory-mb"].as<double>();
  o.space.max_dense_mb = args["max-dense-mb"].as<double>();
  if (args.count("lr")) o.learning_rate = args["lr"].as<double>();
  if (args.count("weight-decay")) o.weight_decay = args["weight-decay"].as<double>();
  o.init_seed = search_init_seed(o, a.common.seed);
}

// Reads and validates every option; throws UsageError before any file exists.
TrainArgs read_train_args(const cxxopts::ParseResult& args) {
  TrainArgs a;
  a.common = read_common(args);
  a.trainer = parse_trainer(args["trainer"].as<std::string>());
  refuse_foreign_options(args, a.is_search());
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
  ReinforceOptions& r = a.reinforce;
  r.episodes = args["episodes"].as<long>();
  r.env_steps_budget = args["budget-env-steps"].as<long>();
  r.policy.hidden_sizes = parse_hidden(args["hidden"].as<std::string>());
  r.policy.init_std = args["init-std"].as<double>();
  r.curriculum.none_episodes = args["curriculum-none"].as<long>();
  r.curriculum.stationary_episodes = args["curriculum-stationary"].as<long>();
  read_reinforce_args(args, a);
  if (a.is_search()) read_search_args(args, a);
  a.env.reward.risk_averse = a.risk_averse;
  a.env.reward = scale_reward_weights(a.env.reward, a.reward_scale);
  a.env.cei.planner.algorithm = parse_planner(args["planner"].as<std::string>());
  a.checkpoint_every = args["checkpoint-every"].as<int>();
  if (a.checkpoint_every <= 0)
    throw UsageError("--checkpoint-every " + std::to_string(a.checkpoint_every) + ": must be >= 1 (updates)");
  a.resume = args.count("resume") > 0;
  a.wall_time = args.count("no-wall-time") == 0;
  std::string error;
  if (!r.is_valid(&error) || !a.env.is_valid(&error)) throw UsageError(error);
  if (a.is_search() && !a.search.is_valid(&error)) throw UsageError(error);
  return a;
}

nlohmann::json to_json(const PolicyOptions& p) {
  return {{"obs_size", p.obs_size}, {"hidden_sizes", p.hidden_sizes}, {"action_size", p.action_size},
          {"leaky_slope", p.leaky_slope}, {"layer_norm_eps", p.layer_norm_eps},
          {"mean_squash", to_string(p.mean_squash)}, {"std_squash", to_string(p.std_squash)},
          {"min_std", p.min_std}, {"log_std_min", p.log_std_min}, {"log_std_max", p.log_std_max},
          {"init_std", p.init_std}, {"hidden_init_gain", p.hidden_init_gain},
          {"head_init_gain", p.head_init_gain}, {"num_params", Policy(p).num_params()}};
}

nlohmann::json to_json(const ReinforceOptions& r) {
  const AdamWOptions& o = r.adamw;
  return {{"gamma", r.gamma}, {"batch_episodes", r.batch_episodes},
          {"variance_reduction", to_string(r.variance_reduction)},
          {"normalisation_eps", r.normalisation_eps}, {"baseline_decay", r.baseline_decay},
          {"max_grad_norm", r.max_grad_norm}, {"entropy_coef", r.entropy_coef}, {"init_seed", r.init_seed},
          {"adamw", {{"lr", o.lr}, {"beta1", o.beta1}, {"beta2", o.beta2}, {"eps", o.eps},
                     {"weight_decay", o.weight_decay}, {"maximize", o.maximize}}},
          {"curriculum", {{"none_episodes", r.curriculum.none_episodes},
                          {"stationary_episodes", r.curriculum.stationary_episodes}}}};
}

nlohmann::json to_json(const EnvParams& e) {
  const RewardWeights& w = e.reward;
  const BicycleParams& b = e.bicycle;
  return {{"world", salsa::to_json(e.world)}, {"cei", salsa::to_json(e.cei)},
          {"bicycle", {{"wheelbase_m", b.wheelbase_m}, {"max_acc_mps2", b.max_acc_mps2},
                       {"max_steering_rad", b.max_steering_rad}, {"initial_speed_mps", b.initial_speed_mps}}},
          {"reward", {{"progress_per_m", w.progress_per_m}, {"speed_deviation", w.speed_deviation},
                      {"heading_deviation", w.heading_deviation}, {"input_magnitude", w.input_magnitude},
                      {"input_change", w.input_change}, {"collision", w.collision},
                      {"out_of_bounds", w.out_of_bounds}, {"finish", w.finish}, {"timeout", w.timeout},
                      {"perceived_risk", w.perceived_risk}, {"risk_averse", w.risk_averse},
                      {"target_speed_mps", w.target_speed_mps}}},
          {"threshold", {e.threshold.min, e.threshold.max}},
          {"offset_x_m", {e.offset_x_m.min, e.offset_x_m.max}},
          {"offset_y_m", {e.offset_y_m.min, e.offset_y_m.max}},
          {"end_when_robot_finishes", e.end_when_robot_finishes}};
}

// The resolved search options (population, sigma, seeds) of a run.
nlohmann::json to_json(const SearchRun& run) {
  const SearchTrainerOptions& o = run.options;
  const int d = run.space.dimension();
  nlohmann::json j = {{"space", to_string(o.space)}, {"dimension", d},
                      {"eval_episodes", o.eval_episodes}, {"population", run.strategy->population()},
                      {"sigma", resolved_sigma(o, run.policy.num_params(), d)}, {"init_seed", o.init_seed},
                      {"max_memory_mb", o.max_memory_mb},
                      {"curriculum", {{"none_episodes", o.curriculum.none_episodes},
                                      {"stationary_episodes", o.curriculum.stationary_episodes}}}};
  if (o.space.kind == SearchSpaceKind::subspace) j["projection_seed"] = o.space.projection_seed;
  if (o.trainer == "cmaes" || o.trainer == "sep-cmaes") j["ipop_restarts"] = o.ipop_restarts;
  if (o.trainer == "openai-es") {
    j["learning_rate"] = o.learning_rate;
    j["weight_decay"] = o.weight_decay;
  }
  if (o.trainer.rfind("nlopt:", 0) == 0) j["box_half_width"] = resolved_box(o, run.policy.num_params(), d);
  return j;
}

// config.json: every resolved option. The keys under "run" must match on --resume.
nlohmann::json train_config(const TrainArgs& a, const SearchRun* search) {
  nlohmann::json run = {{"trainer", a.trainer}, {"reward", a.risk_averse ? "risk-averse" : "basic"},
                        {"seed", a.common.seed}, {"policy", to_json(a.reinforce.policy)}, {"env", to_json(a.env)}};
  if (search != nullptr) run["search"] = to_json(*search);
  else run["reinforce"] = to_json(a.reinforce);
  nlohmann::json scale = nlohmann::json::object();
  for (const auto& [term, factor] : a.reward_scale) scale[term] = factor;
  nlohmann::json config = {{"command", "train"}, {"run", run}, {"episodes", a.reinforce.episodes},
                           {"budget_env_steps", a.reinforce.env_steps_budget}, {"reward_scale", scale},
                           {"threads_given", a.common.threads}, {"threads_used", resolve_threads(a.common.threads)},
                           {"checkpoint_every", a.checkpoint_every}, {"resume", a.resume}, {"wall_time", a.wall_time}};
  if (search != nullptr) config["search_space"] = search->space.describe();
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
    return "";
  }
  if (saved == now) return "";
  return path + " is " + saved.dump() + " in the saved run but " + now.dump() + " now";
}

// ---- files ------------------------------------------------------------------

// Column names of curve.csv: DESIGN's five first, then REINFORCE's own.
const std::vector<std::string>& curve_columns() {
  static const std::vector<std::string> columns = {
      "episodes", "env_steps", "wall_s", "mean_return", "success_rate", "update", "stage",
      "mean_steps", "reward_progress", "reward_speed", "reward_heading", "reward_input",
      "reward_input_change", "reward_collision", "reward_out_of_bounds", "reward_finish",
      "reward_timeout", "reward_perceived_risk", "mean_max_norm_risk", "mean_cei_risk",
      "grad_norm", "objective", "mean_std"};
  return columns;
}

// An empty field for NaN (not applicable).
CsvField value_or_empty(double v) { return std::isfinite(v) ? CsvField(v) : CsvField(std::nullopt); }

// The fields both curve files share, in their column order: DESIGN's five,
// the update or generation counter, the stage ("cei", or "stationary+cei"
// across a boundary), the mean length, the reward terms and the CEI risks.
template <typename Row>
std::vector<CsvField> shared_curve_fields(const Row& r, long counter, bool wall_time) {
  const RewardTotals& t = r.mean_rewards;
  std::string stage(to_string(r.stage_first));
  if (r.stage_last != r.stage_first) {
    stage += '+';
    stage += to_string(r.stage_last);
  }
  return {r.episodes, r.env_steps, wall_time ? CsvField(r.wall_s) : CsvField(std::nullopt),
          r.mean_return, r.success_rate, counter, stage, r.mean_steps, t.progress, t.speed,
          t.heading, t.input, t.input_change, t.collision, t.out_of_bounds, t.finish, t.timeout,
          t.perceived_risk, value_or_empty(r.mean_max_norm_risk), value_or_empty(r.mean_cei_risk)};
}

// Writes curve.csv from the log, one row per update (atomically).
void write_curve(const std::filesystem::path& path, const std::vector<ReinforceLogRow>& log, bool wall_time) {
  CsvWriter out(path, curve_columns());
  for (const ReinforceLogRow& r : log) {
    std::vector<CsvField> fields = shared_curve_fields(r, r.update, wall_time);
    fields.insert(fields.end(), {r.grad_norm, r.objective, r.mean_std});
    out.write_row(fields);
  }
  out.commit();
}

// Column names of a search trainer's curve.csv: DESIGN's five, then its own.
const std::vector<std::string>& search_curve_columns() {
  static const std::vector<std::string> columns = {
      "episodes", "env_steps", "wall_s", "mean_return", "success_rate", "generation", "stage",
      "mean_steps", "reward_progress", "reward_speed", "reward_heading", "reward_input",
      "reward_input_change", "reward_collision", "reward_out_of_bounds", "reward_finish",
      "reward_timeout", "reward_perceived_risk", "mean_max_norm_risk", "mean_cei_risk",
      "best_return", "best_ever_return", "sigma", "grad_norm"};
  return columns;
}

// Writes a search trainer's curve.csv, one row per generation (atomically).
void write_search_curve(const std::filesystem::path& path, const std::vector<SearchLogRowCurve>& log, bool wall_time) {
  CsvWriter out(path, search_curve_columns());
  for (const SearchLogRowCurve& r : log) {
    std::vector<CsvField> fields = shared_curve_fields(r, r.generation, wall_time);
    fields.insert(fields.end(), {r.best_return, r.best_ever_return, value_or_empty(r.sigma), value_or_empty(r.grad_norm)});
    out.write_row(fields);
  }
  out.commit();
}

// Writes train_state.bin (for --resume), then policy.bin (for evaluate), then curve.csv.
void write_checkpoint(const TrainArgs& a, const ReinforceState& state) {
  const std::filesystem::path& out = a.common.out;
  save_reinforce_state((out / "train_state.bin").string(), a.reinforce, a.common.seed, state);
  save_policy((out / "policy.bin").string(), Policy(a.reinforce.policy), state.params);
  write_curve(out / "curve.csv", state.log, a.wall_time);
}

// The same for a search run: policy.bin holds the deployed point theta(mean).
void write_search_checkpoint(const TrainArgs& a, const SearchRun& run, const SearchTrainerState& state) {
  const std::filesystem::path& out = a.common.out;
  save_search_state((out / "train_state.bin").string(), run, state);
  save_policy((out / "policy.bin").string(), run.policy, deployed_params(run.space, *run.strategy));
  write_search_curve(out / "curve.csv", state.log, a.wall_time);
}

// Checks a fresh run's folder, or --resume's saved options; returns true when resuming.
bool check_resume(const TrainArgs& a, const nlohmann::json& config) {
  const std::filesystem::path state_path = a.common.out / "train_state.bin";
  if (!a.resume) {
    if (std::filesystem::exists(state_path))
      throw UsageError("--out " + a.common.out.string() + " already holds a training run (train_state.bin); "
                       "pass --resume to continue it or choose another --out");
    return false;
  }
  if (!std::filesystem::exists(state_path))
    throw UsageError("--resume: " + state_path.string() + " does not exist; start without --resume");
  nlohmann::json saved;
  try {
    std::ifstream in(a.common.out / "config.json");
    saved = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw UsageError("--resume: cannot read " + (a.common.out / "config.json").string() + ": " + e.what());
  }
  const std::string diff = json_difference(saved.value("run", nlohmann::json::object()), config["run"], "");
  if (!diff.empty())
    throw UsageError("--resume: option " + diff + "; pass the options of the original run");
  return true;
}

// The starting state: fresh, or --resume's.
ReinforceState starting_state(const TrainArgs& a, const nlohmann::json& config) {
  if (!check_resume(a, config)) return initial_reinforce_state(a.reinforce, a.common.seed);
  try {
    return load_reinforce_state((a.common.out / "train_state.bin").string(), a.reinforce, a.common.seed);
  } catch (const std::exception& e) {
    throw UsageError(std::string("--resume: ") + e.what());
  }
}

// The same for a search run.
SearchTrainerState starting_search_state(const TrainArgs& a, const nlohmann::json& config, SearchRun& run) {
  if (!check_resume(a, config)) return {};
  try {
    SearchTrainerState state = load_search_state((a.common.out / "train_state.bin").string(), run);
    restore_search_strategy(run, state);
    return state;
  } catch (const std::exception& e) {
    throw UsageError(std::string("--resume: ") + e.what());
  }
}

// "update 12  return -3.21  success 45%" for the progress line.
std::string progress_extra(const ReinforceState& s) {
  if (s.log.empty()) return "";
  const ReinforceLogRow& r = s.log.back();
  char buf[128];
  std::snprintf(buf, sizeof buf, "update %ld  return %.2f  success %.0f%%", r.update, r.mean_return,
                100.0 * r.success_rate);
  return buf;
}

// "gen 12  return -3.21  best -1.02  success 45%" for the progress line.
std::string progress_extra(const SearchTrainerState& s) {
  if (s.log.empty()) return "";
  const SearchLogRowCurve& r = s.log.back();
  char buf[160];
  std::snprintf(buf, sizeof buf, "gen %ld  return %.2f  best %.2f  success %.0f%%", r.generation, r.mean_return,
                r.best_ever_return, 100.0 * r.success_rate);
  return buf;
}

// Installs the SIGINT flag for the scope of a training call.
struct SigintScope {
  SigintScope() {
    g_interrupted.store(false);
    std::signal(SIGINT, on_sigint);
  }
  ~SigintScope() { std::signal(SIGINT, SIG_DFL); }
  SigintScope(const SigintScope&) = delete;
  SigintScope& operator=(const SigintScope&) = delete;
};

// The progress line's label.
std::string progress_label(const TrainArgs& a, long start) {
  return "train " + a.trainer + (start > 0 ? " (resumed at " + std::to_string(start) + ")" : "");
}

// Trains with progress, periodic checkpoints and the SIGINT flag.
// `last_checkpoint` tracks the update of the newest checkpoint on disk.
ReinforceSummary run_training(const TrainArgs& a, ReinforceState& state, long& last_checkpoint) {
  const long start = state.episodes;
  Progress progress(progress_label(a, start), static_cast<int>(std::max(0L, a.reinforce.episodes - start)));
  std::string extra = progress_extra(state);
  ReinforceHooks hooks;
  hooks.on_episode = [&](long done) { progress.update(static_cast<int>(done - start), extra); };
  hooks.on_update = [&](const ReinforceState& s) {
    extra = progress_extra(s);
    if (s.updates % a.checkpoint_every != 0) return;
    write_checkpoint(a, s);
    last_checkpoint = s.updates;
  };
  hooks.stop_requested = [] { return g_interrupted.load(); };
  ReinforceSummary summary;
  {
    SigintScope sigint;
    summary = train_reinforce(a.reinforce, a.env, a.common.seed, a.common.threads, state, hooks);
  }
  progress.finish(extra);
  return summary;
}

// The same for a search run (checkpoints every K generations).
SearchTrainSummary run_search_training(const TrainArgs& a, SearchRun& run, SearchTrainerState& state) {
  const long start = state.episodes;
  Progress progress(progress_label(a, start), static_cast<int>(std::max(0L, a.search.episodes - start)));
  std::string extra = progress_extra(state);
  SearchHooks hooks;
  hooks.on_episode = [&](long done) { progress.update(static_cast<int>(done - start), extra); };
  hooks.on_generation = [&](const SearchTrainerState& s) {
    extra = progress_extra(s);
    if (s.generations % a.checkpoint_every == 0) write_search_checkpoint(a, run, s);
  };
  hooks.stop_requested = [] { return g_interrupted.load(); };
  SearchTrainSummary summary;
  {
    SigintScope sigint;
    summary = train_search(run, a.env, a.common.threads, state, hooks);
  }
  progress.finish(extra);
  return summary;
}

// REINFORCE from the starting state to the end; the exit code.
int train_with_reinforce(const TrainArgs& a, const nlohmann::json& config) {
  ReinforceState state = starting_state(a, config);
  write_json(a.common.out / "config.json", config);
  write_checkpoint(a, state);
  long last_checkpoint = state.updates;
  const ReinforceSummary summary = run_training(a, state, last_checkpoint);
  if (summary.termination == ReinforceTermination::non_finite) {
    write_curve(a.common.out / "curve.csv", state.log, a.wall_time);
    throw std::runtime_error(summary.message + "; " + (a.common.out / "policy.bin").string() +
                             " keeps the last good checkpoint (update " + std::to_string(last_checkpoint) + ")");
  }
  write_checkpoint(a, state);
  std::printf("%s\nwrote %s\n", summary.brief_report().c_str(), (a.common.out / "policy.bin").string().c_str());
  if (summary.termination == ReinforceTermination::stop_requested) {
    std::fprintf(stderr, "salsa train: interrupted; checkpoint written at update %ld (%ld episodes); "
                         "continue with --resume\n", state.updates, state.episodes);
    return 130;
  }
  return 0;
}

// A search trainer from the starting state to the end; the exit code.
int train_with_search(const TrainArgs& a, SearchRun& run, const nlohmann::json& config) {
  SearchTrainerState state = starting_search_state(a, config, run);
  write_json(a.common.out / "config.json", config);
  write_search_checkpoint(a, run, state);
  const SearchTrainSummary summary = run_search_training(a, run, state);
  write_search_checkpoint(a, run, state);
  if (run.strategy->termination() == SearchTermination::solver_failure)
    throw std::runtime_error(summary.message + "; " + (a.common.out / "policy.bin").string() +
                             " holds the deployed point of generation " + std::to_string(state.generations));
  std::printf("%s\nwrote %s\n", summary.brief_report().c_str(), (a.common.out / "policy.bin").string().c_str());
  if (summary.termination == SearchTrainTermination::stop_requested) {
    std::fprintf(stderr, "salsa train: interrupted; checkpoint written at generation %ld (%ld episodes); "
                         "continue with --resume\n", state.generations, state.episodes);
    return 130;
  }
  return 0;
}

// The search run of the arguments; UsageError when it cannot run (the refusal says why).
std::unique_ptr<SearchRun> make_search_run(const TrainArgs& a) {
  try {
    return std::make_unique<SearchRun>(a.search, a.common.seed);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

}  // namespace

int run_train(int argc, char** argv) {
  cxxopts::Options options("salsa train",
                           "Trains a robot policy against the curriculum of MODEL 7 (none, stationary, "
                           "then the CEI pedestrian; training randomisation) with REINFORCE or a "
                           "gradient-free search trainer. Writes config.json, curve.csv, policy.bin and "
                           "train_state.bin (for --resume). docs/training.md, docs/search.md.");
  add_train_options(options);
  const auto args = parse_or_throw(options, argc, argv);
  if (args.count("help")) {
    std::cout << options.help({"", "reinforce", "search", "common"}) << "\n";
    return 0;
  }
  const TrainArgs a = read_train_args(args);
  const std::unique_ptr<SearchRun> search = a.is_search() ? make_search_run(a) : nullptr;
  const nlohmann::json config = train_config(a, search.get());
  if (a.resume && !std::filesystem::is_directory(a.common.out))
    throw UsageError("--resume: --out " + a.common.out.string() + " is not a folder of an earlier run");
  prepare_out_dir(a.common.out);
  return search ? train_with_search(a, *search, config) : train_with_reinforce(a, config);
}

}  // namespace salsa::cli
