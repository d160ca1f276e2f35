// `salsa sweep --config FILE`: a grid or random search over `salsa train`
// options. Every point is trained and evaluated (MODEL 7 protocol) for every
// seed; the points are ranked by the medians across seeds. docs/sweeps.md.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>

#include "cli_common.hpp"
#include "commands.hpp"
#include "salsa/core/mpi.hpp"
#include "experiment_config.hpp"
#include "salsa/eval/csv.hpp"

namespace salsa::cli {

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kSweepKeys = {"description", "base",          "grid",      "random",
                                             "seeds",       "eval_episodes", "eval_seed", "rank_by"};
const std::vector<std::string> kDefaultRankBy = {"success_rate", "max_norm_risk", "cei_effort"};

// "01_population=20_sigma=0.02".
std::string point_name(std::size_t index, const nlohmann::json& varied) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02zu", index + 1);
  std::string name = buf;
  for (const auto& [k, v] : varied.items()) name += "_" + k + "=" + option_text(v, k);
  return name;
}

// The point with base's options and the varied ones on top.
ExperimentPoint make_point(std::size_t index, const nlohmann::json& base, const nlohmann::json& varied) {
  nlohmann::json options = base;
  for (const auto& [k, v] : varied.items()) options[k] = v;
  return {point_name(index, varied), options, varied};
}

// "grid": {"sigma": [0.02, 0.05], ...}: the Cartesian product, keys in sorted order.
std::vector<ExperimentPoint> grid_points(const nlohmann::json& grid, const ExperimentSettings& s) {
  const std::string where = s.file + ": grid";
  if (!grid.is_object() || grid.empty())
    throw UsageError(
        where + ": is empty; give each option a list of values, e.g. \"grid\": {\"sigma\": [0.02, 0.05]}");
  for (const auto& [key, values] : grid.items()) {
    check_train_option(key, s.known_options, where);
    if (!values.is_array() || values.empty())
      throw UsageError(where + "." + key + ": must be a non-empty list of values, e.g. [0.02, 0.05]; got " +
                       values.dump());
    for (std::size_t i = 0; i < values.size(); ++i)
      option_text(values[i], where + "." + key + "[" + std::to_string(i) + "]");
  }
  double count = 1;
  for (const auto& [key, values] : grid.items()) count *= static_cast<double>(values.size());
  check_experiment_size(count, static_cast<double>(s.seeds.size()), where,
                        "split the grid into several configs, or sample it with \"random\"");
  std::vector<nlohmann::json> combos = {nlohmann::json::object()};
  for (const auto& [key, values] : grid.items()) {
    std::vector<nlohmann::json> next;
    for (const nlohmann::json& c : combos)
      for (const nlohmann::json& v : values) {
        nlohmann::json n = c;
        n[key] = v;
        next.push_back(n);
      }
    combos = next;
  }
  std::vector<ExperimentPoint> points;
  for (std::size_t i = 0; i < combos.size(); ++i) points.push_back(make_point(i, s.base, combos[i]));
  return points;
}

// A uniform double in [0, 1) from 53 bits (the same on every standard library).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// `value` with 3 significant digits (readable folder names, exact commands).
double round3(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", value);
  return std::strtod(buf, nullptr);
}

// The two finite bounds [a, b] of a distribution, a < b (a > 0 for log_uniform).
std::pair<double, double> read_bounds(const nlohmann::json& v, const std::string& where, bool positive) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    throw UsageError(where + ": expected two numbers [low, high], got " + v.dump());
  const double a = v[0].get<double>(), b = v[1].get<double>();
  if (!(a < b) || (positive && a <= 0))
    throw UsageError(where + ": needs low < high" + std::string(positive ? " and low > 0" : "") + ", got " +
                     v.dump());
  return {a, b};
}

