#include "cli_common.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <iostream>
#include <map>
#include <sched.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <thread>
#include <unistd.h>

#include "salsa/agents/cei_ipopt.hpp"
#include "salsa/core/clock.hpp"
#include "salsa/core/build_info.hpp"
#include "salsa/core/mpi.hpp"
#include "salsa/rl/episode_record.hpp"

namespace salsa::cli {

namespace fs = std::filesystem;

int available_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  return std::max(1u, std::thread::hardware_concurrency());
}

void check_threads(int threads) {
  if (threads < 0) throw UsageError("--threads " + std::to_string(threads) + ": must be >= 0 (0: all cores)");
  const int cores = available_cores();
  if (threads > kMaxThreadsPerCore * cores)
    throw UsageError("--threads " + std::to_string(threads) + ": this machine has " + std::to_string(cores) +
                     (cores == 1 ? " core" : " cores") + "; give at most " +
                     std::to_string(kMaxThreadsPerCore * cores) + " (" + std::to_string(kMaxThreadsPerCore) +
                     " per core), or 0 for all cores");
}

double memory_limit_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 4e9;
}

double episode_memory_bytes(int max_steps, bool traces) {
  const double rows = 2.0 * std::max(max_steps, 1);
  return static_cast<double>(sizeof(EpisodeRecord)) + rows * sizeof(float) +
         (traces ? rows * static_cast<double>(sizeof(TraceRow)) : 0.0);
}

void check_memory(const std::string& what, double bytes, const std::string& how, const std::string& fix) {
  const double limit = memory_limit_bytes();
  if (bytes <= limit) return;
  throw UsageError(what + ": needs about " + format_bytes(bytes) + " of memory (" + how +
                   "), more than the " + format_bytes(limit) + " of this machine; " + fix);
}

void add_common_options(cxxopts::Options& options, const std::string& default_out) {
  options.add_options("common")("seed", "run seed; episode i draws from (seed, i)",
                                cxxopts::value<std::uint64_t>()->default_value("1"))(
      "threads", "OpenMP threads (0: all cores)", cxxopts::value<int>()->default_value("0"))(
      "out", "output folder (created)", cxxopts::value<std::string>()->default_value(default_out))(
      "h,help", "show this help");
}

void add_episode_output_options(cxxopts::Options& options) {
  options.add_options("output")("planner", "CEI replan solver: sqp, slsqp, mma, ccsaq, ipopt",
                                cxxopts::value<std::string>()->default_value("sqp"))(
      "no-traces", "do not write traces.csv")("no-wall-time",
                                              "leave wall_s empty so that runs compare byte for byte");
}

int read_positive(const cxxopts::ParseResult& args, const std::string& name) {
  const int value = args[name].as<int>();
  if (value <= 0) throw UsageError("--" + name + " " + std::to_string(value) + ": must be a positive number");
  return value;
}

cxxopts::ParseResult parse_or_throw(cxxopts::Options& options, int argc, char** argv,
                                    const std::set<std::string>& repeatable) {
  cxxopts::ParseResult result;
  try {
    result = options.parse(argc, argv);
  } catch (const cxxopts::exceptions::exception& e) {
    throw UsageError(std::string(e.what()) + " (see '" + options.program() + " --help')");
  }
  const std::string help = " (see '" + options.program() + " --help')";
  if (!result.unmatched().empty())
    throw UsageError("'" + result.unmatched().front() + "' is not an option of " + options.program() +
                     "; options start with --" + help);
  std::map<std::string, int> seen;
  for (const cxxopts::KeyValue& kv : result.arguments())
    if (repeatable.count(kv.key()) == 0 && ++seen[kv.key()] == 2)
      throw UsageError("--" + kv.key() + " is given twice; give each option once" + help);
  return result;
}

CommonArgs read_common(const cxxopts::ParseResult& args) {
  CommonArgs c;
  try {
    c.seed = args["seed"].as<std::uint64_t>();
    c.threads = args["threads"].as<int>();
    c.out = args["out"].as<std::string>();
  } catch (const cxxopts::exceptions::exception& e) {
    throw UsageError(e.what());
  }
  check_threads(c.threads);
  if (c.out.empty()) throw UsageError("--out: must name a folder");
  return c;
}

