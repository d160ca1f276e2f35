// The search trainer, top to bottom: 0. options, 1. feasibility (refuse at
// start, say what would work), 2. the strategy, 3. one generation (ask, z ->
// theta, rollouts with common random numbers, tell), 4. the log row, 5. the
// loop with its budgets, 6. the state file.
#include "salsa/train/search_trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "salsa/core/binary_io.hpp"
#include "salsa/rl/parallel.hpp"
#include "salsa/rl/rollout.hpp"
#include "salsa/rl/seeding.hpp"
#include "salsa/train/cmaes.hpp"
#include "salsa/train/nlopt_search.hpp"
#include "salsa/train/openai_es.hpp"
#include "salsa/train/reinforce.hpp"
#include "salsa/train/sep_cmaes.hpp"
#include "salsa/core/validate.hpp"

namespace salsa {

// ---- 0. Options ----------------------------------------------------------------

const std::vector<std::string>& search_trainer_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v = {"cmaes", "sep-cmaes", "openai-es"};
    for (const std::string& a : nlopt_search_algorithms()) v.push_back("nlopt:" + a);
    return v;
  }();
  return names;
}

namespace {

bool is_nlopt(const std::string& trainer) { return trainer.rfind("nlopt:", 0) == 0; }
std::string nlopt_algorithm(const std::string& trainer) { return trainer.substr(6); }

}  // namespace

bool SearchTrainerOptions::is_valid(std::string* error) const {
  const auto& names = search_trainer_names();
  if (std::find(names.begin(), names.end(), trainer) == names.end()) {
    std::string valid;
    for (const std::string& n : names) valid += (valid.empty() ? "" : ", ") + n;
    return detail::option_fails(error, "SearchTrainerOptions::trainer", trainer, ("one of " + valid).c_str());
  }
  if (!policy.is_valid(error) || !curriculum.is_valid(error) || !space.is_valid(error)) return false;
  if (policy.obs_size != kObservationSize || policy.action_size != 2)
    return detail::option_fails(error, "SearchTrainerOptions::policy", policy_shape(policy),
                                "a 13-observation, 2-action network (MODEL 6)");
  SALSA_OPTION_GE(SearchTrainerOptions, episodes, 1);
  SALSA_OPTION_GE(SearchTrainerOptions, env_steps, 0);
  SALSA_OPTION_GE(SearchTrainerOptions, eval_episodes, 1);
  SALSA_OPTION_GE(SearchTrainerOptions, population, 0);
  SALSA_OPTION_GE(SearchTrainerOptions, sigma, 0.0);
  SALSA_OPTION_GE(SearchTrainerOptions, box_half_width, 0.0);
  SALSA_OPTION_GE(SearchTrainerOptions, ipop_restarts, 0);
  SALSA_OPTION_GT(SearchTrainerOptions, learning_rate, 0.0);
  SALSA_OPTION_GE(SearchTrainerOptions, weight_decay, 0.0);
  SALSA_OPTION_GT(SearchTrainerOptions, max_memory_mb, 0.0);
  return true;
}

double resolved_sigma(const SearchTrainerOptions& o, Eigen::Index num_params, int d) {
  if (o.sigma > 0.0) return o.sigma;
  // 0.02 per parameter (Salimans et al. 2017); P's columns have norm ~1, so a
  // step sigma in z moves each parameter by sigma sqrt(d / n).
  if (o.space.kind == SearchSpaceKind::subspace)
    return 0.02 * std::sqrt(static_cast<double>(num_params) / static_cast<double>(d));
  return 0.02;
}

double resolved_box(const SearchTrainerOptions& o, Eigen::Index num_params, int d) {
  return o.box_half_width > 0.0 ? o.box_half_width : 10.0 * resolved_sigma(o, num_params, d);
}

std::uint64_t search_init_seed(const SearchTrainerOptions& options, std::uint64_t seed) {
  ReinforceOptions r;
  r.init_seed = options.init_seed;
  return reinforce_init_seed(r, seed);
}

// ---- 1. Feasibility ----------------------------------------------------------------

