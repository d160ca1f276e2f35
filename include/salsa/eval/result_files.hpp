// The result files of DESIGN's file contract: episodes.csv, traces.csv and
// config.json (every resolved option).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "salsa/agents/cei_params.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/rl/episode_record.hpp"
#include "salsa/rl/robot_env.hpp"
#include "salsa/world/sidewalk.hpp"

namespace salsa {

// What a writer may leave out so that two runs compare byte for byte.
struct ResultFileOptions {
  bool wall_time = true;  // [-] false writes the wall_s column empty (reproducibility checks)
};

// episodes.csv written as the episodes come (a run in chunks, rl/episode_chunks):
// the header on construction, one row per write(), all into `path`.tmp, renamed
// to `path` on commit(); without commit() `path` is not touched (CsvWriter).
class EpisodesCsvWriter {
 public:
  explicit EpisodesCsvWriter(const std::filesystem::path& path, const ResultFileOptions& options = {});
  // Appends the record's row (columns in DESIGN order).
  void write(const EpisodeRecord& record);
  // Closes and renames the file (CsvWriter::commit).
  void commit() { out_.commit(); }

 private:
  CsvWriter out_;
  ResultFileOptions options_;
};

// traces.csv written as the episodes come: one row per agent and step, values
// rounded to 1e-5, `path`.tmp renamed to `path` on commit().
class TracesCsvWriter {
 public:
  explicit TracesCsvWriter(const std::filesystem::path& path);
  // Appends the rows of one episode's trace; its record names their scenario and robot.
  void write(const EpisodeRecord& record, const std::vector<TraceRow>& trace);
  // Closes and renames the file (CsvWriter::commit).
  void commit() { out_.commit(); }

 private:
  CsvWriter out_;
};

// Writes one row per record (columns in DESIGN order), atomically (tmp + rename).
void write_episodes_csv(const std::filesystem::path& path, const std::vector<EpisodeRecord>& records,
                        const ResultFileOptions& options = {});

// Writes one row per agent and step, atomically; traces[k] belongs to
// records[k] (its scenario and robot name the rows). Values are rounded to 1e-5.
void write_traces_csv(const std::filesystem::path& path, const std::vector<EpisodeRecord>& records,
                      const std::vector<std::vector<TraceRow>>& traces);

// Column names of episodes.csv, in order: DESIGN's, then "return" and reward_columns().
const std::vector<std::string>& episode_columns();

// "reward_progress", ...: one column per entry of reward_terms(), in table order
// (episodes.csv and curve.csv).
std::vector<std::string> reward_columns();

// Appends one field per entry of reward_terms() (the columns of reward_columns()).
void append_reward_fields(std::vector<CsvField>& row, const RewardTotals& totals);

// Every parameter as JSON (config.json).
nlohmann::json to_json(const SidewalkParams& p);
nlohmann::json to_json(const CeiParams& p);
// The reward weights under the RewardWeights field names (config.json's env.reward):
// one key per entry of reward_terms(), then risk_averse and target_speed_mps.
nlohmann::json to_json(const RewardWeights& w);

// Reads what to_json(RewardWeights) wrote; throws std::invalid_argument naming a
// missing, unknown or mistyped key (and listing the valid keys for an unknown one).
RewardWeights reward_weights_from_json(const nlohmann::json& j);

// Writes `value` pretty-printed to `path` atomically.
void write_json(const std::filesystem::path& path, const nlohmann::json& value);

// Writes `text` to `path` atomically (path.tmp, then rename): summary.md, report.md.
void write_text(const std::filesystem::path& path, const std::string& text);

}  // namespace salsa