PlannerAlgorithm parse_planner(const std::string& name) {
  if (name == "slsqp") return PlannerAlgorithm::slsqp;
  if (name == "mma") return PlannerAlgorithm::mma;
  if (name == "ccsaq") return PlannerAlgorithm::ccsaq;
  if (name == "sqp") return PlannerAlgorithm::sqp;
  if (name == "ipopt") {
    if (!ipopt_available())
      throw UsageError(
          "--planner ipopt: this build has no IPOPT (install coinor-libipopt-dev, "
          "e.g. with scripts/setup.sh, then rebuild)");
    return PlannerAlgorithm::ipopt;
  }
  throw UsageError("--planner '" + name + "': unknown; valid: sqp, slsqp, mma, ccsaq, ipopt");
}

void prepare_out_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw UsageError("--out " + dir.string() + ": cannot create the folder (" + ec.message() + ")");
  if (!std::filesystem::is_directory(dir))
    throw UsageError("--out " + dir.string() + ": exists and is not a folder");
  const std::filesystem::path probe = dir / ".salsa-write-test";
  {
    std::ofstream out(probe);
    if (!out) throw UsageError("--out " + dir.string() + ": folder is not writable");
  }
  std::filesystem::remove(probe, ec);
}

// ---- OutputFolder -------------------------------------------------------------

namespace {

// The names in `dir` (empty when it does not exist).
std::set<std::string> entry_names(const fs::path& dir) {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.insert(e.path().filename().string());
  return names;
}

// "PID 123, salsa train" from a lock file's text ("123 salsa train\n"); "PID unknown" when empty.
std::string holder_text(const fs::path& lock) {
  std::ifstream in(lock);
  std::string pid, command;
  in >> pid;
  std::getline(in, command);
  if (pid.empty()) return "PID unknown";
  if (!command.empty() && command.front() == ' ') command.erase(0, 1);
  return "PID " + pid + (command.empty() ? "" : ", " + command);
}

// Opens and flock()s DIR/.salsa-lock (retrying when the file was replaced while
// waiting); the descriptor, or UsageError naming the holder.
int lock_folder(const fs::path& dir, const std::string& command) {
  const fs::path path = dir / kLockFileName;
  for (int attempt = 0; attempt < 16; ++attempt) {
    const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw UsageError("--out " + dir.string() + ": cannot create the lock file " + path.string() + " (" +
                       std::strerror(errno) + ")");
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      close(fd);
      if (err != EWOULDBLOCK)
        throw UsageError("--out " + dir.string() + ": cannot lock " + path.string() + " (" +
                         std::strerror(err) + ")");
      throw UsageError("--out " + dir.string() + " is in use by another salsa process (" + holder_text(path) +
                       "); wait for it to end or choose another --out");
    }
    struct stat held {
    }, now{};
    if (fstat(fd, &held) == 0 && stat(path.c_str(), &now) == 0 && held.st_ino == now.st_ino) {
      const std::string text = std::to_string(getpid()) + " " + command + "\n";
      // The PID is for the refusal message only: the lock holds without it.
      const bool noted = ftruncate(fd, 0) == 0 && write(fd, text.data(), text.size()) > 0;
      static_cast<void>(noted);
      return fd;
    }
    close(fd);  // the holder removed the file as we locked it: lock the new one
  }
  throw UsageError("--out " + dir.string() + ": the lock file " + path.string() + " keeps changing; retry");
}

// True for the names OutputFolder itself makes (the lock file, staging folders).
bool is_own_entry(const std::string& name) {
  return name == kLockFileName || name.rfind(".salsa-partial-", 0) == 0;
}

// Removes `dir` and then its parents up to `root` while they are empty.
void remove_created(const fs::path& dir, const fs::path& root) {
  if (root.empty()) return;
  std::error_code ec;
  for (fs::path p = dir; !p.empty(); p = p.parent_path())
    if (!fs::remove(p, ec) || p == root) break;  // not empty, or the outermost one: stop
}

}  // namespace

OutputFolder::OutputFolder(fs::path dir, const std::string& command) : dir_(std::move(dir)) {
  inert_ = !mpi::is_root();
  if (inert_) return;
  for (fs::path p = dir_; !p.empty() && !fs::exists(p); p = p.parent_path()) created_root_ = p;
  prepare_out_dir(dir_);
  try {
    lock_fd_ = lock_folder(dir_, command);
  } catch (...) {
    remove_created(dir_, created_root_);
    throw;
  }
  before_ = entry_names(dir_);
  std::error_code ec;
  for (const std::string& name : before_)  // staging folders of runs that died (we hold the lock)
    if (name.rfind(".salsa-partial-", 0) == 0) fs::remove_all(dir_ / name, ec);
}

