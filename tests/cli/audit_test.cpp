// The cases of the 226-case audit (issue 16), end to end: each bad input is
// refused with exit code 2 (or the documented code) and one line naming the
// problem, and leaves --out as it was; resource limits, stray words, signals,
// the folder lock, a full disk, and the build recorded in config.json.
#include <doctest/doctest.h>

#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <sched.h>
#include <string>
#include <sys/file.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "salsa/eval/csv.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }
std::string out_arg(const fs::path& dir) { return " --out " + q(dir); }

// Every file under `dir` (relative path -> bytes); empty when `dir` does not exist.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    files[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? test::read_file(e.path()) : "<dir>";
  return files;
}

// check_refused, and --out (dir / "o") is as it was before.
void check_refused_untouched(const std::string& args, const std::string& expected, const fs::path& dir) {
  const auto before = snapshot(dir / "o");
  const bool existed = fs::exists(dir / "o");
  test::check_refused(args + out_arg(dir / "o"), expected, dir);
  CHECK(fs::exists(dir / "o") == existed);
  CHECK(snapshot(dir / "o") == before);
}

// The cores of this process, as salsa counts them.
int cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  sched_getaffinity(0, sizeof set, &set);
  return CPU_COUNT(&set);
}

// Runs `script` with bash; its exit code.
int run_bash(const fs::path& dir, const std::string& script) {
  const fs::path file = dir / "script.sh";
  std::ofstream(file) << script;
  const int status = std::system(("bash " + q(file)).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string kBin = std::string("'") + SALSA_BINARY + "' ";
// A tiny REINFORCE run: 13-[4]-2 on the `none` stage, batches of 20.
const std::string kTinyAnyNet = "train --trainer reinforce --no-wall-time --seed 3 ";
const std::string kTiny = kTinyAnyNet + "--hidden 4 ";

fs::path write_text(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p;
}

}  // namespace

// ---- 1-3: crashes and resource exhaustion ---------------------------------------

TEST_CASE("audit 1: --threads above 4 per core is refused, naming the core count") {
  const fs::path dir = test::scratch_dir("audit_threads");
  const std::string has = "this machine has " + std::to_string(cores()) + (cores() == 1 ? " core" : " cores");
  check_refused_untouched("train --threads 100000 --episodes 20", "--threads 100000: " + has, dir);
  check_refused_untouched("simulate --threads 40000 --episodes 1", "--threads 40000: " + has, dir);
  check_refused_untouched("evaluate --threads 99999 --episodes 1",
                          "give at most " + std::to_string(4 * cores()) + " (4 per core), or 0", dir);
  const auto ok = test::run_salsa("simulate --scenario symmetric --episodes 1 --no-traces --threads " +
                                      std::to_string(4 * cores()) + out_arg(dir / "ok"),
                                  dir);
  CHECK(ok.exit_code == 0);
}

TEST_CASE("audit 2: sizes out of reach are refused with the estimate and the limit before any allocation") {
  const fs::path dir = test::scratch_dir("audit_sizes");
  check_refused_untouched("simulate --episodes 2000000000", "more than the 2147483647 one run can count",
                          dir);
  check_refused_untouched("simulate --scenario symmetric --episodes 2000000000",
                          "--episodes 2000000000: needs about ", dir);
  check_refused_untouched("evaluate --episodes 2147483647",
                          "of memory (2147483647 episode records kept for summary.md", dir);
  check_refused_untouched("train --hidden 100000,100000", "--hidden 100000,100000: needs about ", dir);
  const auto r = test::run_salsa("train --hidden 100000,100000" + out_arg(dir / "o"), dir);
  CHECK(r.err.find("of this machine; use fewer or narrower layers") != std::string::npos);
  // A grid of 10^9 points (nine options of ten values) and 10^9 seeds: refused at once, --dry-run too.
  std::string grid;
  for (const char* k : {"lr", "gamma", "batch", "entropy-coef", "init-std", "weight-decay", "curriculum-none",
                        "curriculum-stationary", "checkpoint-every"})
    grid += std::string(grid.empty() ? "" : ", ") + "\"" + k + "\": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]";
  const fs::path big = write_text(dir / "big.json", "{\"grid\": {" + grid + "}}");
  check_refused_untouched("sweep --dry-run --config " + q(big),
                          "grid: 1000000000 points x 1 seeds = 1000000000 runs, more than the 10000", dir);
  const fs::path seeds =
      write_text(dir / "seeds.json", "{\"grid\": {\"lr\": [0.001]}, \"seeds\": 1000000000}");
  check_refused_untouched("sweep --config " + q(seeds), "seeds: 1 points x 1000000000 seeds", dir);
  const fs::path ablate = write_text(dir / "ablate.json", "{\"terms\": \"all\", \"seeds\": 2000}");
  check_refused_untouched("ablate --config " + q(ablate), "11 points x 2000 seeds = 22000 runs", dir);
}

TEST_CASE("audit 3: an episode budget beyond int keeps the progress line right") {
  const fs::path dir = test::scratch_dir("audit_progress");
  const auto r =
      test::run_salsa(kTiny + "--episodes 3000000000 --budget-env-steps 2000" + out_arg(dir / "o"), dir);
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.err.find("/3000000000 ") != std::string::npos);
  CHECK(r.err.find("/-") == std::string::npos);
  CHECK(r.err.find("ETA -") == std::string::npos);
  CHECK(r.out.find("budget_reached after 1 updates (20 episodes, ") != std::string::npos);
}