namespace {

// Candidates per generation the strategy will use at dimension d.
int resolved_population(const SearchTrainerOptions& o, int d) {
  if (is_nlopt(o.trainer)) return 1;
  if (o.population > 0) return o.population;
  return o.trainer == "openai-es" ? default_openai_es_population(d) : default_cma_population(d);
}

// "152 GB", "44 MB".
std::string format_bytes(double bytes) {
  char buf[32];
  if (bytes >= 1e12) std::snprintf(buf, sizeof buf, "%.1f TB", bytes / 1e12);
  else if (bytes >= 1e9) std::snprintf(buf, sizeof buf, "%.0f GB", bytes / 1e9);
  else std::snprintf(buf, sizeof buf, "%.0f MB", bytes / 1e6);
  return buf;
}

// Why NLopt cannot run at dimension d ("" when it can).
std::string nlopt_problem(const SearchTrainerOptions& o, int d) {
  const NloptFootprint f = nlopt_footprint(nlopt_algorithm(o.trainer), d, o.population);
  if (f.memory_bytes > o.max_memory_mb * 1e6)
    return "needs " + format_bytes(f.memory_bytes) + " for d = " + std::to_string(d) + " (" + f.memory_formula +
           "), above --max-memory-mb " + std::to_string(static_cast<long>(o.max_memory_mb));
  const double episodes = static_cast<double>(f.evaluations_before_first_step) * o.eval_episodes;
  if (episodes > static_cast<double>(o.episodes))
    return "needs " + std::to_string(f.evaluations_before_first_step) + " evaluations (" +
           std::to_string(static_cast<long>(episodes)) + " episodes at --eval-episodes " +
           std::to_string(o.eval_episodes) + ") before its first step at d = " + std::to_string(d) +
           ", more than the budget of " + std::to_string(o.episodes) + " episodes";
  return "";
}

// Largest D in [1, hi] for which NLopt is feasible (0: none); feasibility falls with D.
int largest_nlopt_dimension(const SearchTrainerOptions& o, int hi) {
  if (!nlopt_problem(o, 1).empty()) return 0;
  int lo = 1;
  while (lo < hi) {
    const int mid = lo + (hi - lo + 1) / 2;
    if (nlopt_problem(o, mid).empty()) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

}  // namespace

std::string search_feasibility(const SearchTrainerOptions& o, int d) {
  const std::string space = to_string(o.space);
  if (o.trainer == "cmaes") {
    const double bytes = 16.0 * static_cast<double>(d) * static_cast<double>(d);
    const int dmax = std::min<int>(CmaEs::kMaxDimension,
                                   static_cast<int>(std::sqrt(o.max_memory_mb * 1e6 / 16.0)));
    if (d > dmax)
      return "cmaes needs " + format_bytes(bytes) + " for d = " + std::to_string(d) +
             " (C and B: 16 d^2 bytes; an O(d^3) eigendecomposition; at most d = " + std::to_string(dmax) +
             ") in --space " + space + "; use --space subspace:" + std::to_string(std::min(500, dmax)) +
             " or --trainer sep-cmaes";
  }
  if (is_nlopt(o.trainer)) {
    const std::string why = nlopt_problem(o, d);
    if (!why.empty()) {
      const int dmax = largest_nlopt_dimension(o, d);
      return o.trainer + " " + why + " in --space " + space + "; " +
             (dmax > 0 ? "use --space subspace:" + std::to_string(dmax) + " (or smaller)"
                       : std::string("raise --episodes or lower --eval-episodes")) +
             " or --trainer sep-cmaes";
    }
  }
  const long per_generation = static_cast<long>(resolved_population(o, d)) * o.eval_episodes;
  if (per_generation > o.episodes)
    return o.trainer + " needs " + std::to_string(per_generation) + " episodes per generation (population " +
           std::to_string(resolved_population(o, d)) + " x --eval-episodes " + std::to_string(o.eval_episodes) +
           ") but the budget is " + std::to_string(o.episodes) +
           " episodes; raise --episodes or lower --population / --eval-episodes";
  return "";
}

// ---- 2. The strategy ---------------------------------------------------------------

std::unique_ptr<SearchStrategy> make_search_strategy(const SearchTrainerOptions& o, const Eigen::VectorXd& z0,
                                                     Eigen::Index num_params, std::uint64_t seed) {
  const int d = static_cast<int>(z0.size());
  const std::string why = search_feasibility(o, d);
  if (!why.empty()) throw std::invalid_argument(why);
  const double sigma = resolved_sigma(o, num_params, d);
  const std::uint64_t strategy_seed = mix_seed(seed ^ 0x5EA4C457A7E6ULL);
  if (o.trainer == "cmaes" || o.trainer == "sep-cmaes") {
    // The trainer owns the budget (episodes): the strategy's own limits stay off,
    // so a resumed run with a larger --episodes keeps the same options.
    if (o.trainer == "cmaes") {
      CmaesOptions c;
      c.population = o.population;
      c.sigma0 = sigma;
      c.ipop_restarts = o.ipop_restarts;
      c.seed = strategy_seed;
      return std::make_unique<CmaEs>(z0, c);
    }
    SepCmaesOptions c;
    c.population = o.population;
    c.sigma0 = sigma;
    c.ipop_restarts = o.ipop_restarts;
    c.seed = strategy_seed;
    return std::make_unique<SepCmaEs>(z0, c);
  }
  if (o.trainer == "openai-es") {
    OpenAiEsOptions e;
    e.population = o.population;
    e.sigma = sigma;
    e.learning_rate = o.learning_rate;
    e.weight_decay = o.weight_decay;
    e.seed = strategy_seed;
    return std::make_unique<OpenAiEs>(z0, e);
  }
  NloptSearchOptions n;
  n.algorithm = nlopt_algorithm(o.trainer);
  n.box_half_width = resolved_box(o, num_params, d);
  n.initial_step = std::min(sigma, n.box_half_width);
  n.population = o.population;
  n.max_memory_mb = o.max_memory_mb;
  n.seed = strategy_seed;
  return std::make_unique<NloptSearch>(z0, n);
}

namespace {

// The options with the derived seeds filled in (init_seed, projection_seed).
SearchTrainerOptions resolve_seeds(SearchTrainerOptions o, std::uint64_t run_seed) {
  std::string error;
  if (!o.is_valid(&error)) throw std::invalid_argument("invalid SearchTrainerOptions: " + error);
  o.init_seed = search_init_seed(o, run_seed);
  if (o.space.projection_seed == 0) o.space.projection_seed = mix_seed(run_seed ^ 0x9E0EC7104ULL);
  return o;
}

}  // namespace

SearchRun::SearchRun(const SearchTrainerOptions& o, std::uint64_t run_seed)
    : options(resolve_seeds(o, run_seed)), seed(run_seed), policy(options.policy),
      theta0(init_params<float>(policy, options.init_seed)), space(policy, theta0, options.space) {
  strategy = make_search_strategy(options, space.initial_point(), policy.num_params(), run_seed);
}

PolicyVector deployed_params(const SearchSpace& space, const SearchStrategy& strategy) {
  return space.to_params(strategy.mean());
}

// ---- 3. One generation -------------------------------------------------------------

namespace {

// The K specs every candidate of the generation starting at episode count
// `first` meets: episodes first .. first + K - 1 of the run (common random numbers).
std::vector<EpisodeSpec> generation_specs(const SearchTrainerOptions& o, std::uint64_t seed, long first) {
  std::vector<EpisodeSpec> specs(static_cast<std::size_t>(o.eval_episodes));
  for (int e = 0; e < o.eval_episodes; ++e) {
    specs[e].run_seed = seed;
    specs[e].index = static_cast<int>(first + e);
    specs[e].opponent = curriculum_opponent(o.curriculum, first + e);
    specs[e].robot = RobotKind::bicycle;
  }
  return specs;
}

// Minus each candidate's mean return; a NaN return scores +inf (the worst).
Eigen::VectorXd fitness_of(const RolloutBatch& batch) {
  Eigen::VectorXd f(batch.candidates);
  for (int c = 0; c < batch.candidates; ++c) {
    const double r = batch.mean_return(c);
    f(c) = std::isnan(r) ? std::numeric_limits<double>::infinity() : -r;
  }
  return f;
}

// ---- 4. The log row ------------------------------------------------------------

// The generation's row (counters and wall time filled by the caller).
SearchLogRowCurve generation_row(const RolloutBatch& batch, const SearchLogRow& told) {
  SearchLogRowCurve row;
  assign_batch_means(row, batch_means(batch));
  row.best_return = -told.best_fitness;
  row.best_ever_return = -told.best_ever;
  row.sigma = told.sigma;
  row.grad_norm = told.grad_norm;
  return row;
}

// Seconds since t0.
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---- 5. The loop -----------------------------------------------------------------

// Why the next generation cannot start ("" when it can); sets `t`.
std::string stop_before_generation(const SearchRun& run, const SearchTrainerState& s, const SearchHooks& hooks,
                                   SearchTrainTermination& t) {
  const SearchTrainerOptions& o = run.options;
  if (hooks.stop_requested && hooks.stop_requested()) {
    t = SearchTrainTermination::stop_requested;
    return "stopped on request after generation " + std::to_string(s.generations);
  }
  if (run.strategy->stop()) {
    t = SearchTrainTermination::strategy_stopped;
    return run.strategy->name() + " stopped: " + run.strategy->stop_reason();
  }
  if (o.env_steps > 0 && s.env_steps >= o.env_steps) {
    t = SearchTrainTermination::budget_env_steps;
    return "reached the budget of " + std::to_string(o.env_steps) + " env steps (" + std::to_string(s.env_steps) + ")";
  }
  const long remaining = o.episodes - s.episodes;
  const long need = static_cast<long>(run.strategy->population()) * o.eval_episodes;
  if (remaining <= 0) {
    t = SearchTrainTermination::budget_episodes;
    return "trained for the budget of " + std::to_string(o.episodes) + " episodes";
  }
  if (need > remaining) {
    t = SearchTrainTermination::budget_cut;
    return "the next generation needs " + std::to_string(need) + " episodes but " + std::to_string(remaining) +
           " of the budget of " + std::to_string(o.episodes) + " remain; stopped at " + std::to_string(s.episodes);
  }
  return "";
}

}  // namespace

void restore_search_strategy(SearchRun& run, const SearchTrainerState& state) {
  if (run.strategy->generations() == state.generations) return;
  if (state.strategy_state.empty())
    throw std::invalid_argument("train_search: the state has " + std::to_string(state.generations) +
                                " generations but no strategy state");
  run.strategy->load_state(state.strategy_state);
  if (run.strategy->generations() != state.generations)
    throw std::invalid_argument("train_search: the strategy state holds " +
                                std::to_string(run.strategy->generations()) + " generations, the counters " +
                                std::to_string(state.generations));
}

SearchTrainSummary train_search(SearchRun& run, const EnvParams& env, int threads, SearchTrainerState& state,
                                const SearchHooks& hooks) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string error;
  if (!env.is_valid(&error)) throw std::invalid_argument("invalid EnvParams: " + error);
  restore_search_strategy(run, state);
  SearchTrainSummary summary;
  summary.trainer = run.strategy->name();
  summary.threads_given = threads;
  summary.threads_used = resolve_threads(threads);
  const double wall_at_start = state.wall_s;
  RolloutOptions rollout;
  rollout.actions = ActionMode::mean;  // fitness of the deployed (mean-action) policy
  rollout.threads = threads;
  Eigen::MatrixXf theta;
  for (;;) {
    summary.message = stop_before_generation(run, state, hooks, summary.termination);
    if (!summary.message.empty()) break;
    // 3. Ask, map z -> theta, roll out every candidate on the same specs, tell.
    const auto s0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd z = run.strategy->ask();
    theta.resize(run.policy.num_params(), z.cols());
    run.space.to_params(z, theta);
    summary.strategy_wall_s += seconds_since(s0);
    const long first = state.episodes;
    const RolloutBatch batch = run_rollouts(
        run.policy, theta, env, generation_specs(run.options, run.seed, first), rollout,
        hooks.on_episode ? std::function<void(int)>([&](int done) { hooks.on_episode(first + done); })
                         : std::function<void(int)>());
    summary.rollout_wall_s += batch.run.wall_s;
    summary.threads_used = batch.run.threads_used;
    const auto s1 = std::chrono::steady_clock::now();
    run.strategy->tell(fitness_of(batch));
    summary.strategy_wall_s += seconds_since(s1);
    // 4. Log and hand the state to the caller (checkpoints, progress).
    SearchLogRowCurve row = generation_row(batch, run.strategy->log().back());
    const long episodes = static_cast<long>(batch.results.size());
    state.generations += 1;
    state.episodes += episodes;
    state.env_steps += batch.env_steps;
    state.wall_s = wall_at_start + seconds_since(t0);
    row.generation = state.generations;
    row.episodes = state.episodes;
    row.env_steps = state.env_steps;
    row.wall_s = state.wall_s;
    state.log.push_back(row);
    summary.generations += 1;
    summary.episodes += episodes;
    summary.env_steps += batch.env_steps;
    summary.last_mean_return = row.mean_return;
    summary.last_success_rate = row.success_rate;
    if (hooks.on_generation) hooks.on_generation(state);
  }
  summary.best_ever_return = -run.strategy->best_fitness();
  summary.total_episodes = state.episodes;
  summary.wall_s = seconds_since(t0);
  return summary;
}

std::string_view to_string(SearchTrainTermination t) {
  switch (t) {
    case SearchTrainTermination::not_run: return "not_run";
    case SearchTrainTermination::budget_episodes: return "budget_episodes";
    case SearchTrainTermination::budget_cut: return "budget_cut";
    case SearchTrainTermination::budget_env_steps: return "budget_env_steps";
    case SearchTrainTermination::strategy_stopped: return "strategy_stopped";
    case SearchTrainTermination::stop_requested: return "stop_requested";
  }
  return "unknown";
}

std::string SearchTrainSummary::brief_report() const {
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "%s: %s after %ld generations (%ld episodes, %ld env steps this session; %ld episodes in all) "
                "in %.1f s on %d threads (rollouts %.1f s, strategy %.2f s); last generation: mean return %.3f, "
                "success %.0f%%; best candidate %.3f",
                trainer.c_str(), std::string(to_string(termination)).c_str(), generations, episodes, env_steps,
                total_episodes, wall_s, threads_used, rollout_wall_s, strategy_wall_s, last_mean_return,
                100.0 * last_success_rate, best_ever_return);
  std::string out = buf;
  if (termination == SearchTrainTermination::strategy_stopped || termination == SearchTrainTermination::budget_cut)
    out += " (" + message + ")";
  return out;
}

