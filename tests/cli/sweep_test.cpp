// End-to-end tests of `salsa sweep` on test-sized configs: the files, the
// ranking, reuse of finished points, --force, and bad configs.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "cli_run.hpp"
#include "salsa/eval/csv.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

const std::string kTinyConfig = std::string(SALSA_SOURCE_DIR) + "/benchmarks/configs/sweep_tiny.json";

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// Writes `text` to dir/name and returns the path.
fs::path write_config(const fs::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return dir / name;
}

// Runs `salsa sweep --config FILE` into dir/out.
test::CommandResult sweep(const fs::path& config, const fs::path& dir, const std::string& extra = "") {
  return test::run_salsa(
      "sweep --config " + quoted(config) + " --threads 1 --out " + quoted(dir / "out") + " " + extra, dir);
}

}  // namespace

TEST_CASE(
    "sweep: a 2 x 2 grid writes runs.csv, ranking.csv (ranked) and summary.md, a rerun reuses the points") {
  const fs::path dir = test::scratch_dir("sweep_grid");
  const auto r = sweep(kTinyConfig, dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("| rank | point |") != std::string::npos);
  const CsvTable runs = CsvTable::read(dir / "out" / "runs.csv");
  CHECK(runs.row_count() == 4);
  for (const char* c : {"point", "seed", "batch", "lr", "success_rate", "max_norm_risk", "cei_effort",
                        "episodes_to_95", "final_train_return", "eval_return", "train_episodes"})
    CHECK(runs.has_column(c));
  CHECK(runs.column("point")[0] == "01_batch=10_lr=3e-04");
  CHECK(runs.column("train_episodes")[3] == "40");
  CHECK(runs.column("eval_episodes")[0] == "2");
  const CsvTable ranking = CsvTable::read(dir / "out" / "ranking.csv");
  REQUIRE(ranking.row_count() == 4);
  CHECK(ranking.columns()[0] == "rank");
  const auto success = ranking.numeric_column("success_rate");
  const auto risk = ranking.numeric_column("max_norm_risk");
  for (std::size_t i = 1; i < 4; ++i) {  // success non-increasing; within a tie, risk non-decreasing
    REQUIRE(success[i]);
    CHECK(*success[i] <= *success[i - 1]);
    if (*success[i] == *success[i - 1] && risk[i] && risk[i - 1]) CHECK(*risk[i] >= *risk[i - 1]);
  }
  for (const char* p : {"points/01_batch=10_lr=3e-04/seed-1/train/policy.bin",
                        "points/04_batch=20_lr=0.003/seed-1/eval/episodes.csv",
                        "points/02_batch=10_lr=0.003/seed-1/run.json"})
    CHECK(fs::exists(dir / "out" / p));
  const std::string summary = test::read_file(dir / "out" / "summary.md");
  CHECK(summary.find("Ranked by success_rate, max_norm_risk, cei_effort") != std::string::npos);
  CHECK(summary.find("salsa sweep --config") != std::string::npos);

  const std::string ranking_before = test::read_file(dir / "out" / "ranking.csv");
  const auto again = sweep(kTinyConfig, dir);
  REQUIRE(again.exit_code == 0);
  CHECK(again.err.find("done earlier: reusing") != std::string::npos);
  CHECK(again.err.find("training:") == std::string::npos);
  CHECK(test::read_file(dir / "out" / "ranking.csv") == ranking_before);
  const auto forced = sweep(kTinyConfig, dir, "--force");
  REQUIRE(forced.exit_code == 0);
  CHECK(forced.err.find("reusing") == std::string::npos);
  CHECK(forced.err.find("training:") != std::string::npos);
  CHECK(test::read_file(dir / "out" / "ranking.csv") == ranking_before);  // --no-wall-time: same bytes
}

