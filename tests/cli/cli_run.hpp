// Runs the `salsa` binary for end-to-end tests and captures what it printed.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <sys/wait.h>

#include <doctest/doctest.h>

namespace salsa::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh, empty scratch folder for one test.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(SALSA_TEST_TMP) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Runs `salsa ARGS` with stdout and stderr captured to files in `dir`.
inline CommandResult run_salsa(const std::string& args, const std::filesystem::path& dir) {
  const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = std::string("'") + SALSA_BINARY + "' " + args + " >'" + out.string() + "' 2>'" +
                          err.string() + "' </dev/null";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

// Sets the environment variable `name` to `value` while alive (the salsa
// processes a test starts inherit it), then unsets it.
class ScopedEnv {
 public:
  ScopedEnv(std::string name, const std::string& value) : name_(std::move(name)) {
    setenv(name_.c_str(), value.c_str(), 1);
  }
  ~ScopedEnv() { unsetenv(name_.c_str()); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
};

// The files a run writes whose bytes are its results (config.json aside: it records --threads).
inline constexpr const char* kEpisodeResultFiles[] = {"episodes.csv", "traces.csv", "summary.md",
                                                      "trace_detail.bin"};

// Runs `salsa COMMON --threads 1` into DIR/whole, then with SALSA_EPISODE_CHUNK=3
// on 1 and 2 threads into DIR/chunks_t1 and DIR/chunks_t2, and checks that every
// result file has the whole run's bytes (config.json too at 1 thread).
inline void check_chunks_match_whole_run(const std::string& common, const std::filesystem::path& dir) {
  const auto whole = run_salsa(common + "--threads 1 --out '" + (dir / "whole").string() + "'", dir);
  INFO(whole.err);
  REQUIRE(whole.exit_code == 0);
  const ScopedEnv chunk("SALSA_EPISODE_CHUNK", "3");
  for (const char* threads : {"1", "2"}) {
    const std::filesystem::path out = dir / (std::string("chunks_t") + threads);
    const auto r = run_salsa(common + "--threads " + threads + " --out '" + out.string() + "'", dir);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    for (const char* f : kEpisodeResultFiles) {
      INFO(f << ", threads " << threads);
      const std::string expected = read_file(dir / "whole" / f);
      CHECK(expected.size() > 100);
      CHECK(read_file(out / f) == expected);
    }
  }
  CHECK(read_file(dir / "chunks_t1" / "config.json") == read_file(dir / "whole" / "config.json"));
}

// Number of lines of text that are not empty.
inline int line_count(const std::string& s) {
  int n = 0;
  std::istringstream in(s);
  for (std::string line; std::getline(in, line);) n += line.empty() ? 0 : 1;
  return n;
}

// Runs `salsa ARGS` expecting a refusal of bad input: exit code 2 and one
// line on stderr that contains `expected`.
inline void check_refused(const std::string& args, const std::string& expected,
                          const std::filesystem::path& dir) {
  const CommandResult r = run_salsa(args, dir);
  INFO(args << " -> " << r.err);
  CHECK(r.exit_code == 2);
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find(expected) != std::string::npos);
}

}  // namespace salsa::test
