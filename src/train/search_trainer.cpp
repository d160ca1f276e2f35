// The search trainer, top to bottom: 0. options, 1. feasibility (refuse at
// start, say what would work), 2. the trainer (seeds, network, space,
// strategy), 3. one generation (ask, z -> theta, rollouts with common random
// numbers, tell), 4. config.json and the state bytes, 5. the registry entry.
#include "salsa/train/search_trainer.hpp"
#include "salsa/core/clock.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "salsa/core/binary_io.hpp"
#include "salsa/rl/parallel.hpp"
#include "salsa/rl/rollout.hpp"
#include "salsa/rl/seeding.hpp"
#include "salsa/train/reinforce.hpp"
#include "salsa/core/validate.hpp"
#include "strategy_codec.hpp"
#include "salsa/train/sep_cmaes.hpp"

namespace salsa {

// ---- 0. Options ----------------------------------------------------------------

bool SearchTrainerOptions::is_valid(std::string* error) const {
  if (!policy.is_valid(error) || !curriculum.is_valid(error) || !space.is_valid(error)) return false;
  if (policy.obs_size != kObservationSize || policy.action_size != 2)
    return detail::option_fails(error, "SearchTrainerOptions::policy", policy_shape(policy),
                                "a 13-observation, 2-action network (MODEL 6)");
  SALSA_OPTION_GE(SearchTrainerOptions, episodes, 1);
  SALSA_OPTION_GE(SearchTrainerOptions, env_steps, 0);
  SALSA_OPTION_GE(SearchTrainerOptions, eval_episodes, 1);
  SALSA_OPTION_GE(SearchTrainerOptions, population, 0);
  SALSA_OPTION_GE(SearchTrainerOptions, sigma, 0.0);
  if (!(sigma <= 1000.0))
    return detail::option_fails(error, "SearchTrainerOptions::sigma", sigma,
                                "<= 1000 (a step in parameter space; policy parameters are of order 1)");
  SALSA_OPTION_GT(SearchTrainerOptions, max_memory_mb, 0.0);
  SALSA_OPTION_GE(SearchTrainerOptions, wall_s, 0.0);
  SALSA_OPTION_GE(SearchTrainerOptions, eval_every, 0);
  SALSA_OPTION_GE(SearchTrainerOptions, eval_size, 1);
  return true;
}

SearchTrainerOptions search_trainer_options(const TrainerConfig& c) {
  SearchTrainerOptions o;
  o.policy = c.policy;
  o.curriculum = c.curriculum;
  o.episodes = c.episodes;
  o.env_steps = c.env_steps_budget;
  o.wall_s = c.wall_s_budget;
  if (c.has("space")) o.space = parse_search_space(c.text("space", ""));
  o.space.max_dense_mb = c.real("max-dense-mb", o.space.max_dense_mb);
  o.eval_episodes = static_cast<int>(c.integer("eval-episodes", o.eval_episodes));
  o.population = static_cast<int>(c.integer("population", o.population));
  o.sigma = c.real("sigma", o.sigma);
  o.max_memory_mb = c.real("max-memory-mb", o.max_memory_mb);
  const std::string obs_norm = c.text("obs-norm", "off");
  if (obs_norm != "off" && obs_norm != "on")
    throw std::invalid_argument("--obs-norm must be 'on' or 'off', not '" + obs_norm + "'");
  o.obs_norm = obs_norm == "on";
  o.eval_every = static_cast<int>(c.integer("eval-every", o.eval_every));
  o.eval_size = static_cast<int>(c.integer("eval-size", o.eval_size));
  o.init_seed = search_init_seed(o, c.seed);
  return o;
}

double resolved_sigma(const SearchTrainerOptions& o, Eigen::Index num_params, int d) {
  if (o.sigma > 0.0) return o.sigma;
  // 0.02 per parameter (Salimans et al. 2017); P's columns have norm ~1, so a
  // step sigma in z moves each parameter by sigma sqrt(d / n).
  if (o.space.kind == SearchSpaceKind::subspace)
    return 0.02 * std::sqrt(static_cast<double>(num_params) / static_cast<double>(d));
  return 0.02;
}

std::uint64_t search_init_seed(const SearchTrainerOptions& options, std::uint64_t seed) {
  ReinforceOptions r;
  r.init_seed = options.init_seed;
  return reinforce_init_seed(r, seed);
}

// ---- 1. Feasibility ----------------------------------------------------------------

std::string search_feasibility(const TrainerConfig& c, const SearchStrategyPlugin& plugin, int d) {
  const SearchTrainerOptions o = search_trainer_options(c);
  if (plugin.feasibility) {
    const std::string why = plugin.feasibility(c, o, d);
    if (!why.empty()) return why;
  }
  const int population = plugin.population(c, o, d);
  const long per_generation = static_cast<long>(population) * o.eval_episodes;
  if (per_generation > o.episodes)
    return c.trainer + " needs " + std::to_string(per_generation) + " episodes per generation (population " +
           std::to_string(population) + " x --eval-episodes " + std::to_string(o.eval_episodes) +
           ") but the budget is " + std::to_string(o.episodes) +
           " episodes; raise --episodes or lower --population / --eval-episodes";
  return "";
}

namespace {

// The dimension of the config's space over its network (P is not built).
int config_dimension(const SearchTrainerOptions& o) {
  if (o.space.kind == SearchSpaceKind::subspace) return o.space.subspace_dim;
  const Policy policy(o.policy);
  return SearchSpace(policy, PolicyVector::Zero(policy.num_params()), o.space).dimension();
}

// ---- 2. The trainer ------------------------------------------------------------------

// The shared options, validated, with the derived seeds filled in (init_seed, projection_seed).
SearchTrainerOptions resolved_options(const TrainerConfig& c, const SearchStrategyPlugin& plugin) {
  SearchTrainerOptions o = search_trainer_options(c);
  std::string error;
  if (!o.is_valid(&error)) throw std::invalid_argument("invalid SearchTrainerOptions: " + error);
  if (plugin.is_valid) {
    error = plugin.is_valid(c);
    if (!error.empty()) throw std::invalid_argument(error);
  }
  if (o.space.projection_seed == 0) o.space.projection_seed = mix_seed(c.seed ^ 0x9E0EC7104ULL);
  return o;
}

}  // namespace

SearchTrainer::SearchTrainer(const TrainerConfig& config, SearchStrategyPlugin plugin)
    : config_(config),
      plugin_(std::move(plugin)),
      options_(resolved_options(config_, plugin_)),
      policy_(options_.policy),
      theta0_(init_params<float>(policy_, options_.init_seed)),
      space_(policy_, theta0_, options_.space),
      normaliser_(policy_.obs_size()) {
  const int d = space_.dimension();
  const std::string why = search_feasibility(config_, plugin_, d);
  if (!why.empty()) throw std::invalid_argument(why);
  start_.z0 = space_.initial_point();
  start_.num_params = policy_.num_params();
  start_.sigma = resolved_sigma(options_, start_.num_params, d);
  start_.seed = mix_seed(config_.seed ^ 0x5EA4C457A7E6ULL);
  strategy_ = plugin_.make(config_, options_, start_);
  layout_.counter = "generation";
  layout_.extra_columns = {"best_return", "best_ever_return", "sigma", "grad_norm"};
  if (options_.eval_every > 0)
    layout_.extra_columns.insert(layout_.extra_columns.end(), periodic_eval_columns().begin(),
                                 periodic_eval_columns().end());
  layout_.steps_noun = "generations";
  layout_.last_step_noun = "generation";
  layout_.overhead_noun = "strategy";
  layout_.best_label = "best candidate";
}

PolicyVector SearchTrainer::deployed_params() const {
  PolicyVector theta = space_.to_params(strategy_->mean());
  if (options_.obs_norm && normaliser_.count() > 0.0) normaliser_.fold(policy_, theta);
  return theta;
}

std::optional<PolicyVector> SearchTrainer::best_params() const {
  if (best_.step == 0) return std::nullopt;
  return best_.params;
}

long SearchTrainer::next_step_episodes(const TrainState&, long) const {
  return static_cast<long>(strategy_->population()) * options_.eval_episodes;
}

std::string SearchTrainer::stop_reason(TrainTermination& t) const {
  if (!strategy_->stop()) return "";
  t = strategy_->termination() == SearchTermination::solver_failure ? TrainTermination::trainer_failed
                                                                    : TrainTermination::trainer_stopped;
  return strategy_->name() + " stopped: " + strategy_->stop_reason();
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

// Adds every step the batch's trajectories saw, in slot order (the same at any thread count).
void update_normaliser(ObservationNormaliser& normaliser, const RolloutBatch& batch) {
  std::vector<const Eigen::MatrixXf*> observations;
  std::vector<int> steps;
  for (const Trajectory& t : batch.trajectories) {
    observations.push_back(&t.observations);
    steps.push_back(t.steps);
  }
  normaliser.add_all(observations, steps);
}

}  // namespace

StepResult SearchTrainer::step(const EnvParams& env, int threads, const TrainState& state,
                               const std::function<void(int)>& on_episode) {
  if (strategy_->generations() != state.steps)
    throw std::invalid_argument("SearchTrainer::step: the strategy holds " +
                                std::to_string(strategy_->generations()) + " generations, the state " +
                                std::to_string(state.steps) + "; load the state with load_train_state");
  StepResult out;
  RolloutOptions rollout;
  rollout.actions = ActionMode::mean;  // fitness of the deployed (mean-action) policy
  rollout.threads = threads;
  rollout.keep_trajectories = options_.obs_norm;  // their observations update the statistics
  // Ask, map z -> theta (the statistics folded in), roll out every candidate on the same specs, tell.
  const auto s0 = std::chrono::steady_clock::now();
  strategy_->ask_into(z_);  // the buffers are reused: no 44 MB of fresh pages per generation
  if (theta_.rows() != policy_.num_params() || theta_.cols() != z_.cols())
    theta_.resize(policy_.num_params(), z_.cols());
  space_.to_params(z_, theta_);
  if (options_.obs_norm && normaliser_.count() > 0.0)
    for (Eigen::Index c = 0; c < theta_.cols(); ++c) normaliser_.fold(policy_, theta_.col(c));
  out.overhead_wall_s += seconds_since(s0);
  const RolloutBatch batch = run_rollouts(
      policy_, theta_, env, generation_specs(options_, config_.seed, state.episodes), rollout, on_episode);
  out.rollout_wall_s = batch.run.wall_s;
  out.threads_used = batch.run.threads_used;
  const auto s1 = std::chrono::steady_clock::now();
  const Eigen::VectorXd fitness = fitness_of(batch);
  if (!fitness.allFinite()) {  // a NaN return: refuse to tell it (the strategy keeps its last state)
    out.failure = "generation " + std::to_string(state.steps + 1) + ": " +
                  std::to_string((!fitness.array().isFinite()).count()) + " of " +
                  std::to_string(fitness.size()) +
                  " candidates returned a non-finite mean return: the parameters have grown too large "
                  "(lower --sigma or --lr)";
    return out;
  }
  strategy_->tell(fitness);
  if (options_.obs_norm) update_normaliser(normaliser_, batch);
  out.overhead_wall_s += seconds_since(s1);
  const SearchLogRow& told = strategy_->log().back();
  out.means = batch_means(batch);
  out.extra = {-told.best_fitness, -told.best_ever, told.sigma, told.grad_norm};
  out.episodes = static_cast<long>(batch.results.size());
  out.env_steps = batch.env_steps;
  evaluate_periodically(env, threads, state.steps + 1, out);  // not in the budget: episodes, env_steps above
  return out;
}

void SearchTrainer::evaluate_periodically(const EnvParams& env, int threads, long generation,
                                          StepResult& out) {
  if (options_.eval_every == 0) return;
  if (generation % options_.eval_every != 0) {
    const std::vector<double> none = periodic_eval_values(nullptr);
    out.extra.insert(out.extra.end(), none.begin(), none.end());
    return;
  }
  // The point the strategy deploys now (mean or theta; NLopt: its best), the statistics folded in.
  const PolicyVector theta = deployed_params();
  const PeriodicEval e = run_periodic_eval(policy_, theta, env, options_.eval_size, config_.seed, threads);
  const std::vector<double> values = periodic_eval_values(&e);
  out.extra.insert(out.extra.end(), values.begin(), values.end());
  out.overhead_wall_s += e.wall_s;
  best_.offer(generation, e.means, theta);
}

// ---- 4. config.json and the state bytes ---------------------------------------------

void SearchTrainer::describe(nlohmann::json& config) const {
  const SearchTrainerOptions& o = options_;
  const int d = space_.dimension();
  nlohmann::json j = {{"space", to_string(o.space)},
                      {"dimension", d},
                      {"eval_episodes", o.eval_episodes},
                      {"population", strategy_->population()},
                      {"sigma", start_.sigma},
                      {"init_seed", o.init_seed},
                      {"max_memory_mb", o.max_memory_mb},
                      {"curriculum",
                       {{"none_episodes", o.curriculum.none_episodes},
                        {"stationary_episodes", o.curriculum.stationary_episodes}}}};
  if (o.space.kind == SearchSpaceKind::subspace) j["projection_seed"] = o.space.projection_seed;
  if (o.obs_norm) j["obs_norm"] = "on";  // absent when off: config.json of earlier runs unchanged
  if (o.eval_every > 0)
    j["eval"] = periodic_eval_json(o.eval_every, "generations", o.eval_size, config_.seed);
  if (plugin_.describe) plugin_.describe(config_, start_, j);
  config["run"]["search"] = j;
  config["search_space"] = space_.describe();
}

void SearchTrainer::write_state(std::ostream& out) const {
  using namespace search_detail;
  put_string(out, to_string(options_.space));
  put<std::uint64_t>(out, static_cast<std::uint64_t>(space_.dimension()));
  put<std::uint64_t>(out, static_cast<std::uint64_t>(policy_.num_params()));
  put_string(out, strategy_->save_state());
  if (options_.obs_norm) normaliser_.write(out);  // absent when off: the layout of earlier runs unchanged
  if (options_.eval_every > 0) best_.write(out, policy_);  // likewise
}

void SearchTrainer::read_state(std::istream& in, const std::string& source, const TrainState& state) {
  using namespace search_detail;
  const std::string space = get_string(in, "space");
  const auto d = get<std::uint64_t>(in, "dimension"), n = get<std::uint64_t>(in, "parameters");
  if (space != to_string(options_.space) || d != static_cast<std::uint64_t>(space_.dimension()) ||
      n != static_cast<std::uint64_t>(policy_.num_params()))
    throw std::runtime_error("'" + source + "' holds " + name() + " in " + space +
                             " (d = " + std::to_string(d) + ", " + std::to_string(n) + " parameters), not " +
                             name() + " in " + to_string(options_.space) +
                             " (d = " + std::to_string(space_.dimension()) + ", " +
                             std::to_string(policy_.num_params()) + " parameters)");
  const std::string bytes = get_string(in, "strategy state");
  if (options_.obs_norm) normaliser_.read(in);
  BestCheckpoint best;
  if (options_.eval_every > 0) best.read(in, source, policy_.num_params());
  if (in.peek() != std::char_traits<char>::eof())
    throw std::runtime_error("'" + source + "' is corrupt: bytes after the search state");
  best_ = std::move(best);
  if (state.steps == 0 && bytes.empty()) return;
  strategy_->load_state(bytes);
  if (strategy_->generations() != state.steps)
    throw std::runtime_error("'" + source + "' is corrupt: the strategy state holds " +
                             std::to_string(strategy_->generations()) + " generations, the counters " +
                             std::to_string(state.steps));
}

// ---- 5. The registry entry ---------------------------------------------------------------

TrainerEntry search_trainer_entry(std::string name, std::string description,
                                  std::vector<TrainerOption> own_options, SearchStrategyPlugin plugin,
                                  std::vector<std::string> variants) {
  TrainerEntry e;
  e.name = std::move(name);
  e.variants = std::move(variants);
  e.family = "search";
  e.description = std::move(description);
  using K = OptionKind;
  e.options = {
      {"space", K::text, "full",
       "search space: full, layers:LIST (hidden-layer indices from 0, ranges A-B, 'head'; e.g. layers:head), "
       "subspace:D (theta = theta0 + P z, P random n x D)"},
      {"eval-episodes", K::integer, std::to_string(SearchTrainerOptions{}.eval_episodes),
       "episodes per candidate, mean-action policy, the same for every candidate of a generation"},
      {"population", K::integer, "0",
       "candidates per generation (0: the strategy's default; nlopt: its GN_* population)"},
      {"sigma", K::real, "0",
       "initial step in z units (0: auto, 0.02 per parameter; 0.02 sqrt(n/D) in subspace:D)"},
      {"max-memory-mb", K::real, "4096", "refuse a strategy whose working memory exceeds this"},
      {"max-dense-mb", K::real, "1024",
       "subspace:D: store P (4 n D bytes) up to this size, else regenerate it at every use (slow)"},
      {"obs-norm", K::text, "off",
       "on: normalise observations by the running mean and std of the training steps (ARS V2), frozen for "
       "evaluation, folded into policy.bin's first layer"},
      {"eval-every", K::integer, "0",
       "search: every K generations, evaluate the deployed point (mean/theta; nlopt: its best) as reinforce "
       "does (the same episodes; curve.csv's eval_* columns, policy_best.bin; 0: off)"},
      {"eval-size", K::integer, "20", "search: episodes of each --eval-every evaluation"}};
  for (TrainerOption& o : own_options) e.options.push_back(std::move(o));
  e.is_valid = [plugin](const TrainerConfig& c) -> std::string {
    try {
      std::string error;
      if (!search_trainer_options(c).is_valid(&error)) return error;
      return plugin.is_valid ? plugin.is_valid(c) : "";
    } catch (const std::invalid_argument& x) {
      return x.what();
    }
  };
  e.feasibility = [plugin](const TrainerConfig& c) {
    return search_feasibility(c, plugin, config_dimension(search_trainer_options(c)));
  };
  e.make = [plugin](const TrainerConfig& c) -> std::unique_ptr<Trainer> {
    return std::make_unique<SearchTrainer>(c, plugin);
  };
  return e;
}

}  // namespace salsa
