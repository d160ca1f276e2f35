// REINFORCE (Williams 1992) for the robot policy, as MODEL 7 trains it: batches
// of 20 sampled episodes on the rollout engine, discounted returns-to-go
// (gamma 0.99), a variance-reduction choice, the gradient of
// J = (1/B) sum_episodes sum_t A_t log pi(a_t | o_t) (+ entropy bonus) through
// nn's policy_gradient, optional gradient-norm clipping, and an AdamW ascent
// step (lr 3e-4; MODEL 7: 1e-3). The curriculum (1000 none, 1000 stationary, then CEI) picks
// each episode's opponent by its index. docs/training.md has the details.
//
// Files (save_reinforce_state): one record holding everything a run needs to
// continue bit for bit: counters, baseline, wall time, the per-update log, the
// policy record (checkpoint.hpp) and the AdamW record (adamw.hpp).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "salsa/nn/adamw.hpp"
#include "salsa/nn/options.hpp"
#include "salsa/nn/policy.hpp"
#include "salsa/rl/episode_record.hpp"
#include "salsa/rl/robot_env.hpp"
#include "salsa/train/curriculum.hpp"

namespace salsa {

inline constexpr std::uint32_t kReinforceStateVersion = 1;  // [-] the training-state format this build writes and reads

// How the returns-to-go G_t become the weights A_t of log pi.
enum class VarianceReduction {
  batch_normalisation,  // A_t = (G_t - mean G) / (std G + normalisation_eps) over every step of the batch
  running_baseline,     // A_t = G_t - b, b an exponential average of earlier batches' mean G_t
};

// "batch_normalisation" / "running_baseline".
std::string_view to_string(VarianceReduction v);
// Parses to_string's names (and the short "normalise", "baseline"); throws
// std::invalid_argument listing the valid names.
VarianceReduction parse_variance_reduction(std::string_view name);

// AdamW as REINFORCE uses it: lr 3e-4 (MODEL 7: 1e-3, docs/training.md), PyTorch's other defaults, ascent.
AdamWOptions reinforce_adamw_defaults();

// Every hyperparameter of a REINFORCE run (CleanRL's Args); defaults: MODEL 7.
struct ReinforceOptions {
  PolicyOptions policy;                       // [-] the network (MODEL 7: 13-[256,256,256]-2)
  AdamWOptions adamw = reinforce_adamw_defaults();  // [-] optimiser (lr 3e-4; MODEL 7: 1e-3); maximize must be true
  CurriculumOptions curriculum;               // [-] opponent by episode index (MODEL 7)
  long episodes = 12000;                      // [-] training budget in episodes (MODEL 7)
  long env_steps_budget = 0;                  // [-] also stop once this many environment steps are done (checked between batches); 0: none
  int batch_episodes = 20;                    // [-] episodes per update (MODEL 7); the last batch may be shorter
  double gamma = 0.99;                        // [-] discount of the returns-to-go, in [0, 1] (MODEL 7)
  VarianceReduction variance_reduction = VarianceReduction::batch_normalisation;  // [-] see docs/training.md
  double normalisation_eps = 1e-8;            // [-] batch_normalisation: added to the std of G
  double baseline_decay = 0.9;                // [-] running_baseline: b <- decay b + (1 - decay) mean G, in [0, 1)
  double max_grad_norm = 0.0;                 // [-] clip the gradient to this L2 norm; 0: no clipping
  double entropy_coef = 0.0;                  // [-] weight of the per-step entropy bonus, >= 0
  std::uint64_t init_seed = 0;                // [-] seed of init_params; 0: derived from the run seed

