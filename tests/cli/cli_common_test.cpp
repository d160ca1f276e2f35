// What every `salsa` command shares (src/cli/cli_common.cpp), tested in-process:
// common options, usage errors, the planner names, the output folder, stdout
// redirection, in-process commands and the progress line.
#include "cli_common.hpp"

#include <doctest/doctest.h>

#include "salsa/agents/cei_ipopt.hpp"
#include "test_util.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace salsa;
using namespace salsa::cli;
namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Parses `words` (words[0] the program) with the common options and --episodes.
cxxopts::ParseResult parse(cxxopts::Options& options, std::vector<std::string> words) {
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  return parse_or_throw(options, static_cast<int>(argv.size()), argv.data());
}

cxxopts::Options test_options() {
  cxxopts::Options options("salsa-test", "test");
  add_common_options(options, "out/default");
  // clang-format off
  options.add_options()("episodes", "episodes", cxxopts::value<int>()->default_value("5"));
  // clang-format on
  return options;
}

// Sends stderr (fd 2) to a file while alive, so that it is not a terminal.
class CaptureStderr {
 public:
  explicit CaptureStderr(const fs::path& file) : file_(file) {
    std::fflush(stderr);
    saved_ = dup(STDERR_FILENO);
    std::FILE* f = std::fopen(file.c_str(), "w");
    dup2(fileno(f), STDERR_FILENO);
    std::fclose(f);
  }
  ~CaptureStderr() {
    std::fflush(stderr);
    dup2(saved_, STDERR_FILENO);
    close(saved_);
  }
  std::string text() const {
    std::fflush(stderr);
    return read_text(file_);
  }

 private:
  fs::path file_;
  int saved_ = -1;
};

// What the command of run_in_process's test saw.
std::vector<std::string> g_seen_words;  // the argv words
bool g_argv_terminated = false;         // argv[argc] == nullptr

int record_words(int argc, char** argv) {
  g_seen_words.assign(argv, argv + argc);
  g_argv_terminated = argv[argc] == nullptr;
  return argc + 40;
}

}  // namespace

TEST_CASE("common options: defaults, and values read back") {
  cxxopts::Options options = test_options();
  const CommonArgs d = read_common(parse(options, {"salsa-test"}));
  CHECK(d.seed == 1);
  CHECK(d.threads == 0);
  CHECK(d.out == fs::path("out/default"));
  cxxopts::Options again = test_options();
  const CommonArgs c = read_common(
      parse(again, {"salsa-test", "--seed", "18446744073709551615", "--threads", "3", "--out", "x/y"}));
  CHECK(c.seed == 18446744073709551615ULL);  // the whole uint64 range
  CHECK(c.threads == 3);
  CHECK(c.out == fs::path("x/y"));
}

TEST_CASE("common options: bad values are usage errors naming the option") {
  cxxopts::Options a = test_options();
  CHECK(test::message_of<UsageError>([&] {
          read_common(parse(a, {"salsa-test", "--threads", "-1"}));
        }) == "--threads -1: must be >= 0 (0: all cores)");
  cxxopts::Options b = test_options();
  CHECK(test::message_of<UsageError>([&] {
          read_common(parse(b, {"salsa-test", "--out", ""}));
        }) == "--out: must name a folder");
  cxxopts::Options c = test_options();
  const std::string unknown = test::message_of<UsageError>([&] { parse(c, {"salsa-test", "--sede", "3"}); });
  CHECK(unknown.find("sede") != std::string::npos);
  CHECK(unknown.find("(see 'salsa-test --help')") != std::string::npos);
  cxxopts::Options d = test_options();
  CHECK(test::message_of<UsageError>([&] {
          read_common(parse(d, {"salsa-test", "--seed", "many"}));
        }).find("many") != std::string::npos);
}

