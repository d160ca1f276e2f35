// The summary of an evaluation (MODEL 7): end-state counts and the median and
// interquartile range of every per-episode metric, as a markdown table.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "salsa/rl/episode_record.hpp"

namespace salsa {

// One metric across episodes (episodes where it does not apply are left out).
struct MetricSummary {
  std::string name;  // column name in episodes.csv
  int count = 0;     // [-] episodes where it applies
  double median = 0, q25 = 0, q75 = 0;
};

struct EvaluationSummary {
  int episodes = 0;
  int finished = 0, collision = 0, out_of_bounds = 0, timeout = 0;
  int threshold_reached = 0;  // [-] episodes with max_norm_risk_0 >= 1 (the CEI agent replanned)
  int cei_episodes = 0;       // [-] episodes with a CEI agent 0
  std::vector<MetricSummary> metrics;

  // "200 episodes: 200 finished (100.0 %), ...": the stdout line.
  std::string brief_report() const;
  // The markdown table: one row per metric (median [q25, q75]).
  std::string markdown() const;
};

// Summarises the robot-evaluation metrics of MODEL 7.
EvaluationSummary summarise_evaluation(const std::vector<EpisodeRecord>& records);

}  // namespace salsa
