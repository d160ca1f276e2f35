// The ask/tell trainer loop for the gradient-free strategies (DESIGN "Ask/tell
// for search"): the strategy proposes a population in the search space, the
// space maps each candidate z to policy parameters theta, the rollout engine
// scores all candidates in one run_rollouts call, and the strategy is told
// fitness = minus the mean return of the MEAN-ACTION policy over K episodes.
// Every candidate of a generation meets the same K episode specs (common random
// numbers). Budgets are counted in episodes and environment steps, as for
// REINFORCE; a generation that does not fit in the remaining episode budget is
// not started. docs/search.md ("The trainer loop").
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "salsa/nn/options.hpp"
#include "salsa/nn/policy.hpp"
#include "salsa/rl/episode_record.hpp"
#include "salsa/rl/robot_env.hpp"
#include "salsa/train/curriculum.hpp"
#include "salsa/train/search_space.hpp"
#include "salsa/train/search_strategy.hpp"

namespace salsa {

inline constexpr std::uint32_t kSearchStateVersion = 1;  // [-] the search-state format this build writes and reads

// The trainer names of `--trainer` that run here: cmaes, sep-cmaes, openai-es, nlopt:ALGORITHM.
const std::vector<std::string>& search_trainer_names();

// Every option of a search run.
struct SearchTrainerOptions {
  std::string trainer = "sep-cmaes";  // [-] one of search_trainer_names()
  PolicyOptions policy;               // [-] the network (MODEL 7: 13-[256,256,256]-2)
  CurriculumOptions curriculum;       // [-] opponent by the run's episode count (MODEL 7)
  SearchSpaceOptions space;           // [-] full, layers:..., subspace:d
  long episodes = 12000;              // [-] episode budget (MODEL 7's 12000); a generation that does not fit is not run
  long env_steps = 0;                 // [-] environment-step budget, checked before each generation; 0: none
  int eval_episodes = 10;             // [-] K: episodes per candidate (mean-action policy)
  int population = 0;                 // [-] candidates per generation; 0: the strategy's default (NLopt: its GN_* population)
  double sigma = 0.0;                 // [-] initial step (CMA sigma0, OpenAI-ES sigma, NLopt initial_step) in z units; 0: auto = 0.02 per parameter (0.02 sqrt(n/d) in subspace:d)
  double box_half_width = 0.0;        // [-] NLopt: bounds z0 -/+ this; 0: auto = 10 sigma
  int ipop_restarts = 0;              // [-] cmaes, sep-cmaes: IPOP restarts after a convergence stop
  double learning_rate = 0.01;        // [-] openai-es: Adam step size (starter code)
  double weight_decay = 0.005;        // [-] openai-es: L2 coefficient (starter code)
  double max_memory_mb = 4096.0;      // [MB] refuse a strategy whose working memory exceeds this
  std::uint64_t init_seed = 0;        // [-] seed of theta0 = init_params; 0: derived from the run seed (as REINFORCE's)

