// Pieces every `salsa` command shares: common options, the output folder,
// progress on stderr, and how errors reach the user.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <cxxopts.hpp>

#include "salsa/agents/cei_params.hpp"

namespace salsa::cli {

// A user error: printed as one line on stderr, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// --seed, --threads, --out, --help.
struct CommonArgs {
  std::uint64_t seed = 1;     // [-] run seed
  int threads = 0;            // [-] OpenMP threads; 0: all cores
  std::filesystem::path out;  // output folder (created)
};

// Adds the common options; `default_out` is the --out default.
void add_common_options(cxxopts::Options& options, const std::string& default_out);

// --planner, --no-traces, --no-wall-time: shared by the commands that write episodes.
void add_episode_output_options(cxxopts::Options& options);

// The integer option `name`, which must be positive; UsageError otherwise.
int read_positive(const cxxopts::ParseResult& args, const std::string& name);

// Parses argv, turning cxxopts errors into UsageError that name the command.
cxxopts::ParseResult parse_or_throw(cxxopts::Options& options, int argc, char** argv);

// Reads the common options (validated).
CommonArgs read_common(const cxxopts::ParseResult& args);

// The replan solver named by --planner; UsageError listing the valid names.
PlannerAlgorithm parse_planner(const std::string& name);

// Creates the folder (and parents) and checks that a file can be written in
// it, before any work starts; throws UsageError naming the folder otherwise.
void prepare_out_dir(const std::filesystem::path& dir);

// Sends stdout (fd 1) to another descriptor while alive and restores it after:
// the commands that run others in-process keep the others' summaries off their
// own stdout.
class RedirectStdout {
 public:
  explicit RedirectStdout(int to_fd);
  ~RedirectStdout();
  RedirectStdout(const RedirectStdout&) = delete;
  RedirectStdout& operator=(const RedirectStdout&) = delete;

 private:
  int saved_ = -1;  // the original stdout, dup()ed; -1 when dup failed
};

// Runs a command function (run_train, run_evaluate, ...) in-process on `words`,
// words[0] being the program name, and returns its exit code.
int run_in_process(int (*command)(int, char**), std::vector<std::string> words);

// A live progress line on stderr: done/total, rate, ETA. On a terminal it
// redraws in place (at most 5 times a second); otherwise it prints a line
// every 10 % so that logs stay short.
class Progress {
 public:
  Progress(std::string label, int total);
  void update(int done, const std::string& extra = "");
  // The last line, at the count of the last update() (a run that stopped
  // early shows where it stopped, not the total).
  void finish(const std::string& extra = "");

 private:
  void print(int done, const std::string& extra, bool final_line);
  std::string label_;
  int total_;
  bool tty_;
  int last_decile_ = -1;
  int done_ = 0;  // [-] the count of the last update()
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace salsa::cli