TEST_CASE("read_positive: > 0 passes, 0 and negatives name the option") {
  cxxopts::Options a = test_options();
  CHECK(read_positive(parse(a, {"salsa-test", "--episodes", "7"}), "episodes") == 7);
  cxxopts::Options b = test_options();
  CHECK(test::message_of<UsageError>([&] {
          read_positive(parse(b, {"salsa-test", "--episodes", "0"}), "episodes");
        }) == "--episodes 0: must be a positive number");
  cxxopts::Options c = test_options();
  CHECK(test::message_of<UsageError>([&] {
          read_positive(parse(c, {"salsa-test", "--episodes", "-4"}), "episodes");
        }) == "--episodes -4: must be a positive number");
}

TEST_CASE("episode output options: --planner defaults to sqp, the flags are off unless given") {
  cxxopts::Options options("salsa-test", "test");
  add_episode_output_options(options);
  const auto d = parse(options, {"salsa-test"});
  CHECK(d["planner"].as<std::string>() == "sqp");
  CHECK(d.count("no-traces") == 0);
  cxxopts::Options again("salsa-test", "test");
  add_episode_output_options(again);
  const auto r = parse(again, {"salsa-test", "--planner", "mma", "--no-traces", "--no-wall-time"});
  CHECK(parse_planner(r["planner"].as<std::string>()) == PlannerAlgorithm::mma);
  CHECK(r.count("no-traces") == 1);
  CHECK(r.count("no-wall-time") == 1);
}

TEST_CASE("parse_planner: the five solver names, and another name lists them") {
  CHECK(parse_planner("sqp") == PlannerAlgorithm::sqp);
  CHECK(parse_planner("slsqp") == PlannerAlgorithm::slsqp);
  CHECK(parse_planner("mma") == PlannerAlgorithm::mma);
  CHECK(parse_planner("ccsaq") == PlannerAlgorithm::ccsaq);
  if (ipopt_available()) CHECK(parse_planner("ipopt") == PlannerAlgorithm::ipopt);
  CHECK(test::message_of<UsageError>([] { parse_planner("SQP"); }) ==
        "--planner 'SQP': unknown; valid: sqp, slsqp, mma, ccsaq, ipopt");
}

TEST_CASE("prepare_out_dir: creates the folder and its parents, leaves no probe behind") {
  const fs::path root = test::fresh_dir("cli_common/prepare");
  const fs::path out = root / "a" / "b" / "c";
  prepare_out_dir(out);
  CHECK(fs::is_directory(out));
  CHECK(fs::is_empty(out));
  prepare_out_dir(out);  // an existing folder is fine
  std::ofstream(root / "file") << "x";
  CHECK(test::message_of<UsageError>([&] {
          prepare_out_dir(root / "file");
        }).find("--out " + (root / "file").string() + ":") == 0);
  CHECK(test::message_of<UsageError>([&] {
          prepare_out_dir(root / "file" / "sub");
        }).find("cannot create the folder") != std::string::npos);
  if (geteuid() != 0) {  // root writes anywhere
    const fs::path locked = root / "locked";
    fs::create_directories(locked);
    fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
    CHECK(test::message_of<UsageError>([&] { prepare_out_dir(locked); }) ==
          "--out " + locked.string() + ": folder is not writable");
    fs::permissions(locked, fs::perms::owner_all);
  }
}

TEST_CASE("RedirectStdout: stdout goes to the descriptor while alive, nested ones restore in order") {
  const fs::path dir = test::fresh_dir("cli_common/redirect");
  std::FILE* outer_file = std::fopen((dir / "outer.txt").c_str(), "w");
  std::FILE* inner_file = std::fopen((dir / "inner.txt").c_str(), "w");
  {
    RedirectStdout outer(fileno(outer_file));
    std::printf("outer 1\n");
    {
      RedirectStdout inner(fileno(inner_file));
      std::printf("inner printf\n");
      std::cout << "inner cout" << std::endl;
    }
    std::cout << "outer 2\n";
  }
  std::fclose(outer_file);
  std::fclose(inner_file);
  CHECK(read_text(dir / "inner.txt") == "inner printf\ninner cout\n");
  CHECK(read_text(dir / "outer.txt") == "outer 1\nouter 2\n");
}