  // Ceres-style validation: false and a message naming field, value and rule.
  bool is_valid(std::string* error) const;
};

// One row of the log (curve.csv): one update.
struct ReinforceLogRow {
  long update = 0;                   // [-] updates done, this one included (1-based)
  long episodes = 0;                 // [-] episodes done, this batch included
  long env_steps = 0;                // [-] environment steps done, this batch included
  double wall_s = 0.0;               // [s] training wall time so far (summed over resumed sessions)
  double mean_return = 0.0;          // [-] mean undiscounted return of the batch
  double success_rate = 0.0;         // [-] fraction of the batch whose robot finished safely
  Opponent stage_first = Opponent::none;  // [-] opponent of the batch's first episode
  Opponent stage_last = Opponent::none;   // [-] opponent of its last (differs only across a stage boundary)
  RewardTotals mean_rewards;         // [-] per-term totals, averaged over the batch
  double mean_steps = 0.0;           // [-] mean episode length in steps
  double mean_max_norm_risk = kNotApplicable;  // [-] mean of the CEI agent's max risk / theta; NaN: no CEI episode
  double mean_cei_risk = kNotApplicable;       // [-] mean per-step CEI risk_before; NaN: no CEI episode
  double grad_norm = 0.0;            // [-] L2 norm of the gradient before clipping
  double objective = 0.0;            // [-] J of the update (the surrogate, not a return)
  double mean_std = 0.0;             // [-] mean policy std over the batch's steps and actions
};

// Everything that changes during training; saving it and training on gives the
// same parameters as never stopping.
struct ReinforceState {
  PolicyVector params;               // (num_params) the flat parameter vector
  AdamWState<float> optimiser;       // AdamW steps and moments
  long updates = 0;                  // [-] updates done
  long episodes = 0;                 // [-] episodes done; the next episode has this index
  long env_steps = 0;                // [-] environment steps done
  double baseline = kNotApplicable;  // [-] running_baseline: b; NaN before the first batch
  double wall_s = 0.0;               // [s] training wall time so far
  std::vector<ReinforceLogRow> log;  // one row per update
};

// Why train_reinforce returned.
enum class ReinforceTermination {
  not_run,         // train_reinforce was not called (the summary's initial value)
  budget_reached,  // options.episodes episodes (or options.env_steps_budget env steps) done
  stop_requested,  // hooks.stop_requested() returned true between updates (SIGINT)
  non_finite,      // a NaN or inf in a return, the objective, the gradient or the parameters
};

// "not_run", "budget_reached", "stop_requested", "non_finite".
std::string_view to_string(ReinforceTermination t);

// What one call of train_reinforce did (Ceres' Solver::Summary).
struct ReinforceSummary {
  ReinforceTermination termination = ReinforceTermination::not_run;
  std::string message = "train_reinforce was not called";  // why it stopped; names the update for non_finite
  long updates = 0;            // [-] updates done in this call
  long episodes = 0;           // [-] episodes done in this call
  long env_steps = 0;          // [-] environment steps done in this call
  long total_episodes = 0;     // [-] episodes done by the run, earlier sessions included
  double wall_s = 0.0;         // [s] wall time of this call
  double rollout_wall_s = 0.0; // [s] of which running episodes
  double update_wall_s = 0.0;  // [s] of which returns, gradient and AdamW steps
  int threads_given = -1;      // [-] requested threads; 0: all cores
  int threads_used = -1;       // [-] threads the rollouts ran on
  double last_mean_return = kNotApplicable;   // [-] mean return of the last batch
  double last_success_rate = kNotApplicable;  // [-] success rate of the last batch

  // One line for stdout.
  std::string brief_report() const;
};

// Callbacks of a run; all optional, all called on the calling thread except
// on_episode (under the rollout loop's lock).
struct ReinforceHooks {
  std::function<void(long episodes_done)> on_episode;            // after each episode (run total)
  std::function<void(const ReinforceState& state)> on_update;   // after each good update; state.log.back() is its row
  std::function<bool()> stop_requested;                          // polled before each batch
};

// A fresh state: init_params(policy, seed) and an empty optimiser.
ReinforceState initial_reinforce_state(const ReinforceOptions& options, std::uint64_t seed);

// The seed init_params gets: options.init_seed, or one derived from the run seed.
std::uint64_t reinforce_init_seed(const ReinforceOptions& options, std::uint64_t seed);

// Trains from `state` (fresh or loaded) until the budget, a stop request or a
// non-finite value, updating `state` after every good update only: on
// non_finite it holds the last good update. Episode i of the run is EpisodeSpec
// {seed, i, curriculum_opponent(i)} on `env` (training randomisation).
// Throws std::invalid_argument before any episode for invalid options or env,
// or a state of the wrong size.
ReinforceSummary train_reinforce(const ReinforceOptions& options, const EnvParams& env,
                                 std::uint64_t seed, int threads, ReinforceState& state,
                                 const ReinforceHooks& hooks = {});

// Discounted returns-to-go: G_t = r_t + gamma G_{t+1}, G_{T-1} = r_{T-1}.
Eigen::VectorXd returns_to_go(const Eigen::Ref<const Eigen::VectorXd>& rewards, double gamma);

// Saves `state` of a run with `seed` (through path.tmp, then rename).
void save_reinforce_state(const std::string& path, const ReinforceOptions& options,
                          std::uint64_t seed, const ReinforceState& state);

// Loads a state file; throws std::runtime_error when it is truncated or corrupt,
// of another version, seed, network shape or AdamW options (naming both values).
ReinforceState load_reinforce_state(const std::string& path, const ReinforceOptions& options,
                                    std::uint64_t seed);

}  // namespace salsa