// ---- 4-9: errors found too late, or not at all ------------------------------------

TEST_CASE("audit 4: a sweep or ablate config is checked whole, every point included, before the first run") {
  const fs::path dir = test::scratch_dir("audit_config");
  const std::string base = "\"base\": {\"trainer\": \"reinforce\", \"episodes\": 20, \"hidden\": [4]}";
  const std::pair<std::string, std::string> sweeps[] = {
      {"{\"description\": 5, " + base + ", \"grid\": {\"lr\": [0.001]}}", "description: expected a string"},
      {"{\"description\": [\"a\"], " + base + ", \"grid\": {\"lr\": [0.001]}}", "got array [\"a\"]"},
      {"{" + base + ", \"grid\": {\"episodes\": [20, \"forty\"]}}", "point 02_episodes=forty: salsa train"},
      {"{" + base + ", \"grid\": {\"lr\": [0.001, -0.001]}}", "AdamWOptions::lr = -0.001"},
      {"{" + base + ", \"random\": {\"samples\": 3, \"gamma\": {\"uniform\": [1.5, 2]}}}",
       "ReinforceOptions::gamma"},
  };
  for (const auto& [text, expected] : sweeps) {
    const fs::path config = write_text(dir / "sweep.json", text);
    check_refused_untouched("sweep --config " + q(config), expected, dir);
    check_refused_untouched("sweep --dry-run --config " + q(config), expected, dir);
  }
  const fs::path ablate =
      write_text(dir / "ablate.json", "{\"description\": {\"x\": 1}, \"terms\": [\"speed\"]}");
  check_refused_untouched("ablate --config " + q(ablate), "description: expected a string", dir);
  const fs::path bad_base =
      write_text(dir / "ablate2.json", "{\"base\": {\"episodes\": 0}, \"terms\": [\"speed\"]}");
  check_refused_untouched("ablate --config " + q(bad_base), "point baseline: salsa train", dir);
}

TEST_CASE("audit 5: train and every policy reader share one network limit") {
  const fs::path dir = test::scratch_dir("audit_network");
  std::string deep = "1";
  for (int i = 1; i < 64; ++i) deep += ",1";
  check_refused_untouched("train --hidden " + deep + ",1 --episodes 20",
                          "PolicyOptions::hidden_sizes.size() = 65: must be at most 64 layers", dir);
  check_refused_untouched("train --hidden 2000000 --episodes 20",
                          "PolicyOptions::hidden_sizes[0] = 2000000: must be <= 1048576", dir);
  const auto train =
      test::run_salsa(kTinyAnyNet + "--hidden " + deep + " --episodes 20" + out_arg(dir / "deep"), dir);
  INFO(train.err);
  REQUIRE(train.exit_code == 0);
  const auto eval = test::run_salsa("evaluate --robot policy --policy " + q(dir / "deep" / "policy.bin") +
                                        " --episodes 1 --no-traces" + out_arg(dir / "e"),
                                    dir);
  INFO(eval.err);
  CHECK(eval.exit_code == 0);
  const auto resume = test::run_salsa(
      kTinyAnyNet + "--hidden " + deep + " --episodes 40 --resume" + out_arg(dir / "deep"), dir);
  INFO(resume.err);
  CHECK(resume.exit_code == 0);
}

