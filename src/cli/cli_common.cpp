#include "cli_common.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <unistd.h>

#include "salsa/agents/cei_ipopt.hpp"

namespace salsa::cli {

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

cxxopts::ParseResult parse_or_throw(cxxopts::Options& options, int argc, char** argv) {
  try {
    return options.parse(argc, argv);
  } catch (const cxxopts::exceptions::exception& e) {
    throw UsageError(std::string(e.what()) + " (see '" + options.program() + " --help')");
  }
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
  if (c.threads < 0)
    throw UsageError("--threads " + std::to_string(c.threads) + ": must be >= 0 (0: all cores)");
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

Progress::Progress(std::string label, int total)
    : label_(std::move(label)),
      total_(total),
      tty_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void Progress::update(int done, const std::string& extra) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_ < std::chrono::milliseconds(200) && done < total_) return;
    last_ = now;
    print(done, extra, false);
  } else {
    const int decile = total_ > 0 ? (10 * done) / total_ : 10;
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

void Progress::print(int done, const std::string& extra, bool final_line) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - done) / rate : 0.0;
  std::fprintf(stderr, "%s[%s] %d/%d  %.1f/s  elapsed %.0f s  ETA %.0f s%s%s%s", tty_ ? "\r" : "",
               label_.c_str(), done, total_, rate, elapsed, eta, extra.empty() ? "" : "  ", extra.c_str(),
               tty_ ? "\033[K" : "");
  if (final_line) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace salsa::cli