const fs::path& OutputFolder::staging() {
  if (staging_.empty() && inert_) staging_ = dir_ / (".salsa-partial-rank-" + std::to_string(mpi::rank()));
  if (staging_.empty()) {
    staging_ = dir_ / (".salsa-partial-" + std::to_string(getpid()));
    fs::remove_all(staging_);
    fs::create_directory(staging_);
  }
  return staging_;
}

void OutputFolder::commit() {
  if (!staging_.empty() && !inert_) {
    for (const auto& e : fs::directory_iterator(staging_)) {
      const fs::path target = dir_ / e.path().filename();
      if (fs::is_directory(target) && !fs::is_symlink(target)) fs::remove_all(target);
      fs::rename(e.path(), target);
    }
    fs::remove(staging_);
    staging_.clear();
  }
  committed_ = true;
}

OutputFolder::~OutputFolder() {
  if (inert_) return;
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);
  if (!committed_)
    for (const std::string& name : entry_names(dir_))
      if (before_.count(name) == 0 && !is_own_entry(name)) fs::remove_all(dir_ / name, ec);
  fs::remove(dir_ / kLockFileName, ec);
  if (lock_fd_ >= 0) close(lock_fd_);
  if (!committed_) remove_created(dir_, created_root_);  // only the empty folders it made
}

// ---- the build -----------------------------------------------------------------

nlohmann::json build_json() {
  const BuildInfo b = this_build();
  return {{"type", b.build_type}, {"compiler", b.compiler}, {"flags", b.flags}, {"cpu_isa", b.cpu_isa}};
}

void warn_if_other_build(const fs::path& policy, const std::string& command) {
  const fs::path config = policy.parent_path() / "config.json";
  nlohmann::json saved;
  try {
    std::ifstream in(config);
    if (!in) return;
    saved = nlohmann::json::parse(in).value("build", nlohmann::json());
  } catch (const std::exception&) {
    return;  // no readable record: nothing to compare
  }
  const nlohmann::json now = build_json();
  if (!saved.is_object() || saved == now) return;
  auto brief = [](const nlohmann::json& b) {
    std::string out;
    for (const char* key : {"type", "compiler", "flags", "cpu_isa"})
      out += (out.empty() ? "" : ", ") +
             (b.contains(key) && b[key].is_string() ? b[key].get<std::string>() : "?");
    return out;
  };
  std::fprintf(stderr,
               "salsa %s: warning: %s was made by another build (%s) than this one (%s); results agree byte "
               "for byte only within one build (docs/CONVENTIONS.md, Reproducibility)\n",
               command.c_str(), policy.string().c_str(), brief(saved).c_str(), brief(now).c_str());
}

RedirectStdout::RedirectStdout(int to_fd) {
  std::cout.flush();
  std::fflush(stdout);
  saved_ = dup(STDOUT_FILENO);
  if (saved_ >= 0) dup2(to_fd, STDOUT_FILENO);
}

RedirectStdout::~RedirectStdout() {
  std::cout.flush();
  std::fflush(stdout);
  if (saved_ >= 0) {
    dup2(saved_, STDOUT_FILENO);
    close(saved_);
  }
}

int run_in_process(int (*command)(int, char**), std::vector<std::string> words) {
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  return command(static_cast<int>(words.size()), argv.data());
}

Progress::Progress(std::string label, long total)
    : label_(std::move(label)),
      total_(total),
      tty_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void Progress::update(long done, const std::string& extra) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_ < std::chrono::milliseconds(200) && done < total_) return;
    last_ = now;
    print(done, extra, false);
  } else {
    const int decile = total_ > 0 ? static_cast<int>((10.0 * static_cast<double>(done)) / total_) : 10;
    if (decile == last_decile_) return;
    last_decile_ = decile;
    print(done, extra, true);
  }
}

void Progress::finish(const std::string& extra) {
  if (tty_) {
    print(done_, extra, false);
    std::fputc('\n', stderr);
  } else if (last_decile_ != 10) {
    print(done_, extra, true);
  }
  std::fflush(stderr);
}

void Progress::print(long done, const std::string& extra, bool final_line) {
  const double elapsed = seconds_since(start_);
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(std::max(0L, total_ - done)) / rate : 0.0;
  std::fprintf(stderr, "%s[%s] %ld/%ld  %.1f/s  elapsed %.0f s  ETA %.0f s%s%s%s", tty_ ? "\r" : "",
               label_.c_str(), done, total_, rate, elapsed, eta, extra.empty() ? "" : "  ", extra.c_str(),
               tty_ ? "\033[K" : "");
  if (final_line) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace salsa::cli