TEST_CASE("audit 6: stray words, repeated options and options of another robot are refused with one line") {
  const fs::path dir = test::scratch_dir("audit_words");
  check_refused_untouched("train extra", "'extra' is not an option of salsa train", dir);
  check_refused_untouched("evaluate no-traces", "'no-traces' is not an option of salsa evaluate", dir);
  check_refused_untouched("simulate --episodes 2 -- more", "'more' is not an option of salsa simulate", dir);
  check_refused_untouched("train --episodes 20 --episodes 40", "--episodes is given twice", dir);
  check_refused_untouched("evaluate --seed 1 --seed 2", "--seed is given twice", dir);
  check_refused_untouched("evaluate --robot social-forces --policy X",
                          "--policy applies to --robot policy only", dir);
  const fs::path config = write_text(dir / "c.json", "{\"grid\": {\"lr\": [0.001]}}");
  check_refused_untouched("sweep --config " + q(config) + " --config " + q(config), "--config is given twice",
                          dir);
}

TEST_CASE("audit 7: stats refuses mixed robots, a simulate output and a single evaluation") {
  const fs::path dir = test::scratch_dir("audit_stats");
  const auto e = test::run_salsa("evaluate --episodes 3 --no-traces --seed 2" + out_arg(dir / "sf"), dir);
  REQUIRE(e.exit_code == 0);
  const auto s =
      test::run_salsa("simulate --scenario symmetric --episodes 3 --no-traces" + out_arg(dir / "sim"), dir);
  REQUIRE(s.exit_code == 0);
  // Mixed: the second row's robot renamed.
  std::string text = test::read_file(dir / "sf" / "episodes.csv");
  const std::size_t second = text.find('\n', text.find('\n') + 1) + 1;
  text.replace(text.find(",social-forces,", second), 15, ",policy,");
  write_text(dir / "mixed" / "episodes.csv", text);
  check_refused_untouched("stats " + q(dir / "sf") + " " + q(dir / "mixed"),
                          "robot 'policy' after 'social-forces' on line 2: one file must hold one robot's",
                          dir);
  check_refused_untouched("stats " + q(dir / "sf") + " " + q(dir / "sim"),
                          "robot 'cei' is a salsa simulate output", dir);
  check_refused_untouched("stats " + q(dir / "sf"), "Kruskal-Wallis compares two or more robots", dir);
  // Two evaluations are fine; the folders may also repeat as positional words.
  const auto ok = test::run_salsa("evaluate --episodes 3 --no-traces --seed 4" + out_arg(dir / "sf4"), dir);
  REQUIRE(ok.exit_code == 0);
  const auto stats =
      test::run_salsa("stats " + q(dir / "sf") + " " + q(dir / "sf4") + out_arg(dir / "st"), dir);
  INFO(stats.err);
  CHECK(stats.exit_code == 0);
  CHECK(fs::exists(dir / "st" / "stats.json"));
  CHECK_FALSE(fs::exists(dir / "st" / ".salsa-lock"));
}

TEST_CASE("audit 8: --resume of a finished run says so, fewer --episodes is refused, no NaN anywhere") {
  const fs::path dir = test::scratch_dir("audit_finished");
  const auto first = test::run_salsa(kTiny + "--episodes 40" + out_arg(dir / "o"), dir);
  REQUIRE(first.exit_code == 0);
  const auto before = snapshot(dir / "o");
  const auto again = test::run_salsa(kTiny + "--episodes 40 --resume" + out_arg(dir / "o"), dir);
  INFO(again.err);
  CHECK(again.exit_code == 0);
  CHECK(again.out.find("is already complete: it has trained its budget of 40 episodes") != std::string::npos);
  CHECK(again.out.find("nan") == std::string::npos);
  CHECK(again.err.find("nan") == std::string::npos);
  CHECK(snapshot(dir / "o") == before);
  check_refused_untouched(kTiny + "--episodes 20 --resume",
                          "has already trained 40 episodes, more than --episodes 20; pass --episodes 40",
                          dir);
  for (const auto& [name, bytes] : snapshot(dir / "o"))
    if (fs::path(name).extension() != ".bin") CHECK(bytes.find("nan") == std::string::npos);
}

