// `salsa replay DIR... --out FILE.html`: one self-contained page that animates
// the episodes of runs written with --trace-detail (plan, belief, risk).
#include <cstdio>
#include <iostream>
#include <map>
#include <set>

#include "cli_common.hpp"
#include "commands.hpp"
#include "replay_page.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/eval/result_files.hpp"
#include "trace_detail_option.hpp"

namespace salsa::cli {

namespace {

namespace fs = std::filesystem;

// The label of a run folder: its name (of its parent for "DIR/").
std::string run_label(const fs::path& dir) {
  const fs::path clean = dir.filename().empty() ? dir.parent_path() : dir;
  return clean.filename().empty() ? clean.string() : clean.filename().string();
}

std::optional<double> field(const CsvTable& t, const std::string& column, std::size_t row) {
  if (!t.has_column(column)) return std::nullopt;
  return t.numeric_column(column)[row];
}

// The row of episodes.csv for (scenario, episode), checked against the seed.
ReplayRow find_row(const CsvTable& t, const fs::path& dir, const TraceDetailEpisode& e) {
  const auto& scenario = t.column("scenario");
  const auto& episode = t.column("episode");
  for (std::size_t r = 0; r < t.row_count(); ++r) {
    if (scenario[r] != e.scenario || episode[r] != std::to_string(e.episode)) continue;
    if (t.column("seed")[r] != std::to_string(e.seed))
      throw UsageError((dir / "trace_detail.bin").string() + ": episode " + std::to_string(e.episode) +
                       " has seed " + std::to_string(e.seed) + " but episodes.csv says " +
                       t.column("seed")[r] +
                       ": the two files come from different runs (rerun with --trace-detail)");
    ReplayRow row;
    row.end_state = t.column("end_state")[r];
    row.failed_agent = static_cast<int>(field(t, "failed_agent", r).value_or(-1));
    row.duration_s = field(t, "duration_s", r).value_or(0.0);
    for (int a = 0; a < 2; ++a) {
      const std::string s = "_" + std::to_string(a);
      row.switches[a] = field(t, "switches" + s, r);
      row.max_norm_risk[a] = field(t, "max_norm_risk" + s, r);
      row.replans[a] = field(t, "replans" + s, r);
      row.solver_failures[a] = field(t, "solver_failures" + s, r);
    }
    row.min_distance_m = field(t, "min_distance", r);
    return row;
  }
  throw UsageError((dir / "episodes.csv").string() + " has no row for " + e.scenario + " episode " +
                   std::to_string(e.episode) +
                   " of trace_detail.bin: the two files come from different runs");
}

// Whether episode `e` (at position `pos` of its file) is selected.
bool selected(const EpisodeSelection& sel, const TraceDetailEpisode& e, int pos, bool any) {
  if (any) return true;
  if (sel.first > 0) return pos < sel.first;
  return std::binary_search(sel.indices.begin(), sel.indices.end(), e.episode);
}

// The selected episodes of one run folder; `header` receives its file's header.
std::vector<ReplayEpisode> load_run(const fs::path& dir, const std::optional<EpisodeSelection>& sel,
                                    TraceDetailHeader& header) {
  if (!fs::is_directory(dir)) throw UsageError(dir.string() + ": not a folder");
  const fs::path detail_path = dir / "trace_detail.bin", csv_path = dir / "episodes.csv";
  if (!fs::exists(detail_path))
    throw UsageError(dir.string() +
                     ": no trace_detail.bin; write one with `salsa simulate` or `salsa evaluate` "
                     "--trace-detail EPISODES --out " +
                     dir.string());
  if (!fs::exists(csv_path)) throw UsageError(dir.string() + ": no episodes.csv beside trace_detail.bin");
  TraceDetailFile file;
  CsvTable table;
  try {
    file = read_trace_detail(detail_path);
    table = CsvTable::read(csv_path);
    for (const char* c : {"episode", "seed", "scenario", "end_state"}) table.column(c);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
  header = file.header;
  std::vector<ReplayEpisode> out;
  std::set<int> present;
  for (std::size_t i = 0; i < file.episodes.size(); ++i) {
    TraceDetailEpisode& e = file.episodes[i];
    present.insert(e.episode);
    if (!selected(sel.value_or(EpisodeSelection{}), e, static_cast<int>(i), !sel)) continue;
    ReplayEpisode ep;
    ep.run = run_label(dir);
    ep.row = find_row(table, dir, e);
    ep.detail = std::move(e);
    out.push_back(std::move(ep));
  }
  if (sel && sel->first == 0)
    for (int want : sel->indices)
      if (!present.count(want)) {
        std::string have;
        for (int p : present) have += (have.empty() ? "" : ", ") + std::to_string(p);
        throw UsageError("--episodes: episode " + std::to_string(want) + " is not in " +
                         detail_path.string() + " (it holds episodes " + have + ")");
      }
  return out;
}

bool same_world(const TraceDetailHeader& a, const TraceDetailHeader& b) {
  return a.plan_rows == b.plan_rows && a.belief_points == b.belief_points && a.plan_stride == b.plan_stride &&
         a.dt_s == b.dt_s && a.width_m == b.width_m && a.length_m == b.length_m &&
         a.collision_distance_m == b.collision_distance_m && a.wheelbase_m == b.wheelbase_m;
}

}  // namespace

int run_replay(int argc, char** argv) {
  cxxopts::Options options(
      "salsa replay",
      "One self-contained HTML page (data and script inline, no network) that animates the "
      "episodes of run folders written with --trace-detail: the sidewalk to scale, both "
      "agents, the CEI pedestrian's plan, belief and risk, the robot's actions.");
  // clang-format off
  options.add_options()
      ("dirs", "run folders (salsa simulate/evaluate --trace-detail ... --out DIR)", cxxopts::value<std::vector<std::string>>())
      ("episodes", "episodes to show from each folder: N = the first N of its trace_detail.bin, or a list of "
                   "episode indices and ranges such as 3,7,10-12 (one episode: 7-7); default: all", cxxopts::value<std::string>())
      ("out", "the page to write (FILE.html; its folder must exist)", cxxopts::value<std::string>())
      ("title", "page title (default: the folders' names)", cxxopts::value<std::string>())
      ("h,help", "show this help");
  // clang-format on
  options.parse_positional({"dirs"});
  options.positional_help("DIR...");
  const auto args = parse_or_throw(options, argc, argv, {"dirs"});
  if (args.count("help")) {
    std::cout << options.help() << "\n";
    return 0;
  }
  if (args.count("dirs") == 0)
    throw UsageError("give one or more run folders written with --trace-detail (see 'salsa replay --help')");
  if (args.count("out") == 0) throw UsageError("--out FILE.html: required (the page to write)");
  const fs::path out = args["out"].as<std::string>();
  const fs::path out_dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (out.filename().empty() || fs::is_directory(out))
    throw UsageError("--out " + out.string() + ": must name a file, such as replay.html");
  if (!fs::is_directory(out_dir))
    throw UsageError("--out " + out.string() + ": the folder " + out_dir.string() + " does not exist");
  std::optional<EpisodeSelection> sel;
  if (args.count("episodes")) sel = parse_episode_selection(args["episodes"].as<std::string>(), "--episodes");

  std::vector<ReplayEpisode> episodes;
  TraceDetailHeader header;
  std::string labels;
  const auto dirs = args["dirs"].as<std::vector<std::string>>();
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    TraceDetailHeader h;
    std::vector<ReplayEpisode> run = load_run(dirs[i], sel, h);
    if (i == 0) header = h;
    else if (!same_world(header, h))
      throw UsageError(dirs[i] + ": its world or CEI sizes differ from " + dirs[0] +
                       "'s; one page shows one world");
    labels += (labels.empty() ? "" : ", ") + run_label(dirs[i]);
    for (auto& e : run) episodes.push_back(std::move(e));
  }
  if (episodes.empty()) throw UsageError("--episodes selects no episode of " + labels);
  const std::string title = args.count("title") ? args["title"].as<std::string>() : "salsa replay: " + labels;
  const std::string page = replay_page_html(title, header, episodes);
  write_text(out, page);
  std::printf("wrote %s: %zu episodes, %.2f MB\n", out.string().c_str(), episodes.size(), page.size() / 1e6);
  return 0;
}

}  // namespace salsa::cli