TEST_CASE("run_in_process: the words become a null-terminated argv, the exit code comes back") {
  CHECK(run_in_process(record_words, {"salsa train", "--episodes", "3", "--out", "a b"}) == 45);
  CHECK(g_seen_words == std::vector<std::string>{"salsa train", "--episodes", "3", "--out", "a b"});
  CHECK(g_argv_terminated);
  CHECK(run_in_process(record_words, {"salsa"}) == 41);
}

TEST_CASE("Progress off a terminal: the first update, one line per 10 %, then the final count") {
  const fs::path dir = test::fresh_dir("cli_common/progress");
  std::string full, stopped;
  {
    const CaptureStderr capture(dir / "full.txt");
    Progress p("train", 100);
    for (int i = 1; i <= 100; ++i) p.update(i, "ret 1.5");
    p.finish("ret 2.0");  // the 100 % line was printed: nothing more
    full = capture.text();
  }
  {
    const CaptureStderr capture(dir / "stopped.txt");
    Progress p("eval", 200);
    for (int i = 1; i <= 55; ++i) p.update(i);
    p.finish("interrupted");
    stopped = capture.text();
  }
  std::istringstream lines(full);
  std::vector<std::string> v;
  for (std::string line; std::getline(lines, line);) v.push_back(line);
  REQUIRE(v.size() == 11);  // 1 (decile 0), then 10, 20, ..., 100
  CHECK(v[0].find("[train] 1/100  ") == 0);
  CHECK(v[1].find("[train] 10/100  ") == 0);
  CHECK(v[1].find("  ret 1.5") != std::string::npos);
  CHECK(v[10].find("[train] 100/100  ") == 0);
  CHECK(v[10].find("ETA 0 s") != std::string::npos);
  CHECK(full.find('\r') == std::string::npos);  // no redrawing off a terminal
  // Stopped at 55 of 200: lines at 1, 20 and 40 (0, 10 and 20 %), then the last count.
  CHECK(stopped.find("[eval] 1/200") == 0);
  CHECK(stopped.find("[eval] 20/200") != std::string::npos);
  CHECK(stopped.find("[eval] 40/200") != std::string::npos);
  CHECK(stopped.find("[eval] 55/200") != std::string::npos);
  CHECK(stopped.find("interrupted\n") != std::string::npos);
  CHECK(stopped.find("[eval] 200/200") == std::string::npos);
}

TEST_CASE("Progress counts beyond int: 3e9 episodes print without overflow") {
  const fs::path dir = test::fresh_dir("cli_common/progress_long");
  std::string text;
  {
    const CaptureStderr capture(dir / "long.txt");
    Progress p("train", 3000000000L);
    p.update(2999999999L);
    p.finish();
    text = capture.text();
  }
  CHECK(text.find("[train] 2999999999/3000000000  ") == 0);
  CHECK(text.find("ETA -") == std::string::npos);
}

TEST_CASE("parse_or_throw: a stray word and a repeated option are refused, repeatable ones pass") {
  cxxopts::Options a = test_options();
  CHECK(test::message_of<UsageError>([&] {
          parse(a, {"salsa-test", "extra"});
        }) == "'extra' is not an option of salsa-test; options start with -- (see 'salsa-test --help')");
  cxxopts::Options b = test_options();
  CHECK(test::message_of<UsageError>([&] {
          parse(b, {"salsa-test", "--episodes", "20", "--episodes", "40"});
        }) == "--episodes is given twice; give each option once (see 'salsa-test --help')");
  cxxopts::Options c = test_options();
  c.add_options()("dirs", "positional", cxxopts::value<std::vector<std::string>>());
  c.parse_positional({"dirs"});
  std::vector<std::string> words = {"salsa-test", "a", "b"};
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  const auto r = parse_or_throw(c, 3, argv.data(), {"dirs"});
  CHECK(r["dirs"].as<std::vector<std::string>>() == std::vector<std::string>{"a", "b"});
}

