// The ask/tell trainer loop for the gradient-free strategies (DESIGN "Ask/tell
// for search"): the strategy proposes a population in the search space, the
// space maps each candidate z to policy parameters theta, the rollout engine
// scores all candidates in one run_rollouts call, and the strategy is told
// fitness = minus the mean return of the MEAN-ACTION policy over K episodes.
// Every candidate of a generation meets the same K episode specs (common random
// numbers). Budgets are counted in episodes and environment steps, as for
// REINFORCE; a generation that does not fit in the remaining episode budget is
// not started. Each strategy joins the registry through search_trainer_entry
// (cmaes.hpp, sep_cmaes.hpp, openai_es.hpp, nlopt_search.hpp). docs/search.md
// ("The trainer loop").
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "salsa/nn/options.hpp"
#include "salsa/nn/policy.hpp"
#include "salsa/rl/episode_record.hpp"
#include "salsa/rl/robot_env.hpp"
#include "salsa/train/curriculum.hpp"
#include "salsa/train/obs_normaliser.hpp"
#include "salsa/train/periodic_eval.hpp"
#include "salsa/train/search_space.hpp"
#include "salsa/train/search_strategy.hpp"
#include "salsa/train/trainer.hpp"
#include "salsa/train/trainer_registry.hpp"

namespace salsa {

// Options every search trainer shares; a strategy's own options (CMA's IPOP
// restarts, OpenAI-ES's Adam step, NLopt's box) are its entry's options struct.
struct SearchTrainerOptions {
  PolicyOptions policy;          // [-] the network (MODEL 7: 13-[256,256,256]-2)
  CurriculumOptions curriculum;  // [-] opponent by the run's episode count (MODEL 7)
  SearchSpaceOptions space;      // [-] full, layers:..., subspace:d
  long episodes = 12000;   // [-] episode budget (MODEL 7's 12000); a generation that does not fit is not run
  long env_steps = 0;      // [-] environment-step budget, checked before each generation; 0: none
  double wall_s = 0.0;     // [s] training wall-time budget (summed over resumed sessions), checked before
                           // each generation; 0: none
  int eval_episodes = 10;  // [-] K: episodes per candidate (mean-action policy)
  int population =
      0;  // [-] candidates per generation; 0: the strategy's default (NLopt: its GN_* population)
  double sigma = 0.0;  // [-] initial step (CMA sigma0, OpenAI-ES sigma, NLopt initial_step) in z units, <=
                       // 1000; 0: auto = 0.02 per parameter (0.02 sqrt(n/d) in subspace:d)
  double max_memory_mb = 4096.0;  // [MB] refuse a strategy whose working memory exceeds this
  std::uint64_t init_seed =
      0;                  // [-] seed of theta0 = init_params; 0: derived from the run seed (as REINFORCE's)
  bool obs_norm = false;  // [-] --obs-norm on: the policy sees observations normalised by the running mean
                          // and std of the training steps (ARS V2; obs_normaliser.hpp)
  int eval_every = 0;     // [-] generations between periodic evaluations of the deployed point (and
                          // best-checkpoint selection; periodic_eval.hpp); 0: none
  int eval_size = 20;     // [-] mean-action CEI episodes of each periodic evaluation (REINFORCE's: own seed
                          // stream, not in the training budget)

  // Ceres-style validation: false and a message naming the field, value and rule.
  bool is_valid(std::string* error) const;
};

// The shared search options of a config (--space, --eval-episodes, ...); throws
// std::invalid_argument for an unreadable value.
SearchTrainerOptions search_trainer_options(const TrainerConfig& config);

// The resolved sigma (auto: 0.02 per parameter) for a space of dimension d over n parameters.
double resolved_sigma(const SearchTrainerOptions& options, Eigen::Index num_params, int d);
// The seed init_params gets: options.init_seed, or the one REINFORCE derives from the run seed.
std::uint64_t search_init_seed(const SearchTrainerOptions& options, std::uint64_t seed);

// Where a strategy starts: what its factory gets besides the config.
struct StrategyStart {
  Eigen::VectorXd z0;           // (d) the starting point in the space
  Eigen::Index num_params = 0;  // [-] n, parameters of the network
  double sigma = 0.0;           // [-] the resolved initial step (resolved_sigma)
  std::uint64_t seed = 0;       // [-] the strategy's seed, derived from the run seed
};

// A search strategy behind the trainer boundary: what its registry entry adds
// to the shared search loop. Only `population` and `make` are required.
struct SearchStrategyPlugin {
  // Candidates per generation at dimension d (options.population 0: the strategy's default).
  std::function<int(const TrainerConfig&, const SearchTrainerOptions&, int d)> population;
  // "" when the strategy's own options are valid; else the message naming Struct::field.
  std::function<std::string(const TrainerConfig&)> is_valid;
  // "" when it can run at dimension d (memory, evaluations before its first
  // step); else why not and what would work. The shared check (one generation
  // fits the budget) follows it.
  std::function<std::string(const TrainerConfig&, const SearchTrainerOptions&, int d)> feasibility;
  // The strategy at `start`; throws std::invalid_argument for invalid options.
  std::function<std::unique_ptr<SearchStrategy>(const TrainerConfig&, const SearchTrainerOptions&,
                                                const StrategyStart&)>
      make;
  // Adds its resolved options to config.json's run.search (beside the shared ones).
  std::function<void(const TrainerConfig&, const StrategyStart&, nlohmann::json&)> describe;
};

// The registry entry of a search trainer: the shared search options and loop,
// `own_options` and `plugin`. `variants` makes it a family (nlopt:ALGORITHM).
TrainerEntry search_trainer_entry(std::string name, std::string description,
                                  std::vector<TrainerOption> own_options, SearchStrategyPlugin plugin,
                                  std::vector<std::string> variants = {});

// "" when the plugin's strategy can run at dimension d as configured; else why
// not and which space would work ("cmaes needs 304 GB for d = 137732 (C and B:
// 16 d^2 bytes) ...; use --space subspace:500 or --trainer sep-cmaes").
std::string search_feasibility(const TrainerConfig& config, const SearchStrategyPlugin& plugin, int d);

// A search run behind the trainer boundary: the network, theta0, the space and
// the strategy. One step is one generation: ask, z -> theta, one run_rollouts
// call over every candidate on the same K specs, tell.
class SearchTrainer final : public Trainer {
 public:
  // Validates, resolves the seeds (init_seed, space.projection_seed) and builds
  // everything; throws std::invalid_argument (with search_feasibility's
  // message when the strategy cannot run).
  SearchTrainer(const TrainerConfig& config, SearchStrategyPlugin plugin);