TEST_CASE("sweep: a point folder made by other options is refused, not silently reused") {
  const fs::path dir = test::scratch_dir("sweep_mismatch");
  const std::string one = R"({"base": {"episodes": 20, "hidden": "8", "curriculum-none": 20},
                              "grid": {"lr": [0.001]}, "eval_episodes": 1})";
  REQUIRE(sweep(write_config(dir, "a.json", one), dir).exit_code == 0);
  std::string other = one;
  other.replace(other.find("\"episodes\": 20"), 14, "\"episodes\": 40");
  const auto r = sweep(write_config(dir, "b.json", other), dir);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("holds a run made with other options") != std::string::npos);
  CHECK(r.err.find("pass --force") != std::string::npos);
}

TEST_CASE("sweep: random search draws reproducible points, --dry-run runs nothing") {
  const fs::path dir = test::scratch_dir("sweep_random");
  const fs::path config = write_config(dir, "r.json", R"({"base": {"episodes": 20},
      "random": {"samples": 3, "seed": 4, "lr": {"log_uniform": [1e-4, 1e-2]}, "batch": {"int_uniform": [5, 40]},
                 "entropy-coef": {"choice": [0, 0.01]}}})");
  const auto a = sweep(config, dir, "--dry-run");
  INFO(a.err);
  REQUIRE(a.exit_code == 0);
  CHECK(a.out.find("3 points x 1 seeds") != std::string::npos);
  CHECK(a.out.find("01_batch=") != std::string::npos);
  CHECK(a.out.find("--lr ") != std::string::npos);
  CHECK(sweep(config, dir, "--dry-run").out == a.out);
  CHECK_FALSE(fs::exists(dir / "out"));
}

TEST_CASE("sweep: bad configs name the file and the key, and nothing is written") {
  const fs::path dir = test::scratch_dir("sweep_bad");
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"{\"base\": {\"trainer\": \"reinforce\",}\n}", "malformed JSON at line 1, column 34"},
      {"{\"grid\": {}}", "grid: is empty"},
      {"{\"grid\": {\"lr\": []}}", "grid.lr: must be a non-empty list"},
      {"{\"gird\": {\"lr\": [1]}}", "key 'gird' is unknown; valid keys: description, base, grid"},
      {"{\"grid\": {\"learning-rate\": [1]}}",
       "grid: 'learning-rate' is not a salsa train option; valid: trainer"},
      {"{\"base\": {\"seed\": 3}, \"grid\": {\"lr\": [1]}}", "base: 'seed' is set by the experiment itself"},
      {"{\"base\": {\"episodes\": null}, \"grid\": {\"lr\": [1]}}", "base.episodes: null is not a value"},
      {"{\"grid\": {\"lr\": [1]}, \"random\": {\"samples\": 1}}", "give exactly one of 'grid'"},
      {"{\"random\": {\"samples\": 2, \"lr\": {\"gauss\": [1, 2]}}}", "distribution 'gauss' is unknown"},
      {"{\"random\": {\"samples\": 2, \"lr\": {\"log_uniform\": [0, 1]}}}", "needs low < high and low > 0"},
      {"{\"random\": {\"lr\": {\"uniform\": [0, 1]}}}", "random.samples: required"},
      {"{\"grid\": {\"lr\": [1]}, \"seeds\": []}", "seeds: is empty"},
      {"{\"grid\": {\"lr\": [1]}, \"rank_by\": [\"speed\"]}", "rank_by: metric 'speed': unknown"},
      {"[1, 2]", "the top level must be a JSON object"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const fs::path config = write_config(dir, "bad" + std::to_string(i++) + ".json", c.text);
    const auto r = sweep(config, dir);
    INFO(c.text);
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("salsa sweep: error: " + config.string()) != std::string::npos);
    CHECK(r.err.find(c.message) != std::string::npos);
  }
  CHECK_FALSE(fs::exists(dir / "out"));
  const auto missing = sweep(dir / "none.json", dir);
  CHECK(missing.exit_code == 2);
  CHECK(missing.err.find("cannot be read") != std::string::npos);
}
