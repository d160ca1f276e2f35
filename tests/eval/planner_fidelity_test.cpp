// The fidelity aggregation and verdict on hand-made episodes.csv text whose
// counts and tests are worked out by hand below.
#include "salsa/eval/planner_fidelity.hpp"

#include <doctest/doctest.h>

#include <stdexcept>
#include <string>

using namespace salsa;

namespace {

const char* const kHeader =
    "episode,scenario,end_state,switches_0,switches_1,replans_0,replans_1,solver_failures_0,solver_failures_"
    "1\n";

// `n` episodes of `scenario`, the first `salsas` with 2 and 3 switches (a
// salsa), the first `collisions` ending in a collision, the rest 0 and 1
// switches (no salsa); each pedestrian replans twice and fails once in a salsa.
std::string rows(const std::string& scenario, int n, int salsas, int collisions) {
  std::string s;
  for (int i = 0; i < n; ++i) {
    const bool salsa = i < salsas;
    s += std::to_string(i) + "," + scenario + "," + (i < collisions ? "collision" : "finished") + "," +
         (salsa ? "2,3" : "0,1") + ",2,2," + (salsa ? "1,1" : "0,0") + "\n";
  }
  return s;
}

}  // namespace

TEST_CASE("scenario_outcomes: counts per scenario in order of appearance") {
  const CsvTable t =
      CsvTable::parse(std::string(kHeader) + rows("b", 10, 4, 1) + rows("a", 5, 0, 0), "test.csv");
  const auto o = scenario_outcomes(t);
  REQUIRE(o.size() == 2);
  CHECK(o[0].scenario == "b");
  CHECK(o[0].episodes == 10);
  CHECK(o[0].salsas == 4);
  CHECK(o[0].collisions == 1);
  CHECK(o[0].finished == 9);
  // switches per pedestrian: 4 salsa episodes give one 2 and one 3+, 6 others one 0 and one 1
  CHECK(o[0].switches == std::array<long, 4>{6, 6, 4, 4});
  CHECK(o[0].replans == 40);         // 10 episodes x 2 pedestrians x 2 replans
  CHECK(o[0].solves == 40 + 20);     // + each pedestrian's first plan
  CHECK(o[0].solver_failures == 8);  // 4 salsa episodes x 2
  CHECK(o[1].scenario == "a");
  CHECK(o[1].salsas == 0);
}

TEST_CASE("ScenarioOutcomes::add_episode: one episode's counts, switches capped at 3") {
  ScenarioOutcomes o;
  o.add_episode("timeout", {5, 2}, {3, 1}, {1, 0});
  CHECK(o.episodes == 1);
  CHECK(o.timeouts == 1);
  CHECK(o.salsas == 1);                                  // both switched >= 2 times
  CHECK(o.switches == std::array<long, 4>{0, 0, 1, 1});  // 5 counts as 3+
  CHECK(o.replans == 4);
  CHECK(o.solves == 6);
  CHECK(o.solver_failures == 1);
  o.add_episode("out_of_bounds", {2, 1}, {0, 0}, {0, 0});
  CHECK(o.out_of_bounds == 1);
  CHECK(o.salsas == 1);  // one pedestrian switched once: no salsa
  CHECK_THROWS_WITH_AS(o.add_episode("lost", {0, 0}, {0, 0}, {0, 0}), "unknown end_state 'lost'",
                       std::invalid_argument);
  CHECK(o.episodes == 2);  // the refused episode is not counted
}

TEST_CASE("scenario_outcomes: a missing column or a bad count is refused naming the file") {
  CHECK_THROWS_WITH_AS(scenario_outcomes(CsvTable::parse("episode,scenario\n0,a\n", "x.csv")),
                       doctest::Contains("x.csv: no column end_state"), std::runtime_error);
  const std::string bad = std::string(kHeader) + "0,a,finished,1.5,0,0,0,0,0\n";
  CHECK_THROWS_WITH_AS(scenario_outcomes(CsvTable::parse(bad, "y.csv")),
                       doctest::Contains("y.csv:2: column switches_0 must be a whole number"),
                       std::runtime_error);
  const std::string end = std::string(kHeader) + "0,a,exploded,0,0,0,0,0,0\n";
  CHECK_THROWS_WITH_AS(scenario_outcomes(CsvTable::parse(end, "z.csv")),
                       doctest::Contains("unknown end_state 'exploded'"), std::runtime_error);
}

TEST_CASE("compare_fidelity: 32 of 100 against 59 of 100 differs, 39 against 40 agrees") {
  // Scenario s: salsa z = -3.834, p = 1.26e-4, x 4 comparisons = 5.0e-4 < 0.05: differs.
  // Scenario t: 39 vs 40 of 100: z = -0.145, p = 0.885: agrees. Collisions 0 vs 0: p = 1.
  const auto ref = scenario_outcomes(
      CsvTable::parse(std::string(kHeader) + rows("s", 100, 59, 0) + rows("t", 100, 40, 0), "ref.csv"));
  const auto cand = scenario_outcomes(
      CsvTable::parse(std::string(kHeader) + rows("s", 100, 32, 0) + rows("t", 100, 39, 0), "cand.csv"));
  const FidelityVerdict v = compare_fidelity(ref, cand);
  CHECK(v.comparisons_count == 4);
  REQUIRE(v.comparisons.size() == 4);
  CHECK(v.comparisons[0].scenario == "s");
  CHECK(v.comparisons[0].rate == "salsa");
  CHECK(v.comparisons[0].z.statistic == doctest::Approx(-3.8339356).epsilon(1e-6));
  CHECK(v.comparisons[0].p_bonferroni == doctest::Approx(4 * 1.2610916e-4).epsilon(1e-5));
  CHECK_FALSE(v.comparisons[0].agrees);
  CHECK(v.comparisons[1].rate == "collision");
  CHECK(v.comparisons[1].z.p_value == 1.0);
  CHECK(v.comparisons[2].agrees);
  CHECK_FALSE(v.agrees);
  // without scenario s the candidate agrees
  const FidelityVerdict w = compare_fidelity({ref[1]}, {cand[1]});
  CHECK(w.agrees);
  CHECK(w.comparisons_count == 2);
}

TEST_CASE("compare_fidelity: a missing scenario or another episode count is refused") {
  const auto ref = scenario_outcomes(CsvTable::parse(std::string(kHeader) + rows("s", 10, 1, 0), "r"));
  const auto other = scenario_outcomes(CsvTable::parse(std::string(kHeader) + rows("u", 10, 1, 0), "c"));
  const auto shorter = scenario_outcomes(CsvTable::parse(std::string(kHeader) + rows("s", 9, 1, 0), "c"));
  CHECK_THROWS_WITH_AS(compare_fidelity(ref, other), doctest::Contains("has no scenario s"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(compare_fidelity(ref, shorter), doctest::Contains("10 reference episodes but 9"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(compare_fidelity(ref, ref, 1.5), doctest::Contains("alpha"), std::invalid_argument);
}
