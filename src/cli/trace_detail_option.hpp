// `--trace-detail EPISODES` of `salsa simulate` and `salsa evaluate`, and the
// episode selections it and `salsa replay --episodes` share: N alone means
// the first N episodes; a comma list of indices and ranges (3,7,10-12; one
// episode 7 is written 7-7) means those episodes.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <cxxopts.hpp>

#include "salsa/eval/trace_detail_file.hpp"

namespace salsa::cli {

// A parsed episode selection.
struct EpisodeSelection {
  int first = 0;             // [-] > 0: the first `first` episodes (the text was one number)
  std::vector<int> indices;  // [-] otherwise these episode indices, sorted, each once
};

// Parses `text` (the value of `option`, named in messages); UsageError when malformed.
EpisodeSelection parse_episode_selection(const std::string& text, const std::string& option);

// The selected indices in a run of `episodes` (0 .. episodes - 1); UsageError
// naming `option` when the selection reaches past the run's end.
std::vector<int> resolve_episode_selection(const EpisodeSelection& selection, int episodes,
                                           const std::string& option);

// Adds --trace-detail to a command's options.
void add_trace_detail_option(cxxopts::Options& options);

// The episode indices --trace-detail selects in a run of `episodes` (empty without it).
std::vector<int> read_trace_detail_option(const cxxopts::ParseResult& args, int episodes);

// Writes DIR/trace_detail.bin when `details` is not empty and returns its path ("" otherwise).
std::filesystem::path write_trace_detail_file(const std::filesystem::path& dir,
                                              const TraceDetailHeader& header,
                                              const std::vector<EpisodeRecord>& records,
                                              const std::vector<EpisodeDetail>& details);

}  // namespace salsa::cli
