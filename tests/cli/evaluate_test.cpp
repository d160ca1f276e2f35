// End-to-end tests of `salsa evaluate` on tiny runs.
#include <doctest/doctest.h>

#include <filesystem>

#include "cli_run.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/nn/checkpoint.hpp"

using namespace salsa;
namespace fs = std::filesystem;

TEST_CASE("evaluate social-forces writes the contract's files, thread count changes no byte") {
  const fs::path dir = test::scratch_dir("evaluate_sf");
  const std::string common = "evaluate --robot social-forces --episodes 4 --seed 2 --no-wall-time ";
  const auto a = test::run_salsa(common + "--threads 1 --out '" + (dir / "t1").string() + "'", dir);
  const auto b =
      test::run_salsa(common + "--threads 2 --no-traces --out '" + (dir / "t2").string() + "'", dir);
  INFO(a.err);
  REQUIRE(a.exit_code == 0);
  REQUIRE(b.exit_code == 0);
  CHECK(a.out.find("4 episodes: ") != std::string::npos);
  CHECK(a.out.find("| max_norm_risk_0 | 4 |") != std::string::npos);
  const std::string e1 = test::read_file(dir / "t1" / "episodes.csv");
  CHECK(e1 == test::read_file(dir / "t2" / "episodes.csv"));
  const CsvTable t = CsvTable::read(dir / "t1" / "episodes.csv");
  for (const auto& r : t.column("robot")) CHECK(r == "social-forces");
  for (const auto& v : t.numeric_column("robot_finish_s")) CHECK(v.has_value());
  CHECK(fs::exists(dir / "t1" / "traces.csv"));
  CHECK(fs::exists(dir / "t1" / "summary.md"));
}

TEST_CASE(
    "evaluate in chunks of 3 and of 1024, on 1 and 2 threads: the same bytes, traces and detail included") {
  const fs::path dir = test::scratch_dir("evaluate_chunks");
  // 7 episodes: chunks of 3, 3 and 1, a detailed trace in each.
  const std::string common =
      "evaluate --robot social-forces --episodes 7 --seed 2 --no-wall-time --trace-detail 1,3,6 ";
  test::check_chunks_match_whole_run(common, dir);
  CHECK(CsvTable::read(dir / "whole" / "episodes.csv").row_count() == 7);
}

TEST_CASE("evaluate refuses an unknown robot and bad counts with one line") {
  const fs::path dir = test::scratch_dir("evaluate_bad");
  const std::pair<std::string, std::string> cases[] = {
      {"--robot roomba", "unknown robot 'roomba'; valid: social-forces, policy"},
      {"--robot policy", "robot 'policy' needs --policy FILE"},
      {"--robot policy --policy /nonexistent/p.bin", "policy file '/nonexistent/p.bin' does not exist"},
      {"--episodes 0", "--episodes 0: must be a positive number"},
  };
  for (const auto& [args, expected] : cases) {
    test::check_refused("evaluate " + args + " --out '" + (dir / "o").string() + "'", expected, dir);
    CHECK_FALSE(fs::exists(dir / "o" / "episodes.csv"));
  }
}

TEST_CASE("evaluate runs a saved policy and refuses one of the wrong shape") {
  const fs::path dir = test::scratch_dir("evaluate_policy");
  PolicyOptions small;
  small.hidden_sizes = {16, 16};
  const Policy good(small);
  save_policy((dir / "good.bin").string(), good, init_params<float>(good, 3));
  small.obs_size = 5;
  const Policy bad(small);
  save_policy((dir / "bad.bin").string(), bad, init_params<float>(bad, 3));
  const auto r = test::run_salsa("evaluate --robot policy --policy '" + (dir / "good.bin").string() +
                                     "' --episodes 2 --no-traces --out '" + (dir / "o").string() + "'",
                                 dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const CsvTable t = CsvTable::read(dir / "o" / "episodes.csv");
  for (const auto& v : t.column("robot")) CHECK(v == "policy");
  const auto w = test::run_salsa("evaluate --robot policy --policy '" + (dir / "bad.bin").string() +
                                     "' --episodes 2 --out '" + (dir / "o2").string() + "'",
                                 dir);
  CHECK(w.exit_code == 2);
  CHECK(w.err.find("maps 5 observations to 2 actions; the robot needs 13 -> 2") != std::string::npos);
}
