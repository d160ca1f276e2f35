// End-to-end test of `salsa reproduce` on a tiny run: every stage, the report,
// the skipping of up-to-date stages, and what reruns when an option changes.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/eval/trace_detail_file.hpp"

namespace fs = std::filesystem;
using namespace salsa;

namespace {

// True when scripts/find_python.sh finds an interpreter with matplotlib.
bool have_matplotlib() {
  const std::string cmd =
      std::string("bash '") + SALSA_SOURCE_DIR + "/scripts/find_python.sh' >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

}  // namespace

TEST_CASE("reproduce: a tiny run writes every stage's output and the report, then skips what is up to date") {
  const fs::path dir = test::scratch_dir("reproduce_tiny");
  const fs::path out = dir / "paper";
  const bool figures = have_matplotlib();
  const std::string tiny =
      "reproduce --train-episodes 40 --eval-episodes 3 --hidden 8 --best-eval-size 4 --threads 2 " +
      std::string(figures ? "" : "--no-figures ") + "--out '" + out.string() + "'";
  const auto first = test::run_salsa(tiny, dir);
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  for (const char* f :
       {"train-basic/policy.bin", "train-basic/curve.csv", "train-risk-averse/policy.bin",
        "eval-social-forces/episodes.csv", "eval-basic/episodes.csv", "eval-risk-averse/traces.csv",
        "stats.json", "stats.md", "report.md", "stages.json", "logs/train-basic.log", "replay.html"})
    CHECK_MESSAGE(fs::exists(out / f), f);
  if (figures)
    for (const char* f : {"traces", "risk", "effort"}) {
      CHECK(fs::exists(out / "figures" / (std::string(f) + ".png")));
      CHECK(fs::exists(out / "figures" / (std::string(f) + ".svg")));
    }
  CHECK(first.out.find("normalised max risk medians: social-forces") != std::string::npos);
  CHECK(first.err.find("[1/") != std::string::npos);

  const std::string report = test::read_file(out / "report.md");
  CHECK(report.find("**Reduced run:** 40 training episodes per agent") != std::string::npos);
  CHECK(report.find("| social-forces | 3/3 |") != std::string::npos);  // social forces always finishes here
  CHECK(report.find("## Beside the paper") != std::string::npos);
  CHECK(report.find("H(2) = 427.55") != std::string::npos);
  CHECK(report.find("| train-basic | `salsa train --trainer reinforce --reward basic --episodes 40") !=
        std::string::npos);
  CHECK(report.find("The dominant stage is") != std::string::npos);
  CHECK(report.find("[replay.html](replay.html)") != std::string::npos);
  // The replay page: per robot the episodes of median, highest and lowest max risk, rerun in detail.
  for (const char* robot : {"social-forces", "basic", "risk-averse"}) {
    const CsvTable eval = CsvTable::read(out / (std::string("eval-") + robot) / "episodes.csv");
    std::vector<std::pair<double, int>> ranked;
    const auto risk = eval.numeric_column("max_norm_risk_0");
    for (std::size_t r = 0; r < eval.row_count(); ++r) ranked.emplace_back(*risk[r], static_cast<int>(r));
    std::sort(ranked.begin(), ranked.end());
    std::set<int> want = {ranked.front().second, ranked[(ranked.size() - 1) / 2].second,
                          ranked.back().second};
    std::set<int> got;
    const TraceDetailFile f =
        read_trace_detail(out / "replay" / (std::string("eval-") + robot) / "trace_detail.bin");
    for (const auto& e : f.episodes) {
      got.insert(e.episode);
      CHECK(e.seed == std::stoull(eval.column("seed")[e.episode]));
    }
    CHECK(got == want);
  }
  CHECK(test::read_file(out / "logs" / "replay.log").find("wrote ") != std::string::npos);
  std::ifstream in(out / "stats.json");
  const nlohmann::json stats = nlohmann::json::parse(in);
  CHECK(stats["robots"].size() == 3);
  CHECK(stats["robots"][1]["label"] == "basic");
  CHECK(stats["robots"][1]["episodes"] == 3);

  // Nothing changed: every stage is skipped and the outputs stay as they were.
  const std::string policy = test::read_file(out / "train-basic" / "policy.bin");
  const auto second = test::run_salsa(tiny, dir);
  REQUIRE(second.exit_code == 0);
  CHECK(second.err.find("train-basic: up to date") != std::string::npos);
  CHECK(second.err.find("eval-basic: up to date") != std::string::npos);
  CHECK(second.err.find("stats: up to date") != std::string::npos);
  CHECK(second.err.find("replay: up to date") != std::string::npos);
  CHECK(test::read_file(out / "train-basic" / "policy.bin") == policy);

  // Another evaluation count reruns the evaluations and the statistics, not the training.
  std::string more = tiny;
  more.replace(more.find("--eval-episodes 3"), 17, "--eval-episodes 4");
  const auto third = test::run_salsa(more, dir);
  REQUIRE(third.exit_code == 0);
  CHECK(third.err.find("train-basic: up to date") != std::string::npos);
  CHECK(third.err.find("eval-basic: salsa evaluate") != std::string::npos);
  CHECK(third.err.find("stats: salsa stats") != std::string::npos);
  CHECK(test::read_file(out / "report.md").find("| social-forces | 4/4 |") != std::string::npos);

  // --force reruns everything, with the same result (the run is deterministic).
  const auto forced = test::run_salsa(more + " --force", dir);
  REQUIRE(forced.exit_code == 0);
  CHECK(forced.err.find("train-basic: salsa train") != std::string::npos);
  CHECK(test::read_file(out / "train-basic" / "policy.bin") == policy);
}

TEST_CASE("reproduce: bad options stop before any stage with one line") {
  const fs::path dir = test::scratch_dir("reproduce_bad");
  const std::pair<std::string, std::string> cases[] = {
      {"--train-episodes 0", "--train-episodes 0: must be a positive number"},
      {"--eval-episodes -2", "--eval-episodes -2: must be a positive number"},
      {"--planner newton", "--planner 'newton': unknown"},
      {"--policy-choice worst", "--policy-choice 'worst': unknown; valid: final (policy.bin), best"},
      {"--seeds 0", "--seeds 0: must be a positive number"},
      {"--best-eval-size 0", "--best-eval-size 0: must be a positive number"},
  };
  for (const auto& [args, expected] : cases) {
    test::check_refused("reproduce " + args + " --out '" + (dir / "o").string() + "'", expected, dir);
    CHECK_FALSE(fs::exists(dir / "o" / "stages.json"));
  }
}

namespace {

// A tiny two-update reproduce run into `out`, with `options`; it must succeed.
test::CommandResult tiny_reproduce(const fs::path& out, const std::string& options) {
  const auto r = test::run_salsa(
      "reproduce --train-episodes 40 --eval-episodes 2 --hidden 8 --threads 2 "
      "--no-figures " +
          options + " --out '" + out.string() + "'",
      out.parent_path());
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  return r;
}

// Each agent's training wrote policy_best.bin or not (`best`), and its evaluation read that file.
void check_evaluated_policy(const fs::path& out, bool best) {
  for (const char* agent : {"basic", "risk-averse"}) {
    INFO(agent);
    CHECK(fs::exists(out / ("train-" + std::string(agent)) / "policy_best.bin") == best);
    const std::string config = test::read_file(out / ("eval-" + std::string(agent)) / "config.json");
    CHECK((config.find("policy_best.bin") != std::string::npos) == best);
    CHECK(config.find(best ? "policy_best.bin" : "policy.bin") != std::string::npos);
  }
}

}  // namespace

TEST_CASE(
    "reproduce, by default --policy-choice best: training evaluates periodically, evaluate reads "
    "policy_best.bin") {
  const fs::path out = test::scratch_dir("reproduce_best") / "paper";
  const auto r = tiny_reproduce(out, "--best-eval-size 3");
  check_evaluated_policy(out, true);
  // 2 updates of 20 episodes; the latest of the most successful evaluations
  CHECK(r.err.find("--eval-every 2 --eval-size 3 --best-tie-break latest") != std::string::npos);
  const std::string train_config = test::read_file(out / "train-risk-averse" / "config.json");
  CHECK(train_config.find("then the latest evaluation") != std::string::npos);
  const std::string report = test::read_file(out / "report.md");
  CHECK(report.find("best checkpoint (`policy_best.bin`: every 2 updates, 3 mean-action CEI episodes") !=
        std::string::npos);
  CHECK(report.find("normalised max risk after the first second") != std::string::npos);
}

TEST_CASE("reproduce --policy-choice final: no periodic evaluation, evaluate reads policy.bin") {
  const fs::path out = test::scratch_dir("reproduce_final") / "paper";
  const auto r = tiny_reproduce(out, "--no-replay --policy-choice final");
  check_evaluated_policy(out, false);
  CHECK(r.err.find("--eval-every") == std::string::npos);
  CHECK(test::read_file(out / "report.md").find("best checkpoint") == std::string::npos);
}

TEST_CASE("reproduce --seeds 2: one run per seed, the claims counted over seeds, the pooled statistics") {
  const fs::path dir = test::scratch_dir("reproduce_seeds");
  const fs::path out = dir / "seeds";
  const bool figures = have_matplotlib();
  const std::string tiny = "--train-episodes 40 --eval-episodes 3 --hidden 8 --best-eval-size 4 --threads 2 ";
  const auto r = test::run_salsa("reproduce --seeds 2 --seed 4 " + tiny + (figures ? "" : "--no-figures ") +
                                     "--out '" + out.string() + "'",
                                 dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.find("[seed 2/2] seed 5 into") != std::string::npos);
  for (const char* f : {"seed-4/report.md", "seed-5/report.md", "seed-5/train-risk-averse/policy.bin",
                        "seed-4/eval-social-forces/episodes.csv", "stats.json", "stats.md", "seeds.csv",
                        "claims.csv", "report.md"})
    CHECK_MESSAGE(fs::exists(out / f), f);
  CHECK_FALSE(fs::exists(out / "seed-4" / "replay.html"));  // per-seed runs: no replay, no figures
  if (figures) CHECK(fs::exists(out / "figures" / "seeds.png"));

  // A seed's run is the single-seed run of that seed, byte for byte.
  const auto single = test::run_salsa(
      "reproduce --seed 5 " + tiny + "--no-figures --no-replay --out '" + (dir / "single").string() + "'",
      dir);
  REQUIRE(single.exit_code == 0);
  for (const char* f : {"train-basic/policy.bin", "train-risk-averse/policy.bin"})
    CHECK_MESSAGE(test::read_file(out / "seed-5" / f) == test::read_file(dir / "single" / f), f);
  const CsvTable a = CsvTable::read(out / "seed-5" / "eval-risk-averse" / "episodes.csv");
  const CsvTable b = CsvTable::read(dir / "single" / "eval-risk-averse" / "episodes.csv");
  REQUIRE(a.columns() == b.columns());
  for (const auto& c : a.columns())
    if (c != "wall_s") CHECK_MESSAGE(a.column(c) == b.column(c), c);  // wall time aside

  const CsvTable seeds = CsvTable::read(out / "seeds.csv");
  CHECK(seeds.row_count() == 6);  // 2 seeds x 3 robots
  CHECK(seeds.column("seed") == std::vector<std::string>{"4", "4", "4", "5", "5", "5"});
  const CsvTable claims = CsvTable::read(out / "claims.csv");
  REQUIRE(claims.row_count() > 0);
  for (const auto& n : claims.column("seeds")) CHECK(n == "2");
  const std::string report = test::read_file(out / "report.md");
  CHECK(report.find("# salsa reproduce --seeds 2") != std::string::npos);
  CHECK(report.find("## The paper's claims over seeds") != std::string::npos);
  CHECK(report.find("| seeds where it holds | 95 % interval (Wilson) |") != std::string::npos);
  CHECK(report.find("## Pooled over seeds") != std::string::npos);
  const auto stats = nlohmann::json::parse(test::read_file(out / "stats.json"));
  CHECK(stats.dump().find("\"episodes\":6") != std::string::npos);  // 2 seeds x 3 episodes per robot
}
