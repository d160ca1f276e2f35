// End-to-end tests of `salsa simulate` on tiny runs, and its bad-input messages.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "cli_run.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/eval/result_files.hpp"

using namespace salsa;
namespace fs = std::filesystem;

TEST_CASE("simulate writes episodes.csv, traces.csv and config.json with the contract's columns") {
  const fs::path dir = test::scratch_dir("simulate_tiny");
  const auto r = test::run_salsa(
      "simulate --scenario different_sides --episodes 2 --threads 2 --out '" + (dir / "out").string() + "'",
      dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("| different_sides | 2 |") != std::string::npos);
  const CsvTable episodes = CsvTable::read(dir / "out" / "episodes.csv");
  CHECK(episodes.columns() == episode_columns());
  REQUIRE(episodes.row_count() == 2);
  for (const auto& e : episodes.column("end_state"))
    CHECK((e == "finished" || e == "collision" || e == "out_of_bounds" || e == "timeout"));
  for (const auto& v : episodes.numeric_column("max_norm_risk_0")) CHECK(v.has_value());
  const CsvTable traces = CsvTable::read(dir / "out" / "traces.csv");
  for (const char* c : {"t", "agent", "x", "y", "heading", "v_lon", "v_lat", "u0", "u1", "u2", "risk_before",
                        "risk_after", "replanned", "plan_mean_x"})
    CHECK(traces.has_column(c));
  CHECK(traces.row_count() > 400);
  CHECK(fs::exists(dir / "out" / "config.json"));
}

TEST_CASE("simulate with 1 and 2 threads gives byte-identical episodes.csv") {
  const fs::path dir = test::scratch_dir("simulate_threads");
  const std::string common =
      "simulate --scenario different_sides --episodes 6 --seed 5 --no-traces --no-wall-time ";
  const auto a = test::run_salsa(common + "--threads 1 --out '" + (dir / "t1").string() + "'", dir);
  const auto b = test::run_salsa(common + "--threads 2 --out '" + (dir / "t2").string() + "'", dir);
  REQUIRE(a.exit_code == 0);
  REQUIRE(b.exit_code == 0);
  const std::string e1 = test::read_file(dir / "t1" / "episodes.csv");
  CHECK(e1.size() > 100);
  CHECK(e1 == test::read_file(dir / "t2" / "episodes.csv"));
  // A different seed gives different episodes (the check above can fail).
  const auto c = test::run_salsa(
      "simulate --scenario different_sides --episodes 6 --seed 6 --no-traces --no-wall-time --out '" +
          (dir / "s6").string() + "'",
      dir);
  REQUIRE(c.exit_code == 0);
  CHECK(e1 != test::read_file(dir / "s6" / "episodes.csv"));
}

TEST_CASE(
    "simulate in chunks of 3 and of 1024, on 1 and 2 threads: the same bytes, traces and detail included") {
  const fs::path dir = test::scratch_dir("simulate_chunks");
  // 5 scenarios x 2 = 10 slots: chunks of 3, 3, 3 and 1; episode 1 of each scenario is slot 1, 3, 5, 7, 9.
  const std::string common =
      "simulate --scenario all --episodes 2 --seed 5 --no-wall-time --trace-detail 1-1 ";
  test::check_chunks_match_whole_run(common, dir);
  CHECK(CsvTable::read(dir / "whole" / "episodes.csv").row_count() == 10);
  // The switch is checked: a bad value is refused with one line.
  const test::ScopedEnv bad("SALSA_EPISODE_CHUNK", "0");
  test::check_refused("simulate --scenario symmetric --episodes 1 --out '" + (dir / "bad").string() + "'",
                      "SALSA_EPISODE_CHUNK '0': must be a positive number of episodes", dir);
  CHECK_FALSE(fs::exists(dir / "bad"));
}

