#include "experiment_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "salsa/core/mpi.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/eval/result_files.hpp"

namespace salsa::cli {

namespace {

namespace fs = std::filesystem;

// 1-based line and column of byte offset `pos` (nlohmann counts bytes read, 1-based).
std::pair<int, int> line_column(const std::string& text, std::size_t pos) {
  int line = 1, column = 1;
  for (std::size_t i = 0; i + 1 < pos && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

// A non-negative integer field; UsageError naming it otherwise.
std::uint64_t read_count(const nlohmann::json& v, const std::string& where) {
  if (!v.is_number_integer() || v.get<long long>() < 0)
    throw UsageError(where + ": expected a whole number >= 0, got " + v.dump());
  return v.get<std::uint64_t>();
}

// "seeds": [1, 2, 3] or a count N (1..N).
std::vector<std::uint64_t> read_seeds(const nlohmann::json& v, const std::string& where) {
  std::vector<std::uint64_t> seeds;
  if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i)
      seeds.push_back(read_count(v[i], where + "[" + std::to_string(i) + "]"));
    if (seeds.empty())
      throw UsageError(where + ": is empty; list at least one seed, e.g. [1, 2, 3], or give a count");
    for (std::size_t i = 0; i < seeds.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (seeds[i] == seeds[j])
          throw UsageError(where + ": seed " + std::to_string(seeds[i]) + " is listed twice");
    return seeds;
  }
  const std::uint64_t count = read_count(v, where);
  if (count == 0) throw UsageError(where + ": 0 seeds; give a count >= 1 or a list such as [1, 2, 3]");
  check_experiment_size(1, static_cast<double>(count), where, "give fewer seeds");
  for (std::uint64_t s = 1; s <= count; ++s) seeds.push_back(s);
  return seeds;
}

// The text of one runs.csv cell of a varied option.
std::string cell_text(const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

// Writes OUT/runs.csv: one row per point and seed.
void write_runs_csv(const fs::path& path, const std::vector<PointResult>& results) {
  std::vector<std::string> keys;
  for (const PointResult& r : results)
    for (const auto& [k, v] : r.point->varied.items())
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  std::vector<std::string> header = {"point", "seed"};
  header.insert(header.end(), keys.begin(), keys.end());
  for (const MetricInfo& m : run_metric_infos()) header.push_back(m.name);
  header.push_back("eval_wall_s");
  CsvWriter out(path, header);
  for (const PointResult& r : results) {
    for (std::size_t i = 0; i < r.runs.size(); ++i) {
      std::vector<CsvField> row = {r.point->name, r.seeds[i]};
      for (const std::string& k : keys)
        row.emplace_back(r.point->varied.contains(k) ? cell_text(r.point->varied[k]) : std::string());
      for (const MetricInfo& m : run_metric_infos()) {
        const double v = r.runs[i].metrics.*(m.field);
        row.push_back(std::isfinite(v) ? CsvField(v) : CsvField(std::nullopt));
      }
      row.emplace_back(r.runs[i].eval_wall_s);
      out.write_row(row);
    }
  }
  out.commit();
}

}  // namespace

nlohmann::json read_config_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("--config " + path.string() + ": cannot be read (does the file exist?)");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  nlohmann::json config;
  try {
    config = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const auto [line, column] = line_column(text, e.byte);
    std::string detail = e.what();
    if (const auto p = detail.find(": syntax error"); p != std::string::npos) detail = detail.substr(p + 2);
    throw UsageError(path.string() + ": malformed JSON at line " + std::to_string(line) + ", column " +
                     std::to_string(column) + ": " + detail);
  }
  if (!config.is_object())
    throw UsageError(path.string() + ": the top level must be a JSON object {...}, not " +
                     std::string(config.type_name()));
  return config;
}

void check_keys(const nlohmann::json& object, const std::vector<std::string>& valid,
                const std::string& where) {
  for (const auto& [key, value] : object.items()) {
    if (std::find(valid.begin(), valid.end(), key) != valid.end()) continue;
    std::string list;
    for (const std::string& v : valid) list += (list.empty() ? "" : ", ") + v;
    throw UsageError(where + ": key '" + key + "' is unknown; valid keys: " + list);
  }
}

std::string option_text(const nlohmann::json& v, const std::string& where) {
  if (v.is_string()) {
    if (v.get<std::string>().empty())
      throw UsageError(where + ": is an empty string; give a value or remove it");
    return v.get<std::string>();
  }
  if (v.is_number_integer()) return v.dump();
  if (v.is_number_float()) return CsvField(v.get<double>()).text();
  if (v.is_boolean()) return "";
  if (v.is_array() || v.is_object()) {
    std::string out;
    for (const auto& [k, item] : v.items()) {
      if (item.is_array() || item.is_object() || item.is_boolean() || item.is_null())
        throw UsageError(where + ": " + v.dump() + " nests a " + item.type_name() +
                         "; use numbers or strings, e.g. [64, 64] or {\"collision\": 0}");
      if (!out.empty()) out += ',';
      if (v.is_object()) out.append(k).append("=");
      out += option_text(item, where);
    }
    if (out.empty()) throw UsageError(where + ": is empty; give a value or remove it");
    return out;
  }
  throw UsageError(where + ": null is not a value; give a number, a string or true, or remove the key");
}

std::vector<std::string> options_to_args(const nlohmann::json& options, const std::string& where) {
  std::vector<std::string> args;
  for (const auto& [key, value] : options.items()) {
    if (value.is_boolean() && !value.get<bool>()) continue;
    args.push_back("--" + key);
    const std::string text = option_text(value, where + "." + key);
    if (!value.is_boolean()) args.push_back(text);
  }
  return args;
}

void check_experiment_size(double points, double seeds, const std::string& where, const std::string& fix) {
  if (points * seeds <= kMaxExperimentRuns) return;
  char runs[32];
  std::snprintf(runs, sizeof runs, "%.0f", points * seeds);
  throw UsageError(where + ": " + format_number(points, 15) + " points x " + format_number(seeds, 15) +
                   " seeds = " + runs + " runs, more than the " + format_number(kMaxExperimentRuns, 15) +
                   " one experiment may hold; " + fix);
}

void check_points(const std::vector<ExperimentPoint>& points, const ExperimentSettings& s) {
  for (const ExperimentPoint& p : points) {
    std::vector<std::string> args = options_to_args(p.options, s.file + ": " + p.name);
    args.insert(args.end(), {"--seed", std::to_string(s.seeds.front())});
    try {
      check_train_args(args);
    } catch (const UsageError& e) {
      throw UsageError(s.file + ": point " + p.name + ": salsa train " + shell_join(args) + ": " + e.what() +
                       "; nothing was run");
    }
  }
}

ExperimentSettings read_settings(const nlohmann::json& config, const std::string& file) {
  ExperimentSettings s;
  s.file = file;
  if (config.contains("description") && !config["description"].is_string())
    throw UsageError(file + ": description: expected a string (one line on what the experiment is), got " +
                     std::string(config["description"].type_name()) + " " + config["description"].dump());
  s.known_options = train_option_names(builtin_trainers());
  if (config.contains("base")) {
    if (!config["base"].is_object())
      throw UsageError(
          file + ": 'base' must be an object of salsa train options, e.g. {\"trainer\": \"openai-es\"}");
    s.base = config["base"];
    for (const auto& [key, value] : s.base.items()) {
      check_train_option(key, s.known_options, file + ": base");
      option_text(value, file + ": base." + key);
    }
  }
  if (config.contains("seeds")) s.seeds = read_seeds(config["seeds"], file + ": seeds");
  if (config.contains("eval_episodes")) {
    const std::uint64_t n = read_count(config["eval_episodes"], file + ": eval_episodes");
    if (n == 0 || n > 1000000) throw UsageError(file + ": eval_episodes: must be between 1 and 1000000");
    s.eval_episodes = static_cast<int>(n);
  }
  if (config.contains("eval_seed")) s.eval_seed = read_count(config["eval_seed"], file + ": eval_seed");
  return s;
}

Spread PointResult::spread(const std::string& metric) const {
  const MetricInfo& info = find_run_metric(metric);
  std::vector<double> v;
  for (const RunOutcome& r : runs) v.push_back(r.metrics.*(info.field));
  return spread_of(v);
}

std::vector<PointResult> run_points(const std::vector<ExperimentPoint>& points, const ExperimentSettings& s,
                                    const fs::path& out, const std::string& folder, int threads, bool force,
                                    const std::string& tag, int& exit_code) {
  exit_code = 0;
  std::vector<PointResult> results(points.size());
  const std::size_t total = points.size() * s.seeds.size();
  std::size_t done = 0;
  for (std::size_t p = 0; p < points.size(); ++p) results[p].point = &points[p];
  const auto spec_of = [&](std::uint64_t seed, const ExperimentPoint& point) {
    return RunSpec{point.name,
                   options_to_args(point.options, s.file + ": " + point.name),
                   seed,
                   out / folder / safe_name(point.name) / ("seed-" + std::to_string(seed)),
                   s.eval_episodes,
                   s.eval_seed,
                   threads,
                   false};
  };
  std::vector<RunSpec> all;
  for (std::uint64_t seed : s.seeds)
    for (const ExperimentPoint& point : points) all.push_back(spec_of(seed, point));
  const bool ranks = mpi::size() > 1;
  if (!run_specs_on_ranks(all, RunContext{force, 0.95})) return results;  // rank 0 goes on alone
  std::optional<mpi::SoloScope> solo;  // rank 0 reads the runs' files as one process
  if (ranks) solo.emplace();
  force = force && !ranks;  // the runs the ranks just made are reused
  for (std::uint64_t seed : s.seeds) {
    for (std::size_t p = 0; p < points.size(); ++p) {
      const ExperimentPoint& point = points[p];
      const RunSpec spec = spec_of(seed, point);
      std::fprintf(stderr, "[%s] run %zu/%zu: %s seed %llu\n", tag.c_str(), ++done, total, point.name.c_str(),
                   static_cast<unsigned long long>(seed));
      RunOutcome outcome;
      try {
        outcome = run_or_reuse(spec, RunContext{force, 0.95});
      } catch (const UsageError&) {
        throw;
      } catch (const std::exception& e) {  // e.g. a NaN stop: the point is reported as failed
        std::fprintf(stderr, "salsa %s: run failed: %s\n", tag.c_str(), e.what());
        results[p].failures.push_back(e.what());
        continue;
      }
      if (outcome.exit_code != 0) {
        exit_code = outcome.exit_code;
        return results;
      }
      results[p].seeds.push_back(seed);
      results[p].runs.push_back(outcome);
      write_runs_csv(out / "runs.csv", results);
    }
  }
  return results;
}

std::string spread_text(const Spread& s) {
  if (s.count == 0) return "-";
  if (s.count == 1) return format_number(s.median);
  return format_number(s.median) + " [" + format_number(s.q25) + ", " + format_number(s.q75) + "]";
}

std::string varied_text(const nlohmann::json& varied) {
  std::string out;
  for (const auto& [k, v] : varied.items())
    out += (out.empty() ? "" : ", ") + k + "=" + (v.is_string() ? v.get<std::string>() : v.dump());
  return out.empty() ? "(base)" : out;
}

std::optional<ExperimentCommand> read_experiment_command(cxxopts::Options& options, int argc, char** argv,
                                                         const std::vector<std::string>& valid_keys,
                                                         const std::string& example,
                                                         const std::string& default_out) {
  // clang-format off
  options.add_options()
      ("config", "the config (JSON; docs/sweeps.md)", cxxopts::value<std::string>()->default_value(""))
      ("force", "rerun runs whose outputs exist")
      ("dry-run", "list the runs and their train options; run nothing");
  // clang-format on
  add_common_options(options, default_out);
  const auto args = parse_or_throw(options, argc, argv);
  if (args.count("help")) {
    std::cout << options.help() << "\n";
    return std::nullopt;
  }
  ExperimentCommand c;
  c.common = read_common(args);
  c.file = args["config"].as<std::string>();
  if (c.file.empty()) throw UsageError("--config: name the JSON file, e.g. " + example);
  c.config = read_config_file(c.file);
  check_keys(c.config, valid_keys, c.file);
  c.settings = read_settings(c.config, c.file);
  c.force = args.count("force") > 0;
  c.dry_run = args.count("dry-run") > 0;
  c.command_line = "salsa " + shell_join(argv_strings(argc, argv));
  return c;
}

void print_dry_run(const std::vector<ExperimentPoint>& points, std::size_t seeds, const std::string& what) {
  for (const ExperimentPoint& p : points)
    std::printf("%s: salsa train %s\n", p.name.c_str(),
                shell_join(options_to_args(p.options, p.name)).c_str());
  std::printf("%zu %s x %zu seeds\n", points.size(), what.c_str(), seeds);
}

std::string experiment_summary_head(const std::string& title, const ExperimentCommand& c) {
  const ExperimentSettings& s = c.settings;
  return "# " + title + " " + c.file + "\n\n" + c.config.value("description", std::string()) +
         "\n\nCommand:\n\n    " + c.command_line + "\n\nBase options: `" +
         shell_join(options_to_args(s.base, "base")) + "`; " + std::to_string(s.eval_episodes) +
         " evaluation episodes (seed " + std::to_string(s.eval_seed) + ") per run.\n\n";
}

int finish_experiment(const ExperimentCommand& c, const std::string& name, const std::string& summary,
                      const std::string& table, int exit_code) {
  write_text(c.common.out / "summary.md", summary);
  if (exit_code != 0) {
    std::fprintf(stderr,
                 "salsa %s: interrupted; rerun the same command to continue (finished runs are reused)\n",
                 name.c_str());
    return exit_code;
  }
  std::printf("%s\nwrote %s\n", table.c_str(), (c.common.out / "summary.md").string().c_str());
  return 0;
}

}  // namespace salsa::cli