TEST_CASE("audit 9: the messages name the actual problem") {
  const fs::path dir = test::scratch_dir("audit_messages");
  check_refused_untouched("evaluate --robot policy --policy /tmp --episodes 1",
                          "policy file '/tmp' is a folder", dir);
  check_refused_untouched(kTiny + "--lr 1e300", "AdamWOptions::lr = 1e+300: must be < 1 / weight_decay", dir);
  check_refused_untouched(kTiny + "--init-std 1e300", "PolicyOptions::init_std = 1e+300: must be <= 100",
                          dir);
  check_refused_untouched("train --trainer openai-es --sigma 1e300 --hidden 4",
                          "sigma = 1e+300: must be <= 1000", dir);
  check_refused_untouched("train --trainer cmaes --sigma 1e300 --hidden 4", "sigma = 1e+300: must be <= 1000",
                          dir);
  // A blown-up search run stops with a message naming the step size, not a CSV writer's.
  const auto es = test::run_salsa(
      "train --trainer openai-es --lr 1e30 --sigma 1000 --episodes 400 --population 4 "
      "--eval-episodes 2 --hidden 4 --init-std 100" +
          out_arg(dir / "es"),
      dir);
  CHECK(es.err.find("std::nullopt") == std::string::npos);
  CHECK(es.out.find("nan") == std::string::npos);
  if (es.exit_code != 0) CHECK(es.err.find("lower --sigma or --lr") != std::string::npos);
  // --resume: config.json missing, another seed, another trainer.
  REQUIRE(test::run_salsa(kTiny + "--episodes 20" + out_arg(dir / "o"), dir).exit_code == 0);
  check_refused_untouched(
      "train --trainer reinforce --hidden 4 --no-wall-time --seed 5 --episodes 40 --resume",
      "the run in " + (dir / "o").string() + " was made with --seed 3, not 5; pass --seed 3", dir);
  check_refused_untouched(
      "train --trainer openai-es --population 2 --eval-episodes 1 --hidden 4 --seed 3 "
      "--no-wall-time --episodes 40 --resume",
      "was made with --trainer reinforce, not openai-es", dir);
  fs::remove(dir / "o" / "config.json");
  check_refused_untouched(kTiny + "--episodes 40 --resume", "config.json is missing", dir);
  // stats on a binary file names it as binary (the message is not cut at the NUL byte).
  write_text(dir / "bin" / "episodes.csv", std::string("\x01\x02garbage\0more", 14));
  const auto r = test::run_salsa("stats " + q(dir / "bin") + " " + q(dir / "bin") + out_arg(dir / "st"), dir);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("a binary file (a NUL byte at offset 9), not CSV text") != std::string::npos);
}

// ---- 10-12: concurrency, signals, disk -----------------------------------------------

TEST_CASE("audit 10: a second writer of --out is refused, naming the holder's PID") {
  const fs::path dir = test::scratch_dir("audit_lock");
  fs::create_directories(dir / "o");
  const int fd = open((dir / "o" / ".salsa-lock").c_str(), O_RDWR | O_CREAT, 0644);
  REQUIRE(fd >= 0);
  REQUIRE(flock(fd, LOCK_EX | LOCK_NB) == 0);
  const std::string holder = std::to_string(getpid()) + " salsa train\n";
  REQUIRE(write(fd, holder.data(), holder.size()) == static_cast<ssize_t>(holder.size()));
  const std::string busy =
      "is in use by another salsa process (PID " + std::to_string(getpid()) + ", salsa train)";
  check_refused_untouched(kTiny + "--episodes 20", busy, dir);
  check_refused_untouched("simulate --episodes 1 --scenario symmetric", busy, dir);
  check_refused_untouched("evaluate --episodes 1", busy, dir);
  close(fd);
  fs::remove(dir / "o" / ".salsa-lock");
  // Two trainings started together into one folder: one trains, the other is refused. The second
  // starts once the first holds the lock; 4000 episodes (2000 of them with the CEI pedestrian, about
  // 1 s here) keep the first running past that, where 2000 of the two cheap stages ended in 0.12 s.
  const int code =
      run_bash(dir, kBin + kTiny + "--episodes 4000" + out_arg(dir / "two") + " >/dev/null 2>" +
                        q(dir / "a.err") + " & a=$!\nfor i in $(seq 1000); do [ -e " +
                        q(dir / "two" / ".salsa-lock") + " ] && break; sleep 0.01; done\n" + kBin + kTiny +
                        "--episodes 2000" + out_arg(dir / "two") + " >/dev/null 2>" + q(dir / "b.err") +
                        "; b=$?\nwait $a; a=$?\necho \"$a $b\" > " + q(dir / "codes") + "\n");
  CHECK(code == 0);
  const std::string codes = test::read_file(dir / "codes");
  INFO(codes << test::read_file(dir / "a.err") << test::read_file(dir / "b.err"));
  CHECK(codes == "0 2\n");
  CHECK(test::read_file(dir / "b.err").find("is in use by another salsa process (PID ") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "two" / ".salsa-lock"));
  const auto resume = test::run_salsa(kTiny + "--episodes 4020 --resume" + out_arg(dir / "two"), dir);
  CHECK(resume.exit_code == 0);
}

