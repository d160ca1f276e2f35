// What one training run and its evaluation gave, read back from its result
// files (curve.csv of `salsa train`, episodes.csv of `salsa evaluate`), the
// spread of a metric across seeds, and the ranking of configurations. Shared
// by salsa-bench, `salsa sweep` and `salsa ablate` (docs/sweeps.md).
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "salsa/eval/csv.hpp"

namespace salsa {

// One training run (curve.csv) and its evaluation (episodes.csv). NaN: not available.
struct RunMetrics {
  // ---- training: the last row of curve.csv, and the first at the success target
  double train_episodes = 0;       // [-] episodes trained (last row's `episodes`)
  double env_steps = 0;            // [-] environment steps trained
  double train_wall_s = 0;         // [s] training wall time (last row's `wall_s`; NaN if empty)
  double final_train_return = 0;   // [-] last row's mean_return (its batch or generation)
  double final_train_success = 0;  // [-] last row's success_rate
  double episodes_to_target = 0;   // [-] `episodes` of the first row with success_rate >= target; NaN: never
  // ---- evaluation (MODEL 7 protocol): one value over its episodes
  double eval_episodes = 0;           // [-] evaluation episodes
  double success_rate = 0;            // [-] fraction with end_state finished (both agents finished)
  double collision_rate = 0;          // [-] fraction with end_state collision
  double out_of_bounds_rate = 0;      // [-] fraction with end_state out_of_bounds
  double timeout_rate = 0;            // [-] fraction with end_state timeout
  double threshold_reached_rate = 0;  // [-] fraction with max_norm_risk_0 >= 1 (the CEI agent replanned)
  double max_norm_risk = 0;           // [-] median over episodes of max_norm_risk_0 (MODEL 7)
  double cei_effort = 0;              // [-] median of steer_input_0 + sidestep_input_0 (MODEL 7's CEI effort)
  double steer_input = 0;             // [-] median of steer_input_0
  double sidestep_input = 0;          // [-] median of sidestep_input_0
  double robot_finish_s = 0;          // [s] median robot time to finish (episodes where it finished)
  double eval_return = 0;             // [-] mean episode return of the evaluation
};

// Fills the training half of `m` from a curve.csv table (DESIGN's columns
// episodes, env_steps, wall_s, mean_return, success_rate). Throws
// std::runtime_error naming the file when a column is missing or it has no row.
void read_training_metrics(const CsvTable& curve, double success_target, RunMetrics& m);

// The paper's result for the risk-averse agent (MODEL 7) as salsa-bench reads it:
// the robot finishes (success rate >= 0.95) and the CEI pedestrian almost never
// reaches its threshold (in <= 10 % of the episodes, as salsa reproduce reads
// "almost none"; paper_claims.hpp).
struct ResultCriterion {
  double min_success_rate = 0.95;            // [-] least fraction of episodes the robot finishes safely
  double max_threshold_reached_rate = 0.10;  // [-] most fraction of CEI episodes at the threshold

  // Both halves hold; a NaN rate (no CEI episode) does not meet it.
  bool met(double success_rate, double threshold_reached_rate) const {
    return success_rate >= min_success_rate && threshold_reached_rate <= max_threshold_reached_rate;
  }
};

// When a run first met a criterion in its periodic evaluation (curve.csv's
// eval_success_rate and eval_threshold_reached_rate, written by --eval-every):
// the training cost up to that row.
struct TimeToResult {
  bool reached = false;  // [-] false: no evaluated row reached it (censored at the end of training)
  double wall_s = std::numeric_limits<double>::infinity();     // [s] wall_s of that row; +inf: not reached
  double env_steps = std::numeric_limits<double>::infinity();  // [-] env_steps of that row; +inf: not reached
  double episodes = std::numeric_limits<double>::infinity();   // [-] episodes of that row; +inf: not reached
  double evaluations = 0;  // [-] evaluated rows (non-empty eval_success_rate) in the file
};

// The first evaluated row (non-empty eval_success_rate) whose eval_success_rate and
// eval_threshold_reached_rate meet `criterion`; an empty threshold rate does not.
// Throws std::runtime_error naming the file when it has no eval_success_rate column
// (a run without --eval-every), no eval_threshold_reached_rate column (a curve of a
// build before train state format 3) or no rows; a reached row without wall_s
// (--no-wall-time) gives wall_s NaN.
TimeToResult read_time_to_result(const CsvTable& curve, const ResultCriterion& criterion);

// Fills the evaluation half of `m` from an episodes.csv table of a robot
// evaluation (agent 0 is the CEI pedestrian). Throws std::runtime_error naming
// the file when a column is missing or it has no row.
void read_evaluation_metrics(const CsvTable& episodes, RunMetrics& m);

// One metric of RunMetrics by name, with the direction that is better.
struct MetricInfo {
  std::string name;           // column name in the CSV files, e.g. "success_rate"
  bool higher_is_better;      // ranking direction
  double RunMetrics::*field;  // where it lives
};

// Every metric of RunMetrics, in CSV order.
const std::vector<MetricInfo>& run_metric_infos();

// The metric called `name`; std::invalid_argument listing the valid names otherwise.
const MetricInfo& find_run_metric(std::string_view name);

// Median and interquartile range of the finite values (NaN are left out).
struct Spread {
  int count = 0;      // [-] finite values
  double median = 0;  // NaN when count == 0
  double q25 = 0, q75 = 0;
};

// The spread of `values` across seeds (quantiles as salsa::quantile).
Spread spread_of(const std::vector<double>& values);

// The order (indices into `rows`) that ranks rows best first: lexicographic
// over the keys, each compared in its direction; NaN ranks last; exact ties
// keep the input order. `rows[i][k]` is the value of key k for row i.
std::vector<std::size_t> rank_rows(const std::vector<std::vector<double>>& rows,
                                   const std::vector<bool>& higher_is_better);

}  // namespace salsa
