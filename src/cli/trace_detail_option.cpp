#include "trace_detail_option.hpp"

#include <algorithm>
#include <charconv>

#include "cli_common.hpp"

namespace salsa::cli {

namespace {

// A non-negative integer of the whole `s`, or -1.
int parse_index(std::string_view s) {
  int v = -1;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty() || v < 0) return -1;
  return v;
}

}  // namespace

EpisodeSelection parse_episode_selection(const std::string& text, const std::string& option) {
  const std::string help = option + " '" + text +
                           "': give a count N (the first N episodes) or a list of episode indices and "
                           "ranges such as 3,7,10-12 (one episode: 7-7)";
  EpisodeSelection sel;
  if (text.find_first_of(",-") == std::string::npos) {
    sel.first = parse_index(text);
    if (sel.first <= 0) throw UsageError(help);
    return sel;
  }
  std::string_view rest = text;
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    const std::size_t dash = item.find('-');
    const int a = parse_index(item.substr(0, dash));
    const int b = dash == std::string_view::npos ? a : parse_index(item.substr(dash + 1));
    if (a < 0 || b < a) throw UsageError(help);
    for (int i = a; i <= b; ++i) sel.indices.push_back(i);
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  std::sort(sel.indices.begin(), sel.indices.end());
  sel.indices.erase(std::unique(sel.indices.begin(), sel.indices.end()), sel.indices.end());
  return sel;
}

std::vector<int> resolve_episode_selection(const EpisodeSelection& sel, int episodes,
                                           const std::string& option) {
  std::vector<int> out = sel.indices;
  if (sel.first > 0) {
    if (sel.first > episodes)
      throw UsageError(option + " " + std::to_string(sel.first) + ": the run has only " +
                       std::to_string(episodes) + " episodes");
    for (int i = 0; i < sel.first; ++i) out.push_back(i);
  }
  if (!out.empty() && out.back() >= episodes)
    throw UsageError(option + ": episode " + std::to_string(out.back()) + " is not in the run (episodes 0.." +
                     std::to_string(episodes - 1) + ")");
  return out;
}

void add_trace_detail_option(cxxopts::Options& options) {
  options.add_options("output")(
      "trace-detail",
      "also write trace_detail.bin (plan, belief, risk, replans per step; for salsa replay) for these "
      "episodes: N = the first N, or a list of indices and ranges such as 3,7,10-12 (one episode: 7-7)",
      cxxopts::value<std::string>());
}

std::vector<int> read_trace_detail_option(const cxxopts::ParseResult& args, int episodes) {
  if (args.count("trace-detail") == 0) return {};
  const std::string text = args["trace-detail"].as<std::string>();
  return resolve_episode_selection(parse_episode_selection(text, "--trace-detail"), episodes,
                                   "--trace-detail");
}

std::filesystem::path write_trace_detail_file(const std::filesystem::path& dir,
                                              const TraceDetailHeader& header,
                                              const std::vector<EpisodeRecord>& records,
                                              const std::vector<EpisodeDetail>& details) {
  if (details.empty()) return {};
  const std::filesystem::path path = dir / "trace_detail.bin";
  write_trace_detail(path, header, records, details);
  return path;
}

}  // namespace salsa::cli