TEST_CASE(
    "audit 11: SIGTERM checkpoints like SIGINT, a second SIGINT says what was kept, an early one keeps "
    "nothing") {
  const fs::path dir = test::scratch_dir("audit_signals");
  const std::string slow_run =
      kTiny + "--curriculum-none 0 --curriculum-stationary 0 --batch 4 --checkpoint-every 2 --threads 2";
  const std::string slow = slow_run + " --episodes 100000";
  const auto wait_for_update_2 = [](const fs::path& out) {
    return "for i in $(seq 600); do grep -q '^8,' " + q(out / "curve.csv") +
           " 2>/dev/null && break; sleep 0.1; done\n";
  };
  // SIGTERM: a checkpoint and exit 143.
  int code =
      run_bash(dir, kBin + slow + out_arg(dir / "term") + " >/dev/null 2>" + q(dir / "term.err") +
                        " &\npid=$!\n" + wait_for_update_2(dir / "term") + "kill -TERM $pid\nwait $pid\n");
  std::string err = test::read_file(dir / "term.err");
  INFO(err);
  CHECK(code == 143);
  CHECK(err.find("interrupted; checkpoint written at update") != std::string::npos);
  // Past what the run can train between update 2 and the signal (over 1500 episodes/s here).
  const auto resume = test::run_salsa(slow_run + " --resume --episodes 4000" + out_arg(dir / "term"), dir);
  INFO(resume.err);
  CHECK(resume.exit_code == 0);
  // Two SIGINTs during a long first update: the second exits at once and says what the folder keeps.
  // 4000 episodes: over 2 s on a machine that runs 1600 episodes/s, so both signals land in it.
  const std::string long_update = kTinyAnyNet +
                                  "--hidden 16 --curriculum-none 0 --curriculum-stationary 0 "
                                  "--batch 4000 --episodes 100000 --threads 2";
  code = run_bash(
      dir, kBin + long_update + out_arg(dir / "twice") + " >/dev/null 2>" + q(dir / "twice.err") +
               " &\npid=$!\nuntil [ -e " + q(dir / "twice" / "curve.csv") +
               " ]; do sleep 0.01; done\nsleep 0.2\nkill -INT $pid\nsleep 0.2\nkill -INT $pid\nwait $pid\n");
  err = test::read_file(dir / "twice.err");
  INFO(err);
  CHECK(code == 130);
  CHECK(err.find(
            "second interrupt: exiting now, without a final checkpoint; --out keeps the last checkpoint") !=
        std::string::npos);
  CHECK(fs::exists(dir / "twice" / "train_state.bin"));
  // SIGINT before the first update (while the first checkpoint of a big network is written): nothing is
  // kept, the folder is as it was (absent), and a fresh start then works without --resume or --force.
  const std::string big = kTinyAnyNet + "--hidden 1024,1024 --episodes 100";
  code = run_bash(dir, kBin + big + out_arg(dir / "early") + " >/dev/null 2>" + q(dir / "early.err") +
                           " &\npid=$!\nuntil [ -e " + q(dir / "early" / "config.json") +
                           " ]; do sleep 0.005; done\nkill -INT $pid\nwait $pid\n");
  err = test::read_file(dir / "early.err");
  INFO(err);
  CHECK(code == 130);
  CHECK(err.find("interrupted before the first update; nothing kept, " + (dir / "early").string() +
                 " is as it was") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "early"));
  const auto fresh = test::run_salsa(kTiny + "--episodes 20" + out_arg(dir / "early"), dir);
  INFO(fresh.err);
  CHECK(fresh.exit_code == 0);
}

