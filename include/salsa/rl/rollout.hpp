// The training rollout engine (DESIGN rl/): runs robot episodes for one or more
// flat parameter vectors of one policy architecture on the one parallel loop
// (parallel_for over (candidate, episode)) and returns per-episode results and,
// when asked, the trajectories a policy-gradient update needs.
//
// Determinism: an episode's randomness comes only from (run seed, episode
// index): the environment's draws (reset_env) and the policy's action noise
// (RngStream::policy). The candidate does not enter, so every candidate meets
// the same episodes (common random numbers), and no result depends on the
// thread count. Every trainer (REINFORCE, the search trainers) runs its
// episodes here; each episode runs on the one episode loop (rl/episode_loop)
// that simulate and evaluate use too.
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string_view>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "salsa/nn/policy.hpp"
#include "salsa/rl/parallel.hpp"
#include "salsa/rl/robot_env.hpp"

namespace salsa {

// How the policy's Gaussian becomes an action.
enum class ActionMode {
  sample,  // mean + std .* noise, noise from the episode's RngStream::policy stream (training)
  mean,    // the mean (evaluation, MODEL 7)
};

// "sample" / "mean".
std::string_view to_string(ActionMode m);

// How to run a batch; immutable during the call.
struct RolloutOptions {
  ActionMode actions = ActionMode::sample;  // [-] sampled (training) or mean actions
  bool keep_trajectories = false;           // [-] true: return observations, actions, rewards per step
  int threads = 0;                          // [-] OpenMP threads; 0: all cores
};

// What one episode of one candidate produced (the trajectory aside).
struct RolloutResult {
  int candidate = 0;                  // [-] column of the parameter matrix
  int episode = 0;                    // [-] episode index (EpisodeSpec::index)
  Opponent opponent = Opponent::cei;  // [-] curriculum stage it ran
  double ret = 0.0;                   // [-] undiscounted return: sum of the step rewards
  int steps = 0;                      // [-] environment steps
  bool success = false;  // [-] the robot crossed its finish line without collision or out of bounds
  double mean_cei_risk =
      kNotApplicable;    // [-] mean over the CEI pedestrian's walking steps of risk_before; NaN: no CEI
  EpisodeRecord record;  // end state, MODEL 7 metrics, per-term reward totals (record.rewards)
};

// One episode's steps, stored column by column: step t saw observations.col(t),
// took actions.col(t) (the unclipped sample, whose log pi the update needs) and
// received rewards(t). Only the first `steps` columns are filled.
struct Trajectory {
  int steps = 0;                 // [-] filled columns
  Eigen::MatrixXf observations;  // (kObservationSize x max_steps)
  Eigen::MatrixXf actions;       // (2 x max_steps)
  Eigen::VectorXd rewards;       // (max_steps)
};

// Everything a batch returned. Results are candidate-major: slot
// c * episodes_per_candidate + e holds candidate c's run of specs[e].
struct RolloutBatch {
  int candidates = 0;                    // [-] columns of the parameter matrix
  int episodes_per_candidate = 0;        // [-] specs per candidate
  std::vector<RolloutResult> results;    // (candidates x episodes), candidate-major
  std::vector<Trajectory> trajectories;  // same slots; empty unless keep_trajectories
  long env_steps = 0;                    // [-] steps of every episode of the batch
  ParallelSummary run;                   // threads given/used and the loop's wall time

  // The result of candidate c on spec e.
  const RolloutResult& at(int c, int e) const {
    return results[static_cast<std::size_t>(c) * episodes_per_candidate + e];
  }
  // Mean return of candidate c over its episodes.
  double mean_return(int c) const;
};

// The means over every episode of a batch: the part of a curve.csv row that
// REINFORCE and the search trainers share.
struct BatchMeans {
  double mean_return = 0.0;                    // [-] mean undiscounted return
  double success_rate = 0.0;                   // [-] fraction whose robot finished safely
  double mean_steps = 0.0;                     // [-] mean episode length in steps
  RewardTotals mean_rewards;                   // [-] per-term totals, averaged
  double mean_max_norm_risk = kNotApplicable;  // [-] mean CEI max risk / theta; NaN: no CEI episode
  double mean_cei_risk = kNotApplicable;       // [-] mean per-step CEI risk_before; NaN: no CEI episode
  Opponent stage_first = Opponent::none;       // [-] opponent of the first episode
  Opponent stage_last = Opponent::none;        // [-] opponent of the last
};

// The means of a non-empty batch.
BatchMeans batch_means(const RolloutBatch& batch);

// Copies the means into a log row with fields of the same names.
template <typename Row>
void assign_batch_means(Row& row, const BatchMeans& m) {
  row.mean_return = m.mean_return;
  row.success_rate = m.success_rate;
  row.mean_steps = m.mean_steps;
  row.mean_rewards = m.mean_rewards;
  row.mean_max_norm_risk = m.mean_max_norm_risk;
  row.mean_cei_risk = m.mean_cei_risk;
  row.stage_first = m.stage_first;
  row.stage_last = m.stage_last;
}

// Runs every spec for every column of `params` (policy.num_params() x candidates)
// on the environment `env`. Specs must ask for the bicycle robot. Throws
// std::invalid_argument (before any episode) when the parameter rows differ from
// the policy's size, the policy does not map kObservationSize observations to 2
// actions, a spec is not a bicycle, or `env` is invalid; rethrows the first
// exception of an episode after the loop. `progress(done)` (optional) counts
// finished episodes of the whole batch.
RolloutBatch run_rollouts(const Policy& policy, const Eigen::Ref<const Eigen::MatrixXf>& params,
                          const EnvParams& env, const std::vector<EpisodeSpec>& specs,
                          const RolloutOptions& options, const std::function<void(int)>& progress = {});

}  // namespace salsa
