// Pieces every `salsa` command shares: common options, the output folder,
// progress on stderr, and how errors reach the user.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <cxxopts.hpp>
#include <nlohmann/json.hpp>

#include "salsa/agents/cei_params.hpp"
#include "salsa/core/format.hpp"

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

// [-] --threads may ask for at most this many threads per core (more only slows
// a run down, and tens of thousands crash OpenMP's thread creation).
inline constexpr int kMaxThreadsPerCore = 4;

// [-] cores this process may run on (its CPU affinity mask; at least 1).
int available_cores();

// Throws UsageError unless 0 <= threads <= kMaxThreadsPerCore x available_cores().
void check_threads(int threads);

// [B] the memory a command may plan to use: this machine's physical memory. The
// one limit of every size estimate (episode records, networks, experiments).
double memory_limit_bytes();

// "1.5 GB": bytes for a message.

// Throws UsageError "WHAT: needs about X (HOW), more than the Y of memory of
// this machine; FIX" when `bytes` exceeds memory_limit_bytes(): called before
// the allocation it estimates.
void check_memory(const std::string& what, double bytes, const std::string& how, const std::string& fix);

// [B] upper estimate of what one episode holds in memory until its files are
// written: its record, a solver timing per step and CEI agent, and with
// `traces` a trace row per step and agent (two agents, `max_steps` steps).
double episode_memory_bytes(int max_steps, bool traces);

// Adds the common options; `default_out` is the --out default.
void add_common_options(cxxopts::Options& options, const std::string& default_out);

// --planner, --no-traces, --no-wall-time: shared by the commands that write episodes.
void add_episode_output_options(cxxopts::Options& options);

// The integer option `name`, which must be positive; UsageError otherwise.
int read_positive(const cxxopts::ParseResult& args, const std::string& name);

// Parses argv, turning cxxopts errors into UsageError that name the command. A
// word that is no option ("salsa train extra") and an option given twice
// ("--episodes 20 --episodes 40") are refused too, except the options named in
// `repeatable` (positional lists such as stats' folders).
cxxopts::ParseResult parse_or_throw(cxxopts::Options& options, int argc, char** argv,
                                    const std::set<std::string>& repeatable = {});

// Reads the common options (validated).
CommonArgs read_common(const cxxopts::ParseResult& args);

// The replan solver named by --planner; UsageError listing the valid names.
PlannerAlgorithm parse_planner(const std::string& name);

// Creates the folder (and parents) and checks that a file can be written in
// it, before any work starts; throws UsageError naming the folder otherwise.
void prepare_out_dir(const std::filesystem::path& dir);

// The output folder of one command, from creation to the end of the command:
// - created (prepare_out_dir) and locked with flock(2) on DIR/.salsa-lock, which
//   holds the PID of the holder: a second salsa process writing the same folder
//   is refused with a message naming that PID (nested commands write their own
//   subfolders);
// - the output set may be written into staging() and moved into place by
//   commit(), so that a failed run (disk full, an exception) leaves DIR as it was;
// - without commit(), the destructor removes the staging folder, every entry
//   this command added to DIR, and DIR itself when the command created it.
// The lock is released (and DIR/.salsa-lock removed) by the destructor.
// Under mpirun with R > 1, only rank 0 writes: on the other ranks the object
// touches nothing (they must not write into staging()).
class OutputFolder {
 public:
  OutputFolder(std::filesystem::path dir, const std::string& command);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  // DIR/.salsa-partial-PID (created on the first call), to write the output set into.
  const std::filesystem::path& staging();
  // Moves the staged entries into DIR (replacing same-named ones) and keeps
  // everything the command wrote.
  void commit();

 private:
  std::filesystem::path dir_;
  std::filesystem::path staging_;       // empty until staging()
  std::set<std::string> before_;        // entry names of DIR before the command
  std::filesystem::path created_root_;  // the outermost folder the command created (empty: none)
  bool committed_ = false;              // commit() ran
  int lock_fd_ = -1;                    // open on DIR/.salsa-lock, flock()ed
  bool inert_ = false;                  // an MPI rank other than 0: no folder, no lock, no writes
};

// The lock file of OutputFolder (DIR/.salsa-lock).
inline constexpr const char* kLockFileName = ".salsa-lock";

// What build made this binary (config.json's "build"): build type, compiler,
// flags, CPU instruction sets. Results keep their bytes only within one build
// (docs/CONVENTIONS.md, "Reproducibility").
nlohmann::json build_json();

// Prints one warning line on stderr when the config.json next to `policy`
// records another build than this one (nothing when it records none).
void warn_if_other_build(const std::filesystem::path& policy, const std::string& command);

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
  Progress(std::string label, long total);
  void update(long done, const std::string& extra = "");
  // The last line, at the count of the last update() (a run that stopped
  // early shows where it stopped, not the total).
  void finish(const std::string& extra = "");

 private:
  void print(long done, const std::string& extra, bool final_line);
  std::string label_;
  long total_;
  bool tty_;
  int last_decile_ = -1;
  long done_ = 0;  // [-] the count of the last update()
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace salsa::cli
