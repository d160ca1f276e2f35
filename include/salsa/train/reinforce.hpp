// REINFORCE (Williams 1992) for the robot policy, as MODEL 7 trains it: batches
// of 20 sampled episodes on the rollout engine, discounted returns-to-go
// (gamma 0.99), a variance-reduction choice, the gradient of
// J = (1/B) sum_episodes sum_t A_t log pi(a_t | o_t) (+ entropy bonus) through
// nn's policy_gradient, optional gradient-norm clipping, and an AdamW ascent
// step (lr 1e-4; MODEL 7: 1e-3). The curriculum (1000 none, 1000 stationary, then CEI) picks
// each episode's opponent by its index. docs/training.md has the details.
//
// ReinforceTrainer is REINFORCE behind the trainer boundary (trainer.hpp): the
// loop, the log and train_state.bin are the shared ones; its own state bytes
// are the baseline, the policy record (checkpoint.hpp) and the AdamW record.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <limits>
#include <optional>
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
#include "salsa/train/periodic_eval.hpp"
#include "salsa/train/trainer.hpp"
#include "salsa/train/trainer_registry.hpp"

namespace salsa {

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

// How the learning rate changes over the run.
enum class LrSchedule {
  constant,  // adamw.lr at every update
  linear,    // adamw.lr * (1 - E / episodes) at the update that starts at episode E (SB3's linear schedule)
};

// "constant" / "linear".
std::string_view to_string(LrSchedule s);
// Parses to_string's names; throws std::invalid_argument listing the valid names.
LrSchedule parse_lr_schedule(std::string_view name);

// AdamW as REINFORCE uses it: lr 1e-4 (MODEL 7: 1e-3, docs/training.md), PyTorch's other defaults, ascent.
AdamWOptions reinforce_adamw_defaults();

// Every hyperparameter of a REINFORCE run (CleanRL's Args); defaults: MODEL 7.
struct ReinforceOptions {
  PolicyOptions policy;  // [-] the network (MODEL 7: 13-[256,256,256]-2)
  AdamWOptions adamw =
      reinforce_adamw_defaults();  // [-] optimiser (lr 1e-4; MODEL 7: 1e-3); maximize must be true
  CurriculumOptions curriculum;    // [-] opponent by episode index (MODEL 7)
  long episodes = 12000;           // [-] training budget in episodes (MODEL 7)
  long env_steps_budget =
      0;  // [-] also stop once this many environment steps are done (checked between batches); 0: none
  double wall_s_budget = 0.0;  // [s] also stop once the training wall time reaches this (checked between
                               // batches, summed over resumed sessions); 0: none
  int batch_episodes = 20;     // [-] episodes per update (MODEL 7); the last batch may be shorter
  double gamma = 0.99;         // [-] discount of the returns-to-go, in [0, 1] (MODEL 7)
  VarianceReduction variance_reduction = VarianceReduction::batch_normalisation;  // [-] see docs/training.md
  double normalisation_eps = 1e-8;  // [-] batch_normalisation: added to the std of G
  double baseline_decay = 0.9;      // [-] running_baseline: b <- decay b + (1 - decay) mean G, in [0, 1)
  double max_grad_norm = 0.0;       // [-] clip the gradient to this L2 norm; 0: no clipping
  double entropy_coef = 0.0;        // [-] weight of the per-step entropy bonus, >= 0
  std::uint64_t init_seed = 0;      // [-] seed of init_params; 0: derived from the run seed
  LrSchedule lr_schedule = LrSchedule::constant;  // [-] constant, or linear decay to 0 over `episodes`
  int eval_every = 0;  // [-] updates between periodic evaluations (and best-checkpoint selection); 0: none
  int eval_size = 20;  // [-] mean-action CEI episodes of each periodic evaluation (own seed stream, not in
                       // the training budget; MODEL 7's evaluation randomisation)
  BestTieBreak best_tie_break = BestTieBreak::highest_return;  // [-] among equally successful evaluations
  long gradient_chunk = 512;  // [-] batch columns per policy_gradient call: the unit the update's threads
                              // share and the order of its sums (the bytes depend on it, not on threads)