  std::string name() const override { return strategy_->name(); }
  const CurveLayout& layout() const override { return layout_; }
  std::uint64_t seed() const override { return config_.seed; }
  TrainBudget budget() const override { return {options_.episodes, options_.env_steps, options_.wall_s}; }
  const Policy& policy() const override { return policy_; }
  // theta of the strategy's mean() (with --obs-norm: the statistics folded into the first layer).
  PolicyVector deployed_params() const override;
  long next_step_episodes(const TrainState& state, long remaining) const override;
  // A stopped strategy: trainer_stopped, or trainer_failed for solver_failure.
  std::string stop_reason(TrainTermination& t) const override;
  StepResult step(const EnvParams& env, int threads, const TrainState& state,
                  const std::function<void(int)>& on_episode) override;
  // Minus the best fitness so far (the best candidate's mean return).
  double best_return() const override { return -strategy_->best_fitness(); }
  // eval_every > 0: the deployed parameters of the best periodic evaluation so far (nullopt before the
  // first).
  std::optional<PolicyVector> best_params() const override;
  // The best periodic evaluation (step 0: none yet).
  const BestCheckpoint& best_checkpoint() const { return best_; }
  void describe(nlohmann::json& config) const override;
  // The space, d, n, the strategy's save_state() bytes, the observation statistics (--obs-norm) and
  // the best checkpoint (--eval-every).
  void write_state(std::ostream& out) const override;
  // Refuses another space, d or n; load_state()s the strategy and checks its generations.
  void read_state(std::istream& in, const std::string& source, const TrainState& state) override;

  // The shared options, seeds resolved.
  const SearchTrainerOptions& options() const { return options_; }
  // (num_params) init_params(policy, search_init_seed).
  const PolicyVector& theta0() const { return theta0_; }
  // The map z -> theta.
  const SearchSpace& space() const { return space_; }
  // The strategy.
  const SearchStrategy& strategy() const { return *strategy_; }
  // The strategy, for callers that drive ask/tell themselves (bench-search);
  // the trainer then no longer continues a TrainState.
  SearchStrategy& strategy() { return *strategy_; }
  // The observation statistics (identity unless options().obs_norm).
  const ObservationNormaliser& normaliser() const { return normaliser_; }

 private:
  TrainerConfig config_;                      // as given
  SearchStrategyPlugin plugin_;               // the strategy's part
  SearchTrainerOptions options_;              // shared options, seeds resolved
  Policy policy_;                             // the network
  PolicyVector theta0_;                       // (num_params) the starting parameters
  SearchSpace space_;                         // z -> theta
  StrategyStart start_;                       // where the strategy started
  std::unique_ptr<SearchStrategy> strategy_;  // the ask/tell strategy
  CurveLayout layout_;                // counter "generation"; best_return, best_ever_return, sigma, grad_norm
  ObservationNormaliser normaliser_;  // --obs-norm statistics, updated after each generation
  Eigen::MatrixXd z_;                 // (d x population) the generation's candidates, kept between steps
  Eigen::MatrixXf theta_;             // (n x population) their parameters, kept between steps
  BestCheckpoint best_;               // eval_every > 0: the best periodic evaluation

  // eval_every > 0: the eval columns of generation `generation` (an evaluation when due) and the best.
  void evaluate_periodically(const EnvParams& env, int threads, long generation, StepResult& out);
};

}  // namespace salsa
