// The periodic evaluation every trainer shares (REINFORCE's --eval-every,
// the search trainers' --eval-every): every K steps (updates, generations)
// the deployed parameters play eval_size mean-action CEI episodes of their own
// seed stream (the same episodes at every evaluation, and the same for every
// trainer of a run seed), not counted against the training budget. It fills
// curve.csv's eval_return, eval_success_rate, eval_max_norm_risk and
// eval_threshold_reached_rate (the two halves of the paper's result: the robot
// finishes, the pedestrian almost never reaches its threshold) and selects
// the best checkpoint (policy_best.bin) by kBestCheckpointCriterion.
// docs/training.md, docs/search.md.
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "salsa/nn/policy.hpp"
#include "salsa/rl/episode_record.hpp"
#include "salsa/rl/robot_env.hpp"
#include "salsa/rl/rollout.hpp"

namespace salsa {

// The seed of the evaluation stream, derived from the run seed (never the run seed itself).
std::uint64_t periodic_eval_seed(std::uint64_t seed);
// The evaluation's episodes: eval_size mean-action CEI episodes 0 .. eval_size - 1
// of periodic_eval_seed(seed), the same at every evaluation.
std::vector<EpisodeSpec> periodic_eval_specs(int eval_size, std::uint64_t seed);
// The environment of the periodic evaluation: the run's (reward, planner, world)
// with MODEL 7's evaluation randomisation and both agents played to the end.
EnvParams periodic_eval_env(const EnvParams& training);

// How the best checkpoint breaks a tie in eval_success_rate.
enum class BestTieBreak {
  highest_return,  // the highest eval_return (SB3's EvalCallback ranks by return alone)
  latest,          // the latest evaluation: the most-trained of the equally successful policies
};
// "return" / "latest".
std::string_view to_string(BestTieBreak t);
// Parses to_string's names; throws std::invalid_argument listing the valid names.
BestTieBreak parse_best_tie_break(std::string_view name);

// The best-checkpoint criterion as config.json states it.
inline constexpr const char* kBestCheckpointCriterion =
    "highest eval_success_rate (robot finished, no collision), then highest eval_return; the earliest "
    "update on a tie";
inline constexpr const char* kBestCheckpointCriterionLatest =
    "highest eval_success_rate (robot finished, no collision), then the latest evaluation";
// The criterion text of `t`.
const char* best_checkpoint_criterion(BestTieBreak t);
// The curve.csv columns of a periodic evaluation, in order.
inline const std::vector<std::string>& periodic_eval_columns() {
  static const std::vector<std::string> columns = {"eval_return", "eval_success_rate", "eval_max_norm_risk",
                                                   "eval_threshold_reached_rate"};
  return columns;
}

// One periodic evaluation's result.
struct PeriodicEval {
  BatchMeans means;  // [-] the means over the evaluation episodes
  double threshold_reached_rate =
      kNotApplicable;   // [-] fraction of its CEI episodes with max_norm_risk >= 1 (MODEL 7); NaN: none
  double wall_s = 0.0;  // [s] wall time of its rollouts
};

// Runs the evaluation of `params` (mean action, `threads` threads).
PeriodicEval run_periodic_eval(const Policy& policy, const PolicyVector& params, const EnvParams& training,
                               int eval_size, std::uint64_t seed, int threads);

// The curve values of an evaluation (periodic_eval_columns' order); all NaN when none was due.
std::vector<double> periodic_eval_values(const PeriodicEval* eval);

// The best periodic evaluation so far and its parameters (policy_best.bin).
struct BestCheckpoint {
  long step = 0;                    // [-] its step (update, generation); 0: no evaluation yet
  double success = kNotApplicable;  // [-] its eval_success_rate
  double ret = kNotApplicable;      // [-] its eval_return
  PolicyVector params;              // (num_params) its parameters; empty before the first

  // Takes `params` when the evaluation at `step` beats the best by the criterion (a tie in
  // success broken by `tie_break`, an option of the run); true when it did.
  bool offer(long step, const BatchMeans& means, const PolicyVector& params,
             BestTieBreak tie_break = BestTieBreak::highest_return);
  // Writes step, success, return and (step > 0) the policy record.
  void write(std::ostream& out, const Policy& policy) const;
  // Reads what write() wrote; throws std::runtime_error naming `source` when the
  // record does not hold `num_params` parameters.
  void read(std::istream& in, const std::string& source, Eigen::Index num_params);
};

// config.json's "eval" object: every K `steps_noun` ("updates", "generations"), the episodes, their seed.
nlohmann::json periodic_eval_json(int every, const std::string& steps_noun, int eval_size, std::uint64_t seed,
                                  BestTieBreak tie_break = BestTieBreak::highest_return);

}  // namespace salsa