  // Ceres-style validation: false and a message naming field, value and rule.
  bool is_valid(std::string* error) const;
};

// REINFORCE as a Trainer: one step is one update (a batch of sampled
// episodes, then the checked AdamW step). Episode i of the run is EpisodeSpec
// {seed, i, curriculum_opponent(i)} on the env (training randomisation); the
// last batch is shortened to fit the episode budget. A NaN or inf anywhere in
// an update leaves the trainer at its last good update (StepResult::failure).
class ReinforceTrainer final : public Trainer {
 public:
  // Validates `options` (std::invalid_argument naming the field) and starts
  // from init_params(policy, reinforce_init_seed) and a fresh optimiser.
  ReinforceTrainer(const ReinforceOptions& options, std::uint64_t seed);
  ~ReinforceTrainer() override;

  std::string name() const override { return "reinforce"; }
  std::string label() const override { return "REINFORCE"; }
  const CurveLayout& layout() const override { return layout_; }
  std::uint64_t seed() const override { return seed_; }
  TrainBudget budget() const override {
    return {options_.episodes, options_.env_steps_budget, options_.wall_s_budget};
  }
  const Policy& policy() const override { return policy_; }
  PolicyVector deployed_params() const override { return params_; }
  long next_step_episodes(const TrainState& state, long remaining) const override;
  StepResult step(const EnvParams& env, int threads, const TrainState& state,
                  const std::function<void(int)>& on_episode) override;
  // Both budgets are "budget_reached" (the last batch is shortened, never cut).
  std::string termination_name(TrainTermination t) const override;
  void describe(nlohmann::json& config) const override;
  // The running baseline, the policy record (checkpoint.hpp) and the AdamW record (adamw.hpp).
  void write_state(std::ostream& out) const override;
  // Refuses another network or other AdamW options, naming both values.
  void read_state(std::istream& in, const std::string& source, const TrainState& state) override;

  // The options, with init_seed resolved.
  const ReinforceOptions& options() const { return options_; }
  // (num_params) the flat parameter vector.
  const PolicyVector& params() const { return params_; }
  // AdamW steps and moments.
  const AdamWState<float>& optimiser() const { return optimiser_.state(); }
  // running_baseline: b; NaN before the first batch.
  double baseline() const { return baseline_; }
  // eval_every > 0: the parameters of the best periodic evaluation so far (nullopt before the first).
  std::optional<PolicyVector> best_params() const override;
  // The update of the best evaluation (0: none yet), its success rate and mean return.
  long best_update() const { return best_.step; }
  double best_eval_success() const { return best_.success; }
  double best_eval_return() const { return best_.ret; }
  // The learning rate of the update that starts at episode `episodes_done` (the schedule).
  double learning_rate(long episodes_done) const;

 private:
  struct Buffers;                     // the update's buffers, reused from batch to batch
  ReinforceOptions options_;          // as given, init_seed resolved
  std::uint64_t seed_;                // [-] run seed
  Policy policy_;                     // the network
  CurveLayout layout_;                // counter "update"; grad_norm, objective, mean_std
  PolicyVector params_;               // (num_params) the parameters
  AdamW<float> optimiser_;            // AdamW and its state
  double baseline_ = kNotApplicable;  // [-] running_baseline: b; NaN before the first batch
  std::unique_ptr<Buffers> buffers_;  // see Buffers
  BestCheckpoint best_;  // eval_every > 0: the best evaluation (its update, success, return, params)

  // Runs the periodic evaluation of the current parameters; fills the eval columns and the best.
  void evaluate_periodically(const EnvParams& env, int threads, long update, StepResult& out);
};

// The periodic evaluation (periodic_eval_specs, periodic_eval_seed, periodic_eval_env and the
// best-checkpoint criterion) is the one every trainer shares: periodic_eval.hpp.

// The REINFORCE options of a config (--batch, --lr, --gamma, ...); throws
// std::invalid_argument for an unreadable value (not for an invalid one: is_valid).
ReinforceOptions reinforce_options(const TrainerConfig& config);

// The registry entry "reinforce".
TrainerEntry reinforce_trainer_entry();

// The seed init_params gets: options.init_seed, or one derived from the run seed.
std::uint64_t reinforce_init_seed(const ReinforceOptions& options, std::uint64_t seed);

// Discounted returns-to-go: G_t = r_t + gamma G_{t+1}, G_{T-1} = r_{T-1}.
Eigen::VectorXd returns_to_go(const Eigen::Ref<const Eigen::VectorXd>& rewards, double gamma);

}  // namespace salsa