// ---- 6. The state file ----------------------------------------------------------

namespace {

constexpr char kStateMagic[8] = {'S', 'A', 'L', 'S', 'A', 'S', 'R', 'S'};
constexpr std::uint64_t kMaxLogRows = 1ull << 32;
constexpr std::uint64_t kMaxStrategyBytes = 1ull << 36;

// The doubles of a log row, in file order.
std::vector<double*> row_doubles(SearchLogRowCurve& r) {
  RewardTotals& t = r.mean_rewards;
  return {&r.wall_s, &r.mean_return, &r.success_rate, &r.best_return, &r.best_ever_return, &r.sigma,
          &r.grad_norm, &t.progress, &t.speed, &t.heading, &t.input, &t.input_change, &t.collision,
          &t.out_of_bounds, &t.finish, &t.timeout, &t.perceived_risk, &r.mean_steps,
          &r.mean_max_norm_risk, &r.mean_cei_risk};
}

// Writes a length-prefixed string.
void write_string(BinaryWriter& w, const std::string& s) {
  w.write_u64(s.size());
  w.write_bytes(s.data(), s.size());
}

// Reads a length-prefixed string of at most `limit` bytes.
std::string read_string(BinaryReader& r, const char* section, std::uint64_t limit) {
  const std::uint64_t size = r.read_u64(section);
  if (size > limit) r.fail_corrupt(std::string("implausible length of the ") + section);
  std::string s(size, '\0');
  r.read_bytes(s.data(), size, section);
  return s;
}

// Reads one opponent code of the log.
Opponent read_opponent(BinaryReader& r) {
  const std::uint32_t v = r.read_u32("log");
  if (v > static_cast<std::uint32_t>(Opponent::cei)) r.fail_corrupt("unknown stage code " + std::to_string(v));
  return static_cast<Opponent>(v);
}

}  // namespace

