// Claims counted over seeds and evaluations pooled over seeds, on hand-made
// inputs whose counts and Wilson intervals are worked out by hand.
#include "salsa/eval/seed_claims.hpp"

#include <doctest/doctest.h>

#include <stdexcept>

using namespace salsa;

namespace {

PaperClaim claim(const std::string& name, bool agrees) { return {name, "yes", "", {}, agrees, ""}; }

EvaluationSample sample(const std::string& source, int episodes, int finished, int collision,
                        std::vector<std::vector<double>> values) {
  EvaluationSample s;
  s.label = "basic";
  s.source = source;
  s.episodes = episodes;
  s.finished = finished;
  s.collision = collision;
  s.out_of_bounds = episodes - finished - collision;
  s.threshold_reached = finished;
  s.values = std::move(values);
  return s;
}

}  // namespace

TEST_CASE("tally_claims counts the seeds where each claim holds, with the Wilson interval") {
  const std::vector<std::vector<PaperClaim>> per_seed = {
      {claim("a", true), claim("b", false)},
      {claim("a", true), claim("b", false)},
      {claim("a", false), claim("b", false)},
  };
  const auto t = tally_claims(per_seed);
  REQUIRE(t.size() == 2);
  CHECK(t[0].claim == "a");
  CHECK(t[0].holds == 2);
  CHECK(t[0].seeds == 3);
  // 2 of 3: centre (2/3 + z^2/6) / (1 + z^2/3) = 0.5731, half width 0.3654 (z = 1.96).
  CHECK(t[0].interval.lower == doctest::Approx(0.2077).epsilon(1e-3));
  CHECK(t[0].interval.upper == doctest::Approx(0.9385).epsilon(1e-3));
  // 0 of 3: [0, z^2/3 / (1 + z^2/3)] = [0, 0.5615].
  CHECK(t[1].holds == 0);
  CHECK(t[1].interval.lower == doctest::Approx(0.0));
  CHECK(t[1].interval.upper == doctest::Approx(0.5615).epsilon(1e-3));
  const std::string md = claim_tally_markdown(t);
  CHECK(md.find("| a | yes | 2/3 | [21 %, 94 %] |") != std::string::npos);
  CHECK(md.find("| b | yes | 0/3 | [0 %, 56 %] |") != std::string::npos);
}

TEST_CASE("tally_claims refuses seeds whose claims differ, naming the seed") {
  CHECK_THROWS_WITH_AS(tally_claims({}), "tally_claims: no seed to count", std::invalid_argument);
  CHECK_THROWS_WITH_AS(tally_claims({{claim("a", true)}, {claim("a", true), claim("b", true)}}),
                       "tally_claims: seed 1 has 2 claims, seed 0 has 1", std::invalid_argument);
  CHECK_THROWS_WITH_AS(tally_claims({{claim("a", true)}, {claim("c", true)}}),
                       "tally_claims: claim 0 of seed 1 is 'c', of seed 0 'a'", std::invalid_argument);
}

TEST_CASE("pool_samples adds the counts and concatenates the values in seed order") {
  const auto pooled = pool_samples({sample("s1/episodes.csv", 3, 2, 1, {{1, 2, 3}, {0.5}}),
                                    sample("s2/episodes.csv", 2, 2, 0, {{4, 5}, {}})},
                                   "basic (2 seeds)");
  CHECK(pooled.label == "basic (2 seeds)");
  CHECK(pooled.source == "s1/episodes.csv,s2/episodes.csv");
  CHECK(pooled.episodes == 5);
  CHECK(pooled.finished == 4);
  CHECK(pooled.collision == 1);
  CHECK(pooled.out_of_bounds == 0);
  CHECK(pooled.threshold_reached == 4);
  REQUIRE(pooled.values.size() == 2);
  CHECK(pooled.values[0] == std::vector<double>{1, 2, 3, 4, 5});
  CHECK(pooled.values[1] == std::vector<double>{0.5});
  CHECK_THROWS_WITH_AS(pool_samples({}, "x"), "pool_samples: no sample to pool", std::invalid_argument);
  CHECK_THROWS_WITH_AS(pool_samples({sample("a", 1, 1, 0, {{1}}), sample("b", 1, 1, 0, {{1}, {2}})}, "x"),
                       "pool_samples: b has 2 metrics, a has 1", std::invalid_argument);
}
