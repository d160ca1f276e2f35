// The one trainer boundary: REINFORCE and every search trainer are a Trainer,
// made by a registry entry (trainer_registry.hpp) and driven by the one loop
// here. A step is one update (REINFORCE) or one generation (search): it runs
// its episodes on the rollout engine and changes the trainer's parameters.
//
// What every trainer shares lives here: the curve row (one row of curve.csv:
// the BatchMeans of the step's episodes plus the trainer's own columns), the
// run's counters and log (TrainState), the loop with its budgets, hooks and
// summary, and train_state.bin (one header and log codec, then the trainer's
// own bytes from Trainer::write_state). docs/training.md, docs/search.md.
#pragma once

#include <cstdint>
#include <functional>
#include <istream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "salsa/nn/policy.hpp"
#include "salsa/rl/robot_env.hpp"
#include "salsa/rl/rollout.hpp"

namespace salsa {

// [-] train_state.bin format this build writes and reads. 1: the per-family files before the
// trainer boundary; 2: three periodic-evaluation columns per log row; 3: four (eval_threshold_reached_rate).
inline constexpr std::uint32_t kTrainStateVersion = 3;

// How a trainer's curve.csv names its step counter and its own columns, and
// how its summary line names things.
struct CurveLayout {
  std::string counter = "update";          // [-] column of the step counter ("update", "generation")
  std::vector<std::string> extra_columns;  // [-] the trainer's own columns, after the shared ones
  std::string steps_noun = "updates";      // [-] a step in the plural ("updates", "generations")
  std::string last_step_noun = "batch";    // [-] "last batch: mean return ..." ("batch", "generation")
  std::string overhead_noun = "updates";   // [-] the wall time beside the rollouts ("updates", "strategy")
  std::string best_label;  // [-] summary label of Trainer::best_return ("best candidate"); "": none
};

// One row of curve.csv: one step.
struct CurveRow {
  long step = 0;              // [-] steps done, this one included (1-based)
  long episodes = 0;          // [-] episodes done, this step included
  long env_steps = 0;         // [-] environment steps done, this step included
  double wall_s = 0.0;        // [s] training wall time so far (summed over resumed sessions)
  BatchMeans means;           // [-] the means over the step's episodes (rl/rollout.hpp)
  std::vector<double> extra;  // [-] one value per CurveLayout::extra_columns; NaN or inf: an empty field
};

// The counters and the log of a run. With the trainer's own state
// (Trainer::write_state) it is everything --resume needs.
struct TrainState {
  long steps = 0;             // [-] steps done
  long episodes = 0;          // [-] episodes done; the next episode has this index
  long env_steps = 0;         // [-] environment steps done
  double wall_s = 0.0;        // [s] training wall time so far
  std::vector<CurveRow> log;  // one row per step
};

// The budget of a run (the trainer's options hold and validate it).
struct TrainBudget {
  long episodes = 12000;  // [-] episode budget (MODEL 7); a step that does not fit is not started
  long env_steps =
      0;  // [-] also stop once this many environment steps are done (checked between steps); 0: none
  double wall_s = 0.0;  // [s] also stop once the training wall time (summed over resumed sessions, as
                        // TrainState::wall_s) reaches this (checked between steps); 0: none.
                        // Machine-dependent: a run with it is not byte-reproducible
};

// Why train() returned.
enum class TrainTermination {
  not_run,           // train() was not called (the summary's initial value)
  budget_episodes,   // the episode budget is used up
  budget_cut,        // the next step does not fit in the remaining episode budget
  budget_env_steps,  // the env-step budget is reached (checked between steps)
  budget_wall_s,     // the wall-time budget is reached (checked between steps)
  trainer_stopped,   // the trainer stopped itself (a converged strategy, NLopt's end); see the message
  trainer_failed,    // the trainer failed (an NLopt failure); the state holds its last good step
  stop_requested,    // hooks.stop_requested() returned true between steps (SIGINT)
  non_finite,        // a NaN or inf in a step; the step was not applied, the state holds the last good one
};

// "not_run", "budget_episodes", ... (the enumerator's name).
std::string_view to_string(TrainTermination t);

// What one call of train() did (Ceres' Solver::Summary).
struct TrainSummary {
  TrainTermination termination = TrainTermination::not_run;
  std::string message = "train was not called";  // why it stopped
  std::string label;                             // [-] the trainer's summary name ("REINFORCE", "sep-cmaes")
  std::string termination_name;  // [-] the termination as the trainer names it (Trainer::termination_name)
  CurveLayout layout;            // [-] the trainer's nouns
  long steps = 0;                // [-] steps done in this call
  long episodes = 0;             // [-] episodes done in this call
  long env_steps = 0;            // [-] environment steps done in this call
  long total_episodes = 0;       // [-] episodes done by the run, earlier sessions included
  double wall_s = 0.0;           // [s] wall time of this call
  double rollout_wall_s = 0.0;   // [s] of which running episodes
  double overhead_wall_s = 0.0;  // [s] of which the trainer's own work (updates; ask, tell and z -> theta)
  int threads_given = -1;        // [-] requested threads; 0: all cores
  int threads_used = -1;         // [-] threads the rollouts ran on
  double last_mean_return = kNotApplicable;   // [-] mean return of the last step's episodes
  double last_success_rate = kNotApplicable;  // [-] its success rate
  double best_return = kNotApplicable;        // [-] Trainer::best_return at the end; NaN: none