TEST_CASE("check_threads: up to 4 per core, more is refused naming the core count") {
  const int cores = available_cores();
  CHECK(cores >= 1);
  check_threads(0);
  check_threads(kMaxThreadsPerCore * cores);
  const std::string msg =
      test::message_of<UsageError>([&] { check_threads(kMaxThreadsPerCore * cores + 1); });
  CHECK(msg.find("this machine has " + std::to_string(cores)) != std::string::npos);
  CHECK(msg.find("give at most " + std::to_string(kMaxThreadsPerCore * cores)) != std::string::npos);
}

TEST_CASE(
    "check_memory: below the machine's memory passes, above names the estimate, the limit and the fix") {
  check_memory("--x 1", 1e6, "a megabyte", "lower --x");
  const std::string msg =
      test::message_of<UsageError>([] { check_memory("--x 9", 1e18, "an exabyte", "lower --x"); });
  CHECK(msg.find("--x 9: needs about 1e+06 TB of memory (an exabyte), more than the ") == 0);
  CHECK(msg.find(" of this machine; lower --x") != std::string::npos);
  CHECK(format_bytes(memory_limit_bytes()).find('B') != std::string::npos);
  CHECK(format_bytes(2.5e9) == "2.5 GB");
  CHECK(format_bytes(3e6) == "3 MB");
}

TEST_CASE("OutputFolder: commit moves the staged set into place, a failure leaves the folder as it was") {
  const fs::path root = test::fresh_dir("cli_common/output_folder");
  {  // committed: the staged files replace same-named ones; the lock file is gone afterwards
    std::ofstream(root / "keep.txt") << "old";
    OutputFolder f(root, "salsa test");
    CHECK(fs::exists(root / kLockFileName));
    CHECK(read_text(root / kLockFileName).find(std::to_string(getpid()) + " salsa test") == 0);
    std::ofstream(f.staging() / "keep.txt") << "new";
    std::ofstream(f.staging() / "added.txt") << "added";
    CHECK_FALSE(fs::exists(root / "added.txt"));
    f.commit();
    CHECK(read_text(root / "keep.txt") == "new");
    CHECK(read_text(root / "added.txt") == "added");
  }
  CHECK_FALSE(fs::exists(root / kLockFileName));
  for (const auto& e : fs::directory_iterator(root))
    CHECK(e.path().filename().string().rfind(".salsa", 0) != 0);
  {  // not committed: staged and directly written new entries go, old ones stay
    OutputFolder f(root, "salsa test");
    std::ofstream(f.staging() / "keep.txt") << "newer";
    std::ofstream(root / "direct.txt") << "x";
  }
  CHECK(read_text(root / "keep.txt") == "new");
  CHECK_FALSE(fs::exists(root / "direct.txt"));
  const fs::path fresh = root / "made" / "here";
  {  // the folders the command created are removed again, parents included
    OutputFolder f(fresh, "salsa test");
    std::ofstream(fresh / "config.json") << "{}";
  }
  CHECK_FALSE(fs::exists(root / "made"));
  CHECK(fs::exists(root));
  {  // a second writer of the same folder is refused, naming this process
    OutputFolder f(root, "salsa first");
    const std::string msg = test::message_of<UsageError>([&] { OutputFolder g(root, "salsa second"); });
    CHECK(msg == "--out " + root.string() + " is in use by another salsa process (PID " +
                     std::to_string(getpid()) + ", salsa first); wait for it to end or choose another --out");
  }
  {  // a staging folder left by a run that died is removed by the next one
    fs::create_directories(root / ".salsa-partial-1");
    OutputFolder f(root, "salsa test");
    CHECK_FALSE(fs::exists(root / ".salsa-partial-1"));
    f.commit();
  }
}