TEST_CASE("audit 12: a run that fails on a full disk leaves --out as it was") {
  const fs::path dir = test::scratch_dir("audit_disk");
  // `ulimit -f` caps every file at 64 KB; with SIGXFSZ ignored, a longer write fails as on a full disk.
  const auto full = [&](const std::string& args) {
    return run_bash(dir,
                    "trap '' XFSZ\nulimit -f 64\n" + kBin + args + " >/dev/null 2>" + q(dir / "err") + "\n");
  };
  CHECK(full("simulate --scenario symmetric --episodes 20" + out_arg(dir / "fresh")) == 1);
  CHECK(test::read_file(dir / "err").find("disk full") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "fresh"));
  // Over an earlier run's files: they stay as they were.
  REQUIRE(
      test::run_salsa("simulate --scenario symmetric --episodes 1" + out_arg(dir / "old"), dir).exit_code ==
      0);
  const auto before = snapshot(dir / "old");
  CHECK(full("simulate --scenario symmetric --episodes 20 --seed 9" + out_arg(dir / "old")) == 1);
  CHECK(snapshot(dir / "old") == before);
  CHECK(full("evaluate --episodes 20" + out_arg(dir / "old")) == 1);
  CHECK(snapshot(dir / "old") == before);
  // train: the first checkpoint (a 13-[128,128]-2 policy.bin is ~ 80 KB) fails: nothing is left.
  CHECK(full("train --hidden 128,128 --episodes 20" + out_arg(dir / "train")) == 1);
  CHECK_FALSE(fs::exists(dir / "train"));
}

// ---- 13-15 -----------------------------------------------------------------------------

TEST_CASE("audit 13: --no-wall-time makes summary.md compare byte for byte") {
  const fs::path dir = test::scratch_dir("audit_wall");
  for (const char* run : {"a", "b"}) {
    REQUIRE(test::run_salsa("simulate --scenario symmetric --episodes 2 --no-traces --no-wall-time" +
                                out_arg(dir / "sim" / run),
                            dir)
                .exit_code == 0);
    REQUIRE(
        test::run_salsa("evaluate --episodes 2 --no-traces --no-wall-time" + out_arg(dir / "eval" / run), dir)
            .exit_code == 0);
  }
  for (const char* cmd : {"sim", "eval"})
    for (const char* file : {"summary.md", "episodes.csv"})
      CHECK(test::read_file(dir / cmd / "a" / file) == test::read_file(dir / cmd / "b" / file));
  CHECK(test::read_file(dir / "sim" / "a" / "summary.md").find("| - |\n") != std::string::npos);
  CHECK(test::read_file(dir / "eval" / "a" / "summary.md").find("wall_s") == std::string::npos);
}

TEST_CASE("audit 15: every config.json records the build, evaluate warns on a policy of another build") {
  const fs::path dir = test::scratch_dir("audit_build");
  REQUIRE(test::run_salsa(kTiny + "--episodes 20" + out_arg(dir / "t"), dir).exit_code == 0);
  REQUIRE(test::run_salsa("simulate --scenario symmetric --episodes 1 --no-traces" + out_arg(dir / "s"), dir)
              .exit_code == 0);
  const auto e = test::run_salsa("evaluate --robot policy --policy " + q(dir / "t" / "policy.bin") +
                                     " --episodes 1 --no-traces" + out_arg(dir / "e"),
                                 dir);
  REQUIRE(e.exit_code == 0);
  CHECK(e.err.find("warning") == std::string::npos);
  nlohmann::json build;
  for (const char* run : {"t", "s", "e"}) {
    const nlohmann::json config = nlohmann::json::parse(test::read_file(dir / run / "config.json"));
    REQUIRE(config.contains("build"));
    for (const char* key : {"type", "compiler", "flags", "cpu_isa"}) CHECK(config["build"][key].is_string());
    build = config["build"];
  }
  CHECK_FALSE(build["type"].get<std::string>().empty());
  // A policy of another build: a warning, not a refusal.
  nlohmann::json config = nlohmann::json::parse(test::read_file(dir / "t" / "config.json"));
  config["build"]["type"] = "RelWithDebInfo-elsewhere";
  std::ofstream(dir / "t" / "config.json") << config.dump(2);
  const auto other = test::run_salsa("evaluate --robot policy --policy " + q(dir / "t" / "policy.bin") +
                                         " --episodes 1 --no-traces" + out_arg(dir / "e2"),
                                     dir);
  INFO(other.err);
  CHECK(other.exit_code == 0);
  CHECK(other.err.find("salsa evaluate: warning: " + (dir / "t" / "policy.bin").string() +
                       " was made by another build (RelWithDebInfo-elsewhere,") != std::string::npos);
  CHECK(test::line_count(other.err) >= 1);
}