void save_search_state(const std::string& path, const SearchRun& run, const SearchTrainerState& state) {
  const std::string strategy = run.strategy->save_state();
  write_file_atomically(path, [&](std::ostream& out) {
    BinaryWriter w(out);
    w.write_bytes(kStateMagic, sizeof kStateMagic);
    w.write_u32(kSearchStateVersion);
    w.write_u64(run.seed);
    write_string(w, run.strategy->name());
    write_string(w, to_string(run.options.space));
    w.write_u64(static_cast<std::uint64_t>(run.space.dimension()));
    w.write_u64(static_cast<std::uint64_t>(run.policy.num_params()));
    w.write_u64(static_cast<std::uint64_t>(state.generations));
    w.write_u64(static_cast<std::uint64_t>(state.episodes));
    w.write_u64(static_cast<std::uint64_t>(state.env_steps));
    w.write_f64(state.wall_s);
    w.write_u64(state.log.size());
    for (SearchLogRowCurve row : state.log) {
      w.write_u64(static_cast<std::uint64_t>(row.generation));
      w.write_u64(static_cast<std::uint64_t>(row.episodes));
      w.write_u64(static_cast<std::uint64_t>(row.env_steps));
      w.write_u32(static_cast<std::uint32_t>(row.stage_first));
      w.write_u32(static_cast<std::uint32_t>(row.stage_last));
      for (double* v : row_doubles(row)) w.write_f64(*v);
    }
    write_string(w, strategy);
    w.write_checksum();
  });
}