// One draw of a distribution {"uniform"|"log_uniform"|"int_uniform"|"choice": ...}.
nlohmann::json draw(const nlohmann::json& dist, const std::string& where, std::mt19937_64& rng) {
  if (!dist.is_object() || dist.size() != 1)
    throw UsageError(where +
                     ": expected one distribution such as {\"log_uniform\": [1e-4, 1e-3]}, "
                     "{\"uniform\": [a, b]}, {\"int_uniform\": [a, b]} or {\"choice\": [x, y]}; got " +
                     dist.dump());
  const std::string kind = dist.begin().key();
  const nlohmann::json& v = dist.begin().value();
  const std::string at = where + "." + kind;
  if (kind == "uniform") {
    const auto [a, b] = read_bounds(v, at, false);
    return round3(a + (b - a) * uniform01(rng));
  }
  if (kind == "log_uniform") {
    const auto [a, b] = read_bounds(v, at, true);
    return round3(std::exp(std::log(a) + (std::log(b) - std::log(a)) * uniform01(rng)));
  }
  if (kind == "int_uniform") {
    if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer() ||
        v[0] > v[1])
      throw UsageError(at + ": expected two whole numbers [low, high] with low <= high, got " + v.dump());
    const long long a = v[0].get<long long>(), b = v[1].get<long long>();
    return a + static_cast<long long>(uniform01(rng) * static_cast<double>(b - a + 1));
  }
  if (kind == "choice") {
    if (!v.is_array() || v.empty())
      throw UsageError(at + ": expected a non-empty list of values, got " + v.dump());
    for (const nlohmann::json& x : v) option_text(x, at);
    return v[static_cast<std::size_t>(uniform01(rng) * static_cast<double>(v.size()))];
  }
  throw UsageError(where + ": distribution '" + kind +
                   "' is unknown; valid: uniform, log_uniform, int_uniform, choice");
}

// "random": {"samples": 8, "seed": 1, "lr": {"log_uniform": [1e-4, 1e-3]}, ...}.
std::vector<ExperimentPoint> random_points(const nlohmann::json& random, const ExperimentSettings& s) {
  const std::string where = s.file + ": random";
  if (!random.is_object())
    throw UsageError(where +
                     ": must be an object such as {\"samples\": 8, \"lr\": {\"log_uniform\": [1e-4, 1e-3]}}");
  if (!random.contains("samples") || !random["samples"].is_number_integer() ||
      random["samples"].get<long long>() < 1)
    throw UsageError(where + ".samples: required, a whole number >= 1 (how many points to draw)");
  const long long samples = random["samples"].get<long long>();
  check_experiment_size(static_cast<double>(samples), static_cast<double>(s.seeds.size()), where + ".samples",
                        "draw fewer samples");
  std::uint64_t seed = 1;
  if (random.contains("seed")) {
    if (!random["seed"].is_number_unsigned()) throw UsageError(where + ".seed: expected a whole number >= 0");
    seed = random["seed"].get<std::uint64_t>();
  }
  nlohmann::json dists = nlohmann::json::object();
  for (const auto& [key, dist] : random.items()) {
    if (key == "samples" || key == "seed") continue;
    check_train_option(key, s.known_options, where);
    dists[key] = dist;
  }
  if (dists.empty())
    throw UsageError(where +
                     ": names no option to draw; add one, e.g. \"lr\": {\"log_uniform\": [1e-4, 1e-3]}");
  std::mt19937_64 rng(seed);
  std::vector<ExperimentPoint> points;
  for (long long i = 0; i < samples; ++i) {
    nlohmann::json varied = nlohmann::json::object();
    for (const auto& [key, dist] : dists.items()) varied[key] = draw(dist, where + "." + key, rng);
    points.push_back(make_point(static_cast<std::size_t>(i), s.base, varied));
  }
  return points;
}

// "rank_by": ["success_rate", ...] (metric names; each in its own direction).
std::vector<std::string> read_rank_by(const nlohmann::json& config, const std::string& file) {
  if (!config.contains("rank_by")) return kDefaultRankBy;
  const nlohmann::json& v = config["rank_by"];
  if (!v.is_array() || v.empty())
    throw UsageError(
        file +
        ": rank_by: expected a non-empty list of metric names, e.g. [\"success_rate\", \"max_norm_risk\"]");
  std::vector<std::string> keys;
  for (const nlohmann::json& k : v) {
    if (!k.is_string()) throw UsageError(file + ": rank_by: " + k.dump() + " is not a metric name");
    try {
      find_run_metric(k.get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw UsageError(file + ": rank_by: " + e.what());
    }
    keys.push_back(k.get<std::string>());
  }
  return keys;
}

// The ranking, best first.
std::vector<std::size_t> rank_points(const std::vector<PointResult>& results,
                                     const std::vector<std::string>& rank_by) {
  std::vector<std::vector<double>> rows;
  std::vector<bool> higher;
  for (const std::string& k : rank_by) higher.push_back(find_run_metric(k).higher_is_better);
  for (const PointResult& r : results) {
    std::vector<double> row;
    for (const std::string& k : rank_by) row.push_back(r.spread(k).median);
    rows.push_back(row);
  }
  return rank_rows(rows, higher);
}

// ranking.csv: rank, point, the varied options, seeds, the median of every metric.
void write_ranking_csv(const fs::path& path, const std::vector<PointResult>& results,
                       const std::vector<std::size_t>& order) {
  std::vector<std::string> keys;
  for (const PointResult& r : results)
    for (const auto& [k, v] : r.point->varied.items())
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  std::vector<std::string> header = {"rank", "point"};
  header.insert(header.end(), keys.begin(), keys.end());
  header.insert(header.end(), {"seeds", "failed"});
  for (const MetricInfo& m : run_metric_infos()) header.push_back(m.name);
  CsvWriter out(path, header);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const PointResult& r = results[order[i]];
    std::vector<CsvField> row = {i + 1, r.point->name};
    for (const std::string& k : keys) {
      const nlohmann::json& v = r.point->varied.contains(k) ? r.point->varied[k] : nlohmann::json("");
      row.emplace_back(v.is_string() ? v.get<std::string>() : v.dump());
    }
    row.insert(row.end(), {r.runs.size(), r.failures.size()});
    for (const MetricInfo& m : run_metric_infos()) {
      const double med = r.spread(m.name).median;
      row.push_back(std::isfinite(med) ? CsvField(med) : CsvField(std::nullopt));
    }
    out.write_row(row);
  }
  out.commit();
}