#ifdef SALSA_HAVE_IPOPT
TEST_CASE("simulate --planner ipopt runs every scenario, silently, the same on 1 and 2 threads") {
  const fs::path dir = test::scratch_dir("simulate_ipopt");
  const auto r = test::run_salsa(
      "simulate --scenario all --episodes 1 --planner ipopt --threads 2 "
      "--no-traces --no-wall-time --out '" +
          (dir / "all").string() + "'",
      dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("Ipopt") == std::string::npos);  // no banner, no iteration log
  CHECK(r.out.find("EXIT") == std::string::npos);
  const CsvTable episodes = CsvTable::read(dir / "all" / "episodes.csv");
  REQUIRE(episodes.row_count() == 5);
  for (const char* s : {"symmetric", "different_belief_bias", "same_belief_bias", "different_sides",
                        "different_risk_thresholds"})
    CHECK(r.out.find(std::string("| ") + s + " | 1 |") != std::string::npos);
  for (const auto& v : episodes.numeric_column("replans_0")) CHECK(v.has_value());
  CHECK(test::read_file(dir / "all" / "config.json").find("ipopt") != std::string::npos);
  const std::string common =
      "simulate --scenario different_belief_bias --episodes 2 --seed 3 --planner ipopt "
      "--no-traces --no-wall-time ";
  const auto a = test::run_salsa(common + "--threads 1 --out '" + (dir / "t1").string() + "'", dir);
  const auto b = test::run_salsa(common + "--threads 2 --out '" + (dir / "t2").string() + "'", dir);
  REQUIRE(a.exit_code == 0);
  REQUIRE(b.exit_code == 0);
  CHECK(test::read_file(dir / "t1" / "episodes.csv") == test::read_file(dir / "t2" / "episodes.csv"));
  // The restarts of the diagnostic reference are recorded in config.json.
  CHECK(test::read_file(dir / "t1" / "config.json").find("\"restarts\": 0") != std::string::npos);
  const auto c = test::run_salsa(
      "simulate --scenario different_sides --episodes 1 --planner ipopt --ipopt-restarts 4 --no-traces --out "
      "'" +
          (dir / "restarts").string() + "'",
      dir);
  REQUIRE(c.exit_code == 0);
  CHECK(test::read_file(dir / "restarts" / "config.json").find("\"restarts\": 4") != std::string::npos);
}
#endif

TEST_CASE("simulate refuses bad input with one line naming the problem and writes nothing") {
  const fs::path dir = test::scratch_dir("simulate_bad");
  struct Case {
    std::string args;
    std::string expected;
  };
  fs::create_directories(dir / "a_file_parent");
  { std::ofstream(dir / "a_file") << "x"; }
  const Case cases[] = {
      {"--scenario sideways", "unknown scenario 'sideways'; valid: symmetric"},
      {"--episodes 0", "--episodes 0: must be a positive number"},
      {"--episodes -3", "--episodes -3: must be a positive number"},
      {"--frobnicate", "frobnicate"},
      {"--threads -1", "--threads -1: must be >= 0"},
      {"--planner ipot", "--planner 'ipot': unknown; valid: sqp, slsqp, mma, ccsaq, ipopt"},
      {"--ipopt-restarts 2", "--ipopt-restarts 2: needs --planner ipopt"},
#ifndef SALSA_HAVE_IPOPT
      {"--planner ipopt", "--planner ipopt: this build has no IPOPT"},
#else
      {"--planner ipopt --ipopt-restarts 5", "IpoptOptions::restarts"},
#endif
  };
  for (const auto& c : cases) {
    const fs::path out = dir / "out";
    fs::remove_all(out);
    const auto r = test::run_salsa("simulate " + c.args + " --out '" + out.string() + "'", dir);
    INFO(c.args << " -> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(test::line_count(r.err) == 1);
    CHECK(r.err.find(c.expected) != std::string::npos);
    CHECK_FALSE(fs::exists(out / "episodes.csv"));
    CHECK_FALSE(fs::exists(out / "config.json"));
  }
  // An --out below a regular file cannot be created.
  const auto r =
      test::run_salsa("simulate --episodes 1 --out '" + (dir / "a_file" / "sub").string() + "'", dir);
  INFO(r.err);
  CHECK(r.exit_code == 2);
  CHECK(test::line_count(r.err) == 1);
  CHECK(r.err.find("cannot create the folder") != std::string::npos);
}

TEST_CASE("salsa without a command or with an unknown one explains itself") {
  const fs::path dir = test::scratch_dir("salsa_usage");
  const auto none = test::run_salsa("", dir);
  CHECK(none.exit_code == 2);
  CHECK(none.err.find("usage: salsa <command>") != std::string::npos);
  const auto unknown = test::run_salsa("dance", dir);
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.err.find("unknown command 'dance'; valid: simulate") != std::string::npos);
  const auto help = test::run_salsa("simulate --help", dir);
  CHECK(help.exit_code == 0);
  CHECK(help.out.find("--scenario") != std::string::npos);
}
