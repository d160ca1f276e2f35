// salsa-bench's statistics over seeds (eval/run_aggregates.hpp): aggregate.csv,
// aggregate_curves.csv and the interval section of summary.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "salsa/eval/run_aggregates.hpp"
#include "salsa/eval/run_metrics.hpp"

namespace salsa::cli {

// One trainer's finished runs (one per seed, in seed order).
struct TrainerRuns {
  std::string label;                               // the --trainers entry
  std::vector<RunMetrics> metrics;                 // each run's evaluation and training numbers
  std::vector<bool> paper;                         // each run meets the paper's result
  std::vector<std::filesystem::path> curve_files;  // each run's train/curve.csv
};

// The success-rate thresholds of the performance profile: 0, 0.05, ..., 1.
std::vector<double> success_thresholds();
// The normalised-max-risk thresholds: 0, 0.05, ..., 1.5.
std::vector<double> risk_thresholds();

// Writes DIR/aggregate.csv (one row per trainer x metric x statistic [x threshold | x other trainer])
// and DIR/aggregate_curves.csv (IQM and its interval of success_rate and mean_return per trainer
// against env_steps and wall_s); returns the markdown section for summary.md.
std::string write_aggregates(const std::filesystem::path& dir, const std::vector<TrainerRuns>& trainers,
                             const BootstrapOptions& options);

}  // namespace salsa::cli
