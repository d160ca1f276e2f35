// End-to-end tests of `salsa fidelity` on tiny simulate runs, and its refusals.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "cli_run.hpp"
#include "salsa/eval/csv.hpp"

namespace fs = std::filesystem;
using namespace salsa;

TEST_CASE("fidelity: two tiny simulate runs give one csv row per backend and scenario and a verdict") {
  const fs::path dir = test::scratch_dir("fidelity_ok");
  const std::string sim =
      "simulate --scenario different_sides --episodes 3 --seed 4 --no-traces --threads 2 ";
  REQUIRE(test::run_salsa(sim + "--out '" + (dir / "a").string() + "'", dir).exit_code == 0);
  REQUIRE(test::run_salsa(sim + "--out '" + (dir / "b").string() + "'", dir).exit_code == 0);
  const auto r = test::run_salsa("fidelity --reference '" + (dir / "a").string() + "' --candidates '" +
                                     (dir / "b").string() + "' --out '" + (dir / "out").string() + "'",
                                 dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  // The same backend on the same seed: identical outcomes, so every test has z = 0 and agrees.
  CHECK(r.out.find("sqp agrees with sqp**: 0 of 2 comparisons differ") != std::string::npos);
  const CsvTable t = CsvTable::read(dir / "out" / "fidelity.csv");
  REQUIRE(t.row_count() == 2);
  CHECK(t.column("scenario")[1] == "different_sides");
  CHECK(t.column("salsa_p")[0].empty());  // the reference row has no test
  CHECK(t.column("salsa_z")[1] == "0");
  CHECK(fs::exists(dir / "out" / "fidelity.md"));
}

TEST_CASE("fidelity: bad input is refused with one line naming the problem, and nothing is written") {
  const fs::path dir = test::scratch_dir("fidelity_bad");
  const std::string sim = "simulate --scenario different_sides --episodes 2 --no-traces --threads 1 ";
  REQUIRE(test::run_salsa(sim + "--seed 1 --out '" + (dir / "a").string() + "'", dir).exit_code == 0);
  REQUIRE(test::run_salsa(sim + "--seed 2 --out '" + (dir / "b").string() + "'", dir).exit_code == 0);
  REQUIRE(test::run_salsa("simulate --scenario symmetric --episodes 2 --no-traces --seed 1 --out '" +
                              (dir / "c").string() + "'",
                          dir)
              .exit_code == 0);
  const std::string out = " --out '" + (dir / "out").string() + "'";
  test::check_refused("fidelity --reference '" + (dir / "a").string() + "'" + out,
                      "give --reference DIR and --candidates", dir);
  test::check_refused("fidelity --reference '" + (dir / "missing").string() + "' --candidates '" +
                          (dir / "a").string() + "'" + out,
                      "config.json does not exist", dir);
  test::check_refused(
      "fidelity --reference '" + (dir / "a").string() + "' --candidates '" + (dir / "b").string() + "'" + out,
      "was run with seed 2, the reference with seed 1", dir);
  test::check_refused(
      "fidelity --reference '" + (dir / "a").string() + "' --candidates '" + (dir / "c").string() + "'" + out,
      "has no scenario different_sides", dir);
  test::check_refused("fidelity --reference '" + (dir / "a").string() + "' --candidates '" +
                          (dir / "a").string() + "' --alpha 2" + out,
                      "--alpha must be in (0, 1)", dir);
  CHECK_FALSE(fs::exists(dir / "out"));
}