// The ranked markdown table.
std::string ranking_table(const std::vector<PointResult>& results, const std::vector<std::size_t>& order) {
  std::string md =
      "| rank | point | options | seeds | success rate | normalised max risk | CEI effort | eval return "
      "| final train return | episodes to 95 % | train wall s |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < order.size(); ++i) {
    const PointResult& r = results[order[i]];
    md += "| " + std::to_string(i + 1) + " | " + r.point->name + " | " + varied_text(r.point->varied) +
          " | " + std::to_string(r.runs.size()) +
          (r.failures.empty() ? "" : " (" + std::to_string(r.failures.size()) + " failed)") + " | " +
          spread_text(r.spread("success_rate")) + " | " + spread_text(r.spread("max_norm_risk")) + " | " +
          spread_text(r.spread("cei_effort")) + " | " + spread_text(r.spread("eval_return")) + " | " +
          spread_text(r.spread("final_train_return")) + " | " + spread_text(r.spread("episodes_to_95")) +
          " | " + spread_text(r.spread("train_wall_s")) + " |\n";
  }
  return md;
}

}  // namespace

int run_sweep(int argc, char** argv) {
  cxxopts::Options options(
      "salsa sweep",
      "A grid or random search over salsa train options (--config FILE, JSON; "
      "docs/sweeps.md). Every point is trained and evaluated (MODEL 7 protocol) for every "
      "seed into OUT/points/<point>/seed-<s>/; a point whose outputs exist is reused "
      "(--force reruns it). Writes runs.csv, ranking.csv and summary.md.");
  const auto command = read_experiment_command(options, argc, argv, kSweepKeys,
                                               "benchmarks/configs/sweep_openai_es.json", "out/sweep");
  if (!command) return 0;
  const ExperimentCommand& c = *command;
  const ExperimentSettings& s = c.settings;
  if (c.config.contains("grid") == c.config.contains("random"))
    throw UsageError(c.file +
                     ": give exactly one of 'grid' (every combination) or 'random' (sampled points)");
  const std::vector<ExperimentPoint> points =
      c.config.contains("grid") ? grid_points(c.config["grid"], s) : random_points(c.config["random"], s);
  const std::vector<std::string> rank_by = read_rank_by(c.config, c.file);
  check_points(points, s);
  if (c.dry_run) {
    print_dry_run(points, s.seeds.size(), "points");
    return 0;
  }
  OutputFolder folder(c.common.out, "salsa sweep");
  folder.commit();  // finished runs are results: a later failure keeps them (rerun to continue)
  int exit_code = 0;
  const std::vector<PointResult> results =
      run_points(points, s, c.common.out, "points", c.common.threads, c.force, "sweep", exit_code);
  if (!mpi::is_root()) return 0;  // the other ranks ran their share; rank 0 writes
  const std::vector<std::size_t> order = rank_points(results, rank_by);
  write_ranking_csv(c.common.out / "ranking.csv", results, order);
  std::string by;
  for (const std::string& k : rank_by) by += (by.empty() ? "" : ", ") + k;
  const std::string table = ranking_table(results, order);
  return finish_experiment(
      c, "sweep",
      experiment_summary_head("Sweep", c) + "Ranked by " + by +
          " (medians across seeds; median [q25, q75] shown).\n\n" + table +
          "\nPer run: runs.csv; per point: ranking.csv; each run's files: points/<point>/seed-<s>/.\n",
      table, exit_code);
}

}  // namespace salsa::cli
