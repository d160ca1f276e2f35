// Compares several evaluations (MODEL 7 statistics): reads each one's
// episodes.csv back, and per metric gives the median and IQR of every robot,
// the Kruskal-Wallis test across robots and the pairwise Dunn tests, as JSON
// (stats.json) and markdown. `salsa stats` and `salsa reproduce` use it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "salsa/eval/statistics.hpp"

namespace salsa {

// A metric compared across robots: its episodes.csv column and how to show it.
struct ComparedMetric {
  std::string column;  // episodes.csv column, e.g. "max_norm_risk_0"
  std::string title;   // e.g. "normalised max risk"
  std::string unit;    // e.g. "-", "s", "m"
};

// The metrics of MODEL 7 that `salsa stats` compares: normalised max risk,
// CEI steering and sidestepping input, robot time to finish, minimum distance;
// then the three beside the paper's (docs/statistics.md): the max after the
// first second, the mean until the agents pass, the reference code's recording.
const std::vector<ComparedMetric>& compared_metrics();

// True for the columns of the three metrics beside the paper's (an
// episodes.csv written before them lacks them: read_evaluation gives no values).
bool is_beside_paper(const std::string& column);

// One evaluation read back from its episodes.csv.
struct EvaluationSample {
  std::string label;   // robot name shown in tables ("social-forces", "basic", ...)
  std::string source;  // path of the episodes.csv it came from
  int episodes = 0, finished = 0, collision = 0, out_of_bounds = 0, timeout = 0;
  int threshold_reached = 0;  // [-] episodes with max_norm_risk_0 >= 1 (the CEI agent replanned)
  // values[m]: the applicable (non-empty) values of compared_metrics()[m], in row order.
  std::vector<std::vector<double>> values;
};

// Reads `episodes_csv` (a file, or a folder holding episodes.csv). Throws
// std::runtime_error naming the file, and the line and column where a value is
// wrong: a missing file, a missing column, a non-numeric value, an unknown
// end_state, no episode at all, or not one robot's evaluation (several robots
// mixed, or a salsa simulate output, whose agent 1 is robot 'cei').
EvaluationSample read_evaluation(const std::filesystem::path& episodes_csv, const std::string& label);

// One metric across the robots.
struct MetricComparison {
  ComparedMetric metric;
  std::vector<int> count;                // [-] per robot: episodes where the metric applies
  std::vector<double> median, q25, q75;  // per robot; NaN where count is 0
  KruskalWallisResult kruskal_wallis;
  DunnResult dunn;
};

// Every metric across the robots (labels in the order given).
struct EvaluationComparison {
  std::vector<EvaluationSample> samples;
  std::vector<MetricComparison> metrics;  // one per compared_metrics() entry

  // stats.json: robots with their end states, and per metric the descriptive
  // numbers, H, df, p, epsilon^2 and the Dunn pairs; null (with the reason in
  // "message") where a test is undefined.
  nlohmann::json to_json() const;
  // An end-state table, then per metric a table of medians and IQRs, the
  // Kruskal-Wallis line and a table of the Dunn pairs.
  std::string markdown() const;
  // The comparison of `column`; throws std::out_of_range for another column.
  const MetricComparison& metric(const std::string& column) const;
};

// Runs the statistics on the samples (at least one; labels must be unique,
// std::invalid_argument otherwise).
EvaluationComparison compare_evaluations(std::vector<EvaluationSample> samples);

// A p-value for tables: "< 1e-300" when it underflowed to 0, else 3 significant digits.
std::string format_p_value(double p);

}  // namespace salsa
