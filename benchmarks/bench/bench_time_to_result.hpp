// salsa-bench's "time to the paper's result" (issue 13, equal compute): per
// run, the training wall time and env steps of the first periodic evaluation
// (--eval-every) that meets the paper's result (ResultCriterion: success and
// threshold rate); runs that never meet it are censored. Per trainer: the median over seeds with a bootstrap
// interval, censored runs counted as +inf (eval/run_aggregates'
// censored_median_interval). Writes time_to_result.csv and
// time_to_result_runs.csv; docs/sweeps.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "salsa/eval/run_aggregates.hpp"
#include "salsa/eval/run_metrics.hpp"

namespace salsa::cli {

// One trainer's runs, in seed order.
struct TrainerTimes {
  std::string label;                 // the --trainers entry
  std::vector<std::uint64_t> seeds;  // [-] each run's seed
  std::vector<TimeToResult> runs;    // each run's time to the result (read_time_to_result)
};

// Writes DIR/time_to_result.csv (per trainer and metric: the censored median,
// its interval, reached and censored counts) and DIR/time_to_result_runs.csv
// (per run); returns the markdown section for summary.md.
std::string write_time_to_result(const std::filesystem::path& dir, const std::vector<TrainerTimes>& trainers,
                                 const ResultCriterion& criterion, const BootstrapOptions& options);

}  // namespace salsa::cli
