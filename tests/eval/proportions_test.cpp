// The proportion statistics against values worked out by hand (the formulas of
// proportions.hpp evaluated on paper / in a calculator) and against R's
// fisher.test on textbook tables.
#include "salsa/eval/proportions.hpp"

#include <doctest/doctest.h>

#include <stdexcept>

using namespace salsa;

TEST_CASE("wilson_interval: 2 of 3 is [20.8 %, 93.9 %]") {
  // p = 2/3, z^2 = 3.8415: centre (0.6667 + 0.6402) / 2.2805 = 0.5731,
  // half 1.96 sqrt(0.07407 + 0.10671) / 2.2805 = 0.3654.
  const ProportionInterval i = wilson_interval(2, 3);
  CHECK(i.estimate == doctest::Approx(2.0 / 3.0));
  CHECK(i.lower == doctest::Approx(0.2076596).epsilon(1e-6));
  CHECK(i.upper == doctest::Approx(0.9385081).epsilon(1e-6));
}

TEST_CASE("wilson_interval: 59 of 100, and the ends k = 0 and k = n stay inside [0, 1]") {
  const ProportionInterval i = wilson_interval(59, 100);
  CHECK(i.lower == doctest::Approx(0.4920143).epsilon(1e-6));
  CHECK(i.upper == doctest::Approx(0.6813269).epsilon(1e-6));
  // k = 0: [0, z^2 / (n + z^2)] = [0, 3.8415 / 13.8415]
  const ProportionInterval zero = wilson_interval(0, 10);
  CHECK(zero.lower == 0.0);
  CHECK(zero.upper == doctest::Approx(0.2775328).epsilon(1e-6));
  const ProportionInterval all = wilson_interval(10, 10);
  CHECK(all.upper == 1.0);
  CHECK(all.lower == doctest::Approx(1.0 - 0.2775328).epsilon(1e-6));
}

TEST_CASE("wilson_interval: a wider z gives a wider interval") {
  const ProportionInterval z95 = wilson_interval(30, 100);
  const ProportionInterval z99 = wilson_interval(30, 100, 2.5758293035489);
  CHECK(z99.lower < z95.lower);
  CHECK(z99.upper > z95.upper);
}

TEST_CASE("two_proportion_z_test: 32 of 100 against 59 of 100") {
  // pooled p = 0.455, se = sqrt(0.455 * 0.545 * 0.02) = 0.070425, z = -0.27 / se = -3.8339
  const ProportionTest t = two_proportion_z_test(32, 100, 59, 100);
  CHECK(t.difference == doctest::Approx(-0.27));
  CHECK(t.statistic == doctest::Approx(-3.8339356).epsilon(1e-6));
  CHECK(t.p_value == doctest::Approx(1.2610916e-4).epsilon(1e-5));
  // symmetric in the two samples, up to the sign of z
  const ProportionTest u = two_proportion_z_test(59, 100, 32, 100);
  CHECK(u.statistic == doctest::Approx(3.8339356).epsilon(1e-6));
  CHECK(u.p_value == doctest::Approx(t.p_value));
}

TEST_CASE("two_proportion_z_test: equal proportions give p = 1, and all-zero samples are no evidence") {
  CHECK(two_proportion_z_test(20, 100, 40, 200).p_value == doctest::Approx(1.0));
  const ProportionTest none = two_proportion_z_test(0, 200, 0, 200);
  CHECK(none.statistic == 0.0);
  CHECK(none.p_value == 1.0);
}

TEST_CASE("fisher_exact_test: the tea-tasting table and the dieting table") {
  // [[3, 1], [1, 3]]: tables x = 0..4 have probabilities 1, 16, 36, 16, 1 over 70;
  // those no more likely than 16/70 sum to 34/70 = 0.4857 (R: 0.4857).
  CHECK(fisher_exact_test(3, 4, 1, 4).p_value == doctest::Approx(34.0 / 70.0));
  // [[1, 9], [11, 3]]: R's fisher.test gives p = 0.002759.
  CHECK(fisher_exact_test(1, 10, 11, 14).p_value == doctest::Approx(0.0027594).epsilon(1e-4));
  // the observed table is the most likely one: p = 1
  CHECK(fisher_exact_test(2, 4, 2, 4).p_value == doctest::Approx(1.0));
}

TEST_CASE("fisher_exact_test: 0 of 200 against 4 of 200 is not significant at 0.05, the z-test says it is") {
  // Fisher: P(x = 0) = P(x = 4) = C(200,4) / C(400,4) each, about 0.0616, so p = 0.1231.
  CHECK(fisher_exact_test(0, 200, 4, 200).p_value == doctest::Approx(0.1231227).epsilon(1e-5));
  CHECK(two_proportion_z_test(0, 200, 4, 200).p_value < 0.05);
}

TEST_CASE("the proportion statistics refuse impossible counts with a message") {
  CHECK_THROWS_WITH_AS(wilson_interval(5, 4), doctest::Contains("need 0 <= k <= n"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(wilson_interval(0, 0), doctest::Contains("n >= 1"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(wilson_interval(1, 2, 0.0), doctest::Contains("z must be positive"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(two_proportion_z_test(-1, 4, 1, 4), doctest::Contains("k = -1"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(fisher_exact_test(1, 4, 5, 4), doctest::Contains("fisher_exact_test"),
                       std::invalid_argument);
}
