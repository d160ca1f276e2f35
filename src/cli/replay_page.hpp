// The self-contained page of `salsa replay`: the episodes' detailed traces
// (trace_detail.bin) and their rows of episodes.csv, encoded compactly into
// the page's inline data (base64 of little-endian typed arrays, docs/replay.md),
// and the HTML/JS template of replay_template.cpp around them.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "salsa/eval/trace_detail_file.hpp"

namespace salsa::cli {

// The fields of an episode's row of episodes.csv that the page shows.
struct ReplayRow {
  std::string end_state;
  int failed_agent = -1;
  double duration_s = 0.0;
  std::array<std::optional<double>, 2> switches, max_norm_risk, replans, solver_failures;
  std::optional<double> min_distance_m;
};

// One episode on the page.
struct ReplayEpisode {
  std::string run;            // label of its run (the folder's name)
  TraceDetailEpisode detail;  // its detailed trace
  ReplayRow row;              // its row of episodes.csv
};

// RFC 4648 base64 with padding.
std::string base64_encode(const void* data, std::size_t size);

// The page's data object (JSON text, safe inside a <script> element).
std::string replay_data_json(const TraceDetailHeader& header, const std::vector<ReplayEpisode>& episodes);

// The whole page: `title` (HTML-escaped) and the data of `episodes`.
std::string replay_page_html(const std::string& title, const TraceDetailHeader& header,
                             const std::vector<ReplayEpisode>& episodes);

}  // namespace salsa::cli