  // Ceres-style validation: false and a message naming the field, value and rule.
  bool is_valid(std::string* error) const;
};

// The resolved sigma (auto: 0.02 per parameter) for a space of dimension d over n parameters.
double resolved_sigma(const SearchTrainerOptions& options, Eigen::Index num_params, int d);
// The resolved NLopt box half-width (auto: 10 sigma).
double resolved_box(const SearchTrainerOptions& options, Eigen::Index num_params, int d);
// The seed init_params gets: options.init_seed, or the one REINFORCE derives from the run seed.
std::uint64_t search_init_seed(const SearchTrainerOptions& options, std::uint64_t seed);

// "" when `trainer` can run in a space of dimension d under the budget; else why
// not and which space would work ("cmaes needs 303 GB for d = 137732 (C and B:
// 16 d^2 bytes) ...; use --space subspace:500 or --trainer sep-cmaes").
std::string search_feasibility(const SearchTrainerOptions& options, int d);

// Makes the strategy for `options` starting at z0 (sigma, population, seeds
// resolved); throws std::invalid_argument when it cannot run (search_feasibility).
std::unique_ptr<SearchStrategy> make_search_strategy(const SearchTrainerOptions& options,
                                                     const Eigen::VectorXd& z0, Eigen::Index num_params,
                                                     std::uint64_t seed);

// One row of curve.csv: one generation.
struct SearchLogRowCurve {
  long generation = 0;               // [-] generations done, this one included (1-based)
  long episodes = 0;                 // [-] episodes done, this generation included
  long env_steps = 0;                // [-] environment steps done, this generation included
  double wall_s = 0.0;               // [s] training wall time so far (summed over resumed sessions)
  double mean_return = 0.0;          // [-] mean return over the generation's population x K episodes
  double success_rate = 0.0;         // [-] fraction of those episodes whose robot finished safely
  double best_return = 0.0;          // [-] best candidate's mean return in this generation
  double best_ever_return = 0.0;     // [-] best candidate's mean return so far (minus best_ever fitness)
  double sigma = kNotApplicable;     // [-] step size that sampled this generation; NaN: NLopt
  double grad_norm = kNotApplicable; // [-] openai-es gradient norm; NaN otherwise
  Opponent stage_first = Opponent::none;  // [-] opponent of the generation's first spec
  Opponent stage_last = Opponent::none;   // [-] opponent of its last spec
  RewardTotals mean_rewards;         // [-] per-term totals averaged over the generation's episodes
  double mean_steps = 0.0;           // [-] mean episode length in steps
  double mean_max_norm_risk = kNotApplicable;  // [-] mean CEI max risk / theta; NaN: no CEI episode
  double mean_cei_risk = kNotApplicable;       // [-] mean per-step CEI risk_before; NaN: no CEI episode
};

// Everything that changes during a search run.
struct SearchTrainerState {
  long generations = 0;              // [-] generations done
  long episodes = 0;                 // [-] episodes done (population x K per generation)
  long env_steps = 0;                // [-] environment steps done
  double wall_s = 0.0;               // [s] training wall time so far
  std::string strategy_state;        // the strategy's save_state() bytes ("" before the first generation)
  std::vector<SearchLogRowCurve> log;  // one row per generation
};

// Why train_search returned.
enum class SearchTrainTermination {
  not_run,              // train_search was not called
  budget_episodes,      // the episode budget is used up exactly
  budget_cut,           // the next generation (population x K episodes) does not fit in the remaining episode budget
  budget_env_steps,     // the env-step budget is reached (checked between generations)
  strategy_stopped,     // the strategy stopped itself (convergence, NLopt's end); see the message
  stop_requested,       // hooks.stop_requested() returned true between generations (SIGINT)
};

// "not_run", "budget_episodes", ...
std::string_view to_string(SearchTrainTermination t);

// What one call of train_search did.
struct SearchTrainSummary {
  SearchTrainTermination termination = SearchTrainTermination::not_run;
  std::string message = "train_search was not called";
  std::string trainer;          // [-] the strategy's name
  long generations = 0;         // [-] generations done in this call
  long episodes = 0;            // [-] episodes done in this call
  long env_steps = 0;           // [-] environment steps done in this call
  long total_episodes = 0;      // [-] episodes done by the run
  double wall_s = 0.0;          // [s] wall time of this call
  double rollout_wall_s = 0.0;  // [s] of which running episodes
  double strategy_wall_s = 0.0; // [s] of which ask, tell and z -> theta (the strategy's overhead)
  int threads_given = -1;       // [-] requested threads; 0: all cores
  int threads_used = -1;        // [-] threads the rollouts ran on
  double last_mean_return = kNotApplicable;  // [-] mean return of the last generation's episodes
  double last_success_rate = kNotApplicable; // [-] its success rate
  double best_ever_return = kNotApplicable;  // [-] best candidate's mean return so far

  // One line for stdout.
  std::string brief_report() const;
};

// Callbacks of a run; all optional, called on the calling thread except on_episode.
struct SearchHooks {
  std::function<void(long episodes_done)> on_episode;                  // after each episode (run total)
  std::function<void(const SearchTrainerState& state)> on_generation;  // after each generation
  std::function<bool()> stop_requested;                                // polled before each generation
};

// The policy parameters to deploy: theta of the strategy's mean() (policy.bin).
PolicyVector deployed_params(const SearchSpace& space, const SearchStrategy& strategy);

// A search run: the network, theta0, the space and the strategy, made from options.
struct SearchRun {
  // Validates, resolves the seeds and builds everything; throws std::invalid_argument
  // (with search_feasibility's message when the strategy cannot run).
  SearchRun(const SearchTrainerOptions& options, std::uint64_t seed);
  SearchTrainerOptions options;              // as given, with init_seed and space.projection_seed resolved
  std::uint64_t seed;
  Policy policy;
  PolicyVector theta0;                       // (num_params) init_params(policy, search_init_seed)
  SearchSpace space;
  std::unique_ptr<SearchStrategy> strategy;  // restored from the state by train_search
};

// Puts run.strategy into the state's generation (load_state of a loaded state's
// strategy bytes; nothing when it is there already). Throws std::invalid_argument
// when the bytes are missing or do not match the counters, std::runtime_error
// when the strategy refuses them (other options, NLopt's replay diverged).
void restore_search_strategy(SearchRun& run, const SearchTrainerState& state);

// Trains from `state` (fresh or loaded) until a budget, the strategy's stop or a
// stop request. Generation g with E episodes done runs specs E .. E+K-1 (opponent
// curriculum_opponent(E + e), the same for every candidate) and counts P K
// episodes. Throws std::invalid_argument before any episode for invalid
// options, env or an infeasible strategy.
SearchTrainSummary train_search(SearchRun& run, const EnvParams& env, int threads, SearchTrainerState& state,
                                const SearchHooks& hooks = {});

// Saves `state` (through path.tmp, then rename).
void save_search_state(const std::string& path, const SearchRun& run, const SearchTrainerState& state);
// Loads a state file; throws std::runtime_error when it is truncated, corrupt, of
// another version, seed, trainer or dimension.
SearchTrainerState load_search_state(const std::string& path, const SearchRun& run);

}  // namespace salsa
