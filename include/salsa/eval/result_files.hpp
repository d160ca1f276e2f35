// The result files of DESIGN's file contract: episodes.csv, traces.csv and
// config.json (every resolved option).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "salsa/agents/cei_params.hpp"
#include "salsa/rl/episode_record.hpp"
#include "salsa/world/sidewalk.hpp"

namespace salsa {

// What a writer may leave out so that two runs compare byte for byte.
struct ResultFileOptions {
  bool wall_time = true;  // [-] false writes the wall_s column empty (reproducibility checks)
};

// Writes one row per record (columns in DESIGN order), atomically (tmp + rename).
void write_episodes_csv(const std::filesystem::path& path, const std::vector<EpisodeRecord>& records,
                        const ResultFileOptions& options = {});

// Writes one row per agent and step, atomically; traces[k] belongs to
// records[k] (its scenario and robot name the rows). Values are rounded to 1e-5.
void write_traces_csv(const std::filesystem::path& path, const std::vector<EpisodeRecord>& records,
                      const std::vector<std::vector<TraceRow>>& traces);

// Column names of episodes.csv, in order.
const std::vector<std::string>& episode_columns();

// Every parameter as JSON (config.json).
nlohmann::json to_json(const SidewalkParams& p);
nlohmann::json to_json(const CeiParams& p);

// Writes `value` pretty-printed to `path` atomically.
void write_json(const std::filesystem::path& path, const nlohmann::json& value);

// Writes `text` to `path` atomically (path.tmp, then rename): summary.md, report.md.
void write_text(const std::filesystem::path& path, const std::string& text);

}  // namespace salsa