  // One line for stdout.
  std::string brief_report() const;
};

// Callbacks of a run; all optional, all called on the calling thread except
// on_episode (under the rollout loop's lock).
struct TrainHooks {
  std::function<void(long episodes_done)> on_episode;  // after each episode (run total)
  std::function<void(const TrainState& state)>
      on_step;                           // after each applied step; state.log.back() is its row
  std::function<bool()> stop_requested;  // polled before each step
};

// What one step did, before the loop counts it.
struct StepResult {
  std::string failure;           // "" when the step was applied; else why not (the trainer is unchanged)
  BatchMeans means;              // [-] the means over the step's episodes
  std::vector<double> extra;     // [-] the trainer's own columns (CurveLayout::extra_columns)
  long episodes = 0;             // [-] episodes run
  long env_steps = 0;            // [-] environment steps run
  double rollout_wall_s = 0.0;   // [s] wall time of the rollouts
  double overhead_wall_s = 0.0;  // [s] wall time of the rest
  int threads_used = -1;         // [-] threads the rollouts ran on
};

// A trainer: a policy, the parameters it trains and whatever state that takes.
// It runs episodes only through the rollout engine, one step at a time; the
// loop (train), the log, the budgets and the files are not its business.
class Trainer {
 public:
  virtual ~Trainer() = default;

  // The registry name ("reinforce", "sep-cmaes", "nlopt:LN_SBPLX").
  virtual std::string name() const = 0;
  // The summary line's name (default: name()).
  virtual std::string label() const { return name(); }
  // The curve.csv columns of its own and the summary's nouns.
  virtual const CurveLayout& layout() const = 0;
  // The run seed it was made with.
  virtual std::uint64_t seed() const = 0;
  // The run's budget.
  virtual TrainBudget budget() const = 0;
  // The network.
  virtual const Policy& policy() const = 0;
  // The parameters to deploy (policy.bin).
  virtual PolicyVector deployed_params() const = 0;

  // Episodes the next step runs (at most `remaining`, or more: then the loop
  // stops with budget_cut).
  virtual long next_step_episodes(const TrainState& state, long remaining) const = 0;
  // Why the next step cannot start for a reason of the trainer's own ("" when
  // it can); sets `t` (trainer_stopped or trainer_failed). Default: "".
  virtual std::string stop_reason(TrainTermination& t) const;
  // Runs the step that starts at episode state.episodes: its episodes (calling
  // on_episode(done in this step)) and its change of the parameters.
  virtual StepResult step(const EnvParams& env, int threads, const TrainState& state,
                          const std::function<void(int)>& on_episode) = 0;
  // The best return the trainer has seen (search: the best candidate's mean); NaN: none.
  virtual double best_return() const;
  // The parameters of a selected best checkpoint (policy_best.bin), when the
  // trainer selects one (REINFORCE with --eval-every); default: nullopt.
  virtual std::optional<PolicyVector> best_params() const;
  // The summary's name of a termination (default: to_string(t)).
  virtual std::string termination_name(TrainTermination t) const;

  // config.json: adds the trainer's resolved options, under config["run"]
  // (which --resume compares) and beside it.
  virtual void describe(nlohmann::json& config) const = 0;
  // The trainer's own part of train_state.bin: everything beyond TrainState
  // that continuing bit for bit needs.
  virtual void write_state(std::ostream& out) const = 0;
  // Reads what write_state wrote into a trainer made with the same options;
  // `state` holds the counters loaded with it. Throws std::runtime_error naming
  // `source` when the bytes are truncated or belong to other options.
  virtual void read_state(std::istream& in, const std::string& source, const TrainState& state) = 0;
};

// Trains from `state` (fresh or loaded) until a budget, the trainer's own stop,
// a stop request or a non-finite step, updating `state` after every applied
// step only. Checks, in this order before each step: the trainer's stop, the
// episode budget, the env-step budget, the wall budget, the stop request, whether the next step
// fits. Throws std::invalid_argument before any episode for an invalid env.
TrainSummary train(Trainer& trainer, const EnvParams& env, int threads, TrainState& state,
                   const TrainHooks& hooks = {});

// Saves train_state.bin: magic, kTrainStateVersion, the trainer's name, the
// seed, the counters, the log, then the trainer's bytes, checksummed (through
// path.tmp, then rename).
void save_train_state(const std::string& path, const Trainer& trainer, const TrainState& state);
// Loads a state file into `trainer` (Trainer::read_state) and returns its
// counters and log; throws std::runtime_error when it is truncated or corrupt,
// of another format version (naming the version found and the one expected),
// trainer or seed, or the trainer refuses its bytes.
TrainState load_train_state(const std::string& path, Trainer& trainer);

}  // namespace salsa
