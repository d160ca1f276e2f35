// The JSON config files of `salsa sweep` and `salsa ablate` (docs/sweeps.md):
// reading with positions in the error messages, the fields both share
// (base, seeds, eval_episodes, eval_seed), train options as JSON values, and
// the loop that runs every point for every seed and writes runs.csv.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <cxxopts.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "experiment.hpp"

namespace salsa::cli {

// The parsed file; UsageError "FILE: malformed JSON at line L, column C: ..."
// or "FILE: cannot be read" otherwise. The top level must be an object.
nlohmann::json read_config_file(const std::filesystem::path& path);

// Throws UsageError naming the file and listing `valid` when `config` has a
// key outside it.
void check_keys(const nlohmann::json& object, const std::vector<std::string>& valid,
                const std::string& where);

// The fields shared by sweep and ablate.
struct ExperimentSettings {
  std::string file;                                // the config file (for messages and summary.md)
  nlohmann::json base = nlohmann::json::object();  // train options every point starts from
  std::vector<std::uint64_t> seeds = {1};          // [-] training seeds ("seeds": [1, 2] or a count)
  int eval_episodes = 200;                         // [-] evaluation episodes (MODEL 7: 200)
  std::uint64_t eval_seed = 1;                     // [-] evaluation seed
  std::vector<std::string> known_options;          // `salsa train` option names
};

// [-] most runs (points x seeds) one sweep or ablation may hold: the work limit
// checked before any point is built.
inline constexpr double kMaxExperimentRuns = 10000;

// Throws UsageError "FILE: WHAT: N points x S seeds = R runs, more than ..."
// when points x seeds exceeds kMaxExperimentRuns.
void check_experiment_size(double points, double seeds, const std::string& where, const std::string& fix);

// Reads base, seeds, eval_episodes, eval_seed; checks base's keys and values.
ExperimentSettings read_settings(const nlohmann::json& config, const std::string& file);

// A train option value as its command-line text: a string as is, a number
// (shortest text), an array joined by ',' ([64, 64] -> "64,64"), an object as
// k=v pairs ({"collision": 0} -> "collision=0"); true = a flag without value.
// Throws UsageError naming `where` for null, false-y oddities or nesting.
std::string option_text(const nlohmann::json& value, const std::string& where);

// A train option object (key -> value) as argv words; false drops the flag.
std::vector<std::string> options_to_args(const nlohmann::json& options, const std::string& where);

// One configuration to train and evaluate for every seed.
struct ExperimentPoint {
  std::string name;        // folder name and table label
  nlohmann::json options;  // train options (base merged with the point's own)
  nlohmann::json varied;   // what differs from base (shown in the tables)
};

// Checks every point's train options as `salsa train` would (check_train_args)
// before the first run; UsageError naming the file and the point.
void check_points(const std::vector<ExperimentPoint>& points, const ExperimentSettings& s);

// One point's runs, one per seed (seeds that failed are missing).
struct PointResult {
  const ExperimentPoint* point = nullptr;
  std::vector<std::uint64_t> seeds;
  std::vector<RunOutcome> runs;
  std::vector<std::string> failures;  // messages of failed runs

  // The spread across seeds of a metric.
  Spread spread(const std::string& metric) const;
};

// Runs every point for every seed into OUT/FOLDER/<point>/seed-<s>/ (reusing
// finished runs unless `force`), rewriting OUT/runs.csv after each run.
// Returns 130 in `exit_code` when interrupted.
std::vector<PointResult> run_points(const std::vector<ExperimentPoint>& points, const ExperimentSettings& s,
                                    const std::filesystem::path& out, const std::string& folder, int threads,
                                    bool force, const std::string& tag, int& exit_code);

// "0.95 [0.9, 1]": median [q25, q75] (one value alone without brackets; "-" for none).
std::string spread_text(const Spread& s);

// "sigma=0.05, population=40" from a varied-options object.
std::string varied_text(const nlohmann::json& varied);

// What `salsa sweep` and `salsa ablate` read from their command line and config.
struct ExperimentCommand {
  CommonArgs common;
  std::string file;             // the config path
  nlohmann::json config;        // checked against the command's keys
  ExperimentSettings settings;  // base, seeds, evaluation
  bool force = false;           // rerun finished runs
  bool dry_run = false;         // list, run nothing
  std::string command_line;     // "salsa sweep --config ...", for summary.md
};

// Adds --config, --force, --dry-run and the common options to `options`,
// parses argv, and reads and checks the config (its keys against
// `valid_keys`). Returns nullopt after printing --help. `example` names a
// config file for the error without --config.
std::optional<ExperimentCommand> read_experiment_command(cxxopts::Options& options, int argc, char** argv,
                                                         const std::vector<std::string>& valid_keys,
                                                         const std::string& example,
                                                         const std::string& default_out);

// --dry-run: one line per point with its train options, then "N <what> x S seeds".
void print_dry_run(const std::vector<ExperimentPoint>& points, std::size_t seeds, const std::string& what);

// summary.md's opening: title, description, command, base options and the evaluation.
std::string experiment_summary_head(const std::string& title, const ExperimentCommand& c);

// Writes OUT/summary.md (head + body) and ends the command: 130 with a
// message when interrupted, else prints the table and returns 0.
int finish_experiment(const ExperimentCommand& c, const std::string& name, const std::string& summary,
                      const std::string& table, int exit_code);

}  // namespace salsa::cli
