// Runs of "train, then evaluate the final policy" made in-process through the
// commands themselves (run_train, run_evaluate): the building block of
// salsa-bench, `salsa sweep` and `salsa ablate` (docs/sweeps.md). A finished
// run leaves run.json in its folder and is reused, not repeated, unless forced.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "salsa/eval/result_files.hpp"  // write_text, write_json
#include "salsa/eval/run_metrics.hpp"

namespace salsa::cli {

// One run: `salsa train TRAIN_ARGS --seed S --threads T --out DIR/train`, then
// `salsa evaluate --robot policy --policy DIR/train/policy.bin --episodes K
// --seed EVAL_SEED --out DIR/eval`.
struct RunSpec {
  std::string label;                    // what the run is (trainer, point or variant name)
  std::vector<std::string> train_args;  // train options, without --seed, --threads, --out
  std::uint64_t seed = 1;               // [-] training seed
  std::filesystem::path dir;            // run folder: train/, eval/, run.json
  int eval_episodes = 200;              // [-] evaluation episodes (MODEL 7: 200)
  std::uint64_t eval_seed = 1;          // [-] evaluation seed (the same worlds for every run)
  int threads = 0;                      // [-] OpenMP threads; 0: all cores
  bool traces = false;                  // [-] also write eval/traces.csv
};

// What a run gave.
struct RunOutcome {
  RunMetrics metrics;      // from train/curve.csv and eval/episodes.csv
  double eval_wall_s = 0;  // [s] wall time of the evaluation
  bool reused = false;     // [-] true: run.json existed and matched, nothing was run
  int exit_code = 0;       // [-] 0, or 130 / 143 when training was interrupted (SIGINT / SIGTERM)
};

// Where and how the runs go.
struct RunContext {
  bool force = false;            // [-] rerun runs whose run.json exists
  double success_target = 0.95;  // [-] success rate for "episodes to target"
};

// Runs the spec (or reuses its run.json), printing what it does on stderr. An
// unfinished training in DIR/train is continued with --resume. Throws
// UsageError when a bad option reaches train or evaluate (message prefixed by
// the label and seed), or when run.json was made by other options.
RunOutcome run_or_reuse(const RunSpec& spec, const RunContext& context);

// Under mpirun with R > 1: runs every spec before the caller's own pass, the
// ranks taking them first come first served (mpi::for_each_dynamic), each run
// by one rank as one process would run it (its folder, its run.json). The
// caller's pass then finds them done (rank 0, one rank of one, without
// --force) and reads their files, so its outputs are those of one process; a
// run that failed here fails again there and is reported there. Returns false
// on the ranks other than 0, which must then stop (rank 0 alone writes); with
// one rank it does nothing and returns true. Collective: every rank calls it.
bool run_specs_on_ranks(const std::vector<RunSpec>& specs, const RunContext& context);

// Throws UsageError naming `where` when `name` is not a `salsa train` option
// or is one the experiment sets itself (seed, threads, out, resume, help).
void check_train_option(const std::string& name, const std::vector<std::string>& known,
                        const std::string& where);

// The command line as a shell would need it ('quoted' where needed).
std::string shell_join(const std::vector<std::string>& argv);

// argv[0..argc) as strings.
std::vector<std::string> argv_strings(int argc, char** argv);

// A file name made of [A-Za-z0-9._=+@-] (anything else becomes '_').
std::string safe_name(const std::string& text);

// The metrics as a JSON object (NaN as null) and back.
nlohmann::json to_json(const RunMetrics& m);
RunMetrics metrics_from_json(const nlohmann::json& j);

// A number for a markdown table ("-" for NaN), with `digits` significant digits.
std::string format_number(double value, int digits = 3);

}  // namespace salsa::cli
