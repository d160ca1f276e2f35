// End-to-end tests of `salsa evaluate` on tiny runs.
#include <doctest/doctest.h>

#include <filesystem>

#include "cli_run.hpp"
#include "salsa/eval/csv.hpp"

using namespace salsa;
namespace fs = std::filesystem;

TEST_CASE("evaluate social-forces writes the contract's files; thread count changes no byte") {
  const fs::path dir = test::scratch_dir("evaluate_sf");
  const std::string common = "evaluate --robot social-forces --episodes 4 --seed 2 --no-wall-time ";
  const auto a = test::run_salsa(common + "--threads 1 --out '" + (dir / "t1").string() + "'", dir);
  const auto b = test::run_salsa(common + "--threads 2 --no-traces --out '" + (dir / "t2").string() + "'", dir);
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

TEST_CASE("evaluate refuses an unknown robot and bad counts with one line") {
  const fs::path dir = test::scratch_dir("evaluate_bad");
  const std::pair<std::string, std::string> cases[] = {
      {"--robot roomba", "unknown robot 'roomba'; valid: social-forces"},
      {"--episodes 0", "--episodes 0: must be a positive number"},
  };
  for (const auto& [args, expected] : cases) {
    const auto r = test::run_salsa("evaluate " + args + " --out '" + (dir / "o").string() + "'", dir);
    INFO(args << " -> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(test::line_count(r.err) == 1);
    CHECK(r.err.find(expected) != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "o" / "episodes.csv"));
  }
}
