// `salsa stats DIR...`: the statistics of MODEL 7 across evaluations. Reads
// each DIR/episodes.csv, writes stats.json and stats.md. No model logic here.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "salsa/eval/evaluation_comparison.hpp"
#include "salsa/eval/result_files.hpp"
#include "stats.hpp"

namespace salsa::cli {

namespace {

// "a,b,c" -> {"a", "b", "c"}.
std::vector<std::string> split_labels(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  if (!text.empty() && text.back() == ',') out.emplace_back();
  return out;
}

// The label of an evaluation folder without --labels: its name ("eval-basic").
std::string default_label(const std::filesystem::path& dir) {
  std::filesystem::path p = dir.lexically_normal();
  if (p.filename() == "episodes.csv") p = p.parent_path();
  if (p.filename().empty()) p = p.parent_path();
  const std::string name = p.filename().string();
  return name.empty() ? dir.string() : name;
}

// The comparison of the samples, written to out/stats.json and out/stats.md.
StatsResult write_comparison(std::vector<EvaluationSample> samples, const std::filesystem::path& out) {
  EvaluationComparison comparison;
  try {
    comparison = compare_evaluations(std::move(samples));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string(e.what()) + " (use --labels)");
  }
  prepare_out_dir(out);
  StatsResult r;
  r.json_path = out / "stats.json";
  r.markdown_path = out / "stats.md";
  write_json(r.json_path, comparison.to_json());
  write_text(r.markdown_path,
             "# Statistics (MODEL 7): Kruskal-Wallis across robots, Dunn pairs with "
             "Bonferroni correction\n\n" +
                 comparison.markdown());
  r.comparison = std::move(comparison);
  return r;
}

}  // namespace

StatsResult write_stats(const std::vector<std::filesystem::path>& evaluations,
                        const std::vector<std::string>& labels, const std::filesystem::path& out) {
  write_stats_checks(evaluations, labels);
  std::vector<EvaluationSample> samples;
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    const std::string label = labels.empty() ? default_label(evaluations[i]) : labels[i];
    if (label.empty()) throw UsageError("--labels: label " + std::to_string(i + 1) + " is empty");
    try {
      samples.push_back(read_evaluation(evaluations[i], label));
    } catch (const std::runtime_error& e) {
      throw UsageError(e.what());  // bad input: the message names the file, line and column
    }
  }
  return write_comparison(std::move(samples), out);
}

void write_stats_checks(const std::vector<std::filesystem::path>& evaluations,
                        const std::vector<std::string>& labels) {
  if (evaluations.empty())
    throw UsageError("no evaluation given; usage: salsa stats DIR... (each DIR holds an episodes.csv)");
  if (evaluations.size() < 2)
    throw UsageError("one evaluation given (" + evaluations.front().string() +
                     "); Kruskal-Wallis compares two or more robots: give two or more DIRs");
  if (!labels.empty() && labels.size() != evaluations.size())
    throw UsageError("--labels has " + std::to_string(labels.size()) + " names for " +
                     std::to_string(evaluations.size()) + " evaluations; give one label per DIR");
}

int run_stats(int argc, char** argv) {
  cxxopts::Options options("salsa stats",
                           "The statistics of MODEL 7 across evaluations: per metric (normalised max "
                           "risk, CEI steering and sidestepping input, robot time to finish, minimum "
                           "distance) the median and IQR per robot, Kruskal-Wallis H (tie corrected, "
                           "chi-square p, epsilon^2) and pairwise Dunn tests (Bonferroni). Reads "
                           "DIR/episodes.csv of each DIR (from `salsa evaluate`); writes stats.json "
                           "and stats.md.\n\nusage: salsa stats DIR... [--labels a,b,...] [--out DIR]");
  // clang-format off
  options.add_options()
      ("labels", "robot names, comma-separated, one per DIR (default: the folder names)", cxxopts::value<std::string>()->default_value(""))
      ("evaluations", "evaluation folders (positional)", cxxopts::value<std::vector<std::string>>());
  // clang-format on
  add_common_options(options, "out/stats");
  options.parse_positional({"evaluations"});
  options.positional_help("DIR...");
  const auto args = parse_or_throw(options, argc, argv, {"evaluations"});
  if (args.count("help")) {
    std::cout << options.help() << "\n";
    return 0;
  }
  const CommonArgs common = read_common(args);
  std::vector<std::filesystem::path> dirs;
  if (args.count("evaluations"))
    for (const auto& d : args["evaluations"].as<std::vector<std::string>>()) dirs.emplace_back(d);
  const std::string label_text = args["labels"].as<std::string>();
  const std::vector<std::string> labels =
      label_text.empty() ? std::vector<std::string>{} : split_labels(label_text);
  write_stats_checks(dirs, labels);
  OutputFolder folder(common.out, "salsa stats");
  const StatsResult r = write_stats(dirs, labels, folder.staging());
  folder.commit();
  for (const auto& m : r.comparison.metrics)
    std::printf("%-24s %s\n", m.metric.column.c_str(), m.kruskal_wallis.brief_report().c_str());
  std::printf("wrote %s and %s\n", (common.out / r.json_path.filename()).string().c_str(),
              (common.out / r.markdown_path.filename()).string().c_str());
  return 0;
}

}  // namespace salsa::cli
