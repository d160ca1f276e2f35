// The statistics stage shared by `salsa stats` and `salsa reproduce`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "salsa/eval/evaluation_comparison.hpp"

namespace salsa::cli {

struct StatsResult {
  EvaluationComparison comparison;
  std::filesystem::path json_path, markdown_path;  // stats.json, stats.md
};

// Reads every evaluation (a folder holding episodes.csv, or the file), labels
// them (`labels` empty: the folder names), runs the comparison and writes
// `out`/stats.json and `out`/stats.md. Throws UsageError on bad input, naming
// the file, line and column.
StatsResult write_stats(const std::vector<std::filesystem::path>& evaluations,
                        const std::vector<std::string>& labels, const std::filesystem::path& out);

// The checks of write_stats that need no file: two or more evaluations, one
// label per evaluation; UsageError otherwise.
void write_stats_checks(const std::vector<std::filesystem::path>& evaluations,
                        const std::vector<std::string>& labels);

}  // namespace salsa::cli