SearchTrainerState load_search_state(const std::string& path, const SearchRun& run) {
  std::ifstream in = open_for_reading(path);
  BinaryReader r(in, path);
  char magic[8];
  r.read_bytes(magic, sizeof magic, "header");
  if (!std::equal(magic, magic + 8, kStateMagic))
    throw std::runtime_error("'" + path + "' is not a search training state (wrong magic)");
  const std::uint32_t version = r.read_u32("header");
  if (version != kSearchStateVersion)
    throw std::runtime_error("'" + path + "' has search-state version " + std::to_string(version) +
                             "; this build reads version " + std::to_string(kSearchStateVersion));
  const std::uint64_t seed = r.read_u64("header");
  if (seed != run.seed)
    throw std::runtime_error("'" + path + "' belongs to a run with seed " + std::to_string(seed) + ", not " +
                             std::to_string(run.seed) + "; resume with --seed " + std::to_string(seed));
  const std::string trainer = read_string(r, "header", 256);
  const std::string space = read_string(r, "header", 1 << 20);
  const std::uint64_t d = r.read_u64("header"), n = r.read_u64("header");
  if (trainer != run.strategy->name() || space != to_string(run.options.space) ||
      d != static_cast<std::uint64_t>(run.space.dimension()) ||
      n != static_cast<std::uint64_t>(run.policy.num_params()))
    throw std::runtime_error("'" + path + "' holds " + trainer + " in " + space + " (d = " + std::to_string(d) +
                             ", " + std::to_string(n) + " parameters), not " + run.strategy->name() + " in " +
                             to_string(run.options.space) + " (d = " + std::to_string(run.space.dimension()) +
                             ", " + std::to_string(run.policy.num_params()) + " parameters)");
  SearchTrainerState s;
  s.generations = static_cast<long>(r.read_u64("header"));
  s.episodes = static_cast<long>(r.read_u64("header"));
  s.env_steps = static_cast<long>(r.read_u64("header"));
  s.wall_s = r.read_f64("header");
  const std::uint64_t rows = r.read_u64("header");
  if (rows > kMaxLogRows || rows != static_cast<std::uint64_t>(s.generations))
    r.fail_corrupt("the log has " + std::to_string(rows) + " rows for " + std::to_string(s.generations) +
                   " generations");
  s.log.resize(rows);
  for (SearchLogRowCurve& row : s.log) {
    row.generation = static_cast<long>(r.read_u64("log"));
    row.episodes = static_cast<long>(r.read_u64("log"));
    row.env_steps = static_cast<long>(r.read_u64("log"));
    row.stage_first = read_opponent(r);
    row.stage_last = read_opponent(r);
    for (double* v : row_doubles(row)) *v = r.read_f64("log");
  }
  s.strategy_state = read_string(r, "strategy state", kMaxStrategyBytes);
  r.verify_checksum();
  r.expect_end();
  return s;
}

}  // namespace salsa
