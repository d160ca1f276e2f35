// The statistics over runs against values worked out by hand.
#include "salsa/eval/run_aggregates.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "salsa/eval/statistics.hpp"

using namespace salsa;

TEST_CASE("interquartile mean: floor(n / 4) cut from each end of the sorted runs") {
  const std::vector<double> eight = {8, 1, 7, 2, 6, 3, 5, 4};  // cut 2 + 2: mean(3, 4, 5, 6)
  CHECK(interquartile_mean(eight) == 4.5);
  const std::vector<double> five = {100, 1, 2, 3, 4};  // cut 1 + 1: mean(2, 3, 4)
  CHECK(interquartile_mean(five) == 3.0);
  const std::vector<double> three = {1, 2, 6};  // cut 0: the mean
  CHECK(interquartile_mean(three) == 3.0);
  const std::vector<double> ten = {0, 0, 1, 1, 1, 1, 1, 1, 10, 10};  // cut 2 + 2: six ones
  CHECK(interquartile_mean(ten) == 1.0);
  CHECK_THROWS_WITH_AS(interquartile_mean(std::vector<double>{}), doctest::Contains("the sample is empty"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(interquartile_mean(std::vector<double>{1, NAN}),
                       doctest::Contains("value 1 is not finite"), std::invalid_argument);
}

TEST_CASE("BootstrapOptions: each rule names its field") {
  BootstrapOptions o;
  std::string e;
  CHECK(o.is_valid(&e));
  o.resamples = 5;
  CHECK_FALSE(o.is_valid(&e));
  CHECK(e.find("BootstrapOptions::resamples") != std::string::npos);
  o = {};
  o.confidence = 1.0;
  CHECK_FALSE(o.is_valid(&e));
  CHECK(e.find("BootstrapOptions::confidence") != std::string::npos);
  CHECK_THROWS_WITH_AS(iqm_interval({1, 2}, o), doctest::Contains("BootstrapOptions::confidence"),
                       std::invalid_argument);
}

TEST_CASE("bootstrap: a constant sample has a zero-width interval, two values span [min, max]") {
  const IntervalEstimate c = iqm_interval({0.75, 0.75, 0.75}, {});  // exact in binary: 3 x 0.75 / 3
  CHECK(c.estimate == 0.75);
  CHECK(c.lower == 0.75);
  CHECK(c.upper == 0.75);
  CHECK(c.runs == 3);
  // {0, 1}: resampled means 0, 0.5, 1 with probabilities 1/4, 1/2, 1/4, so the 2.5 % and 97.5 %
  // quantiles of 2000 resamples are 0 and 1.
  const IntervalEstimate m = median_interval({0.0, 1.0}, {});
  CHECK(m.estimate == 0.5);
  CHECK(m.lower == 0.0);
  CHECK(m.upper == 1.0);
}

TEST_CASE("bootstrap: the resample indices are rng() % size, stratum by stratum") {
  // With 10 resamples and the 'first value' statistic, the percentile interval is the quantiles of the
  // first drawn index's values, recomputed here from the documented draw order.
  BootstrapOptions o;
  o.resamples = 10;
  o.seed = 7;
  const std::vector<std::vector<double>> strata = {{10, 20, 30}, {1, 2}};
  const IntervalEstimate got = stratified_bootstrap(
      strata, [](std::span<const double> v) { return v[0] + v[3]; }, o);
  std::mt19937_64 rng(7);
  std::vector<double> expected;
  for (int b = 0; b < 10; ++b) {
    double first = 0, fourth = 0;
    for (int i = 0; i < 3; ++i) {
      const double v = strata[0][rng() % 3];
      if (i == 0) first = v;
    }
    for (int i = 0; i < 2; ++i) {
      const double v = strata[1][rng() % 2];
      if (i == 0) fourth = v;
    }
    expected.push_back(first + fourth);
  }
  CHECK(got.estimate == 11.0);  // the pooled sample {10, 20, 30, 1, 2}: 10 + 1
  CHECK(got.lower == quantile(expected, 0.025));
  CHECK(got.upper == quantile(expected, 0.975));
  CHECK_THROWS_WITH_AS(stratified_bootstrap(
                           {}, [](std::span<const double>) { return 0.0; }, o),
                       doctest::Contains("no stratum"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(stratified_bootstrap(
                           {{1.0}, {}}, [](std::span<const double>) { return 0.0; }, o),
                       doctest::Contains("the sample is empty"), std::invalid_argument);
}

TEST_CASE("bootstrap: the same seed gives the same interval, another seed another") {
  const std::vector<double> runs = {0.1, 0.4, 0.35, 0.8, 0.9, 0.2, 0.55, 0.6, 0.95, 0.05};
  BootstrapOptions a, b;
  b.seed = 2;
  const IntervalEstimate x = iqm_interval(runs, a), y = iqm_interval(runs, a), z = iqm_interval(runs, b);
  CHECK(x.lower == y.lower);
  CHECK(x.upper == y.upper);
  CHECK((x.lower != z.lower || x.upper != z.upper));
  CHECK(x.lower < x.estimate);
  CHECK(x.estimate < x.upper);
  // The IQM of the ten: sorted 0.05 0.1 | 0.2 0.35 0.4 0.55 0.6 0.8 | 0.9 0.95 -> mean of the middle six.
  CHECK(x.estimate == doctest::Approx((0.2 + 0.35 + 0.4 + 0.55 + 0.6 + 0.8) / 6.0));
}

TEST_CASE("probability of improvement: pairs counted by hand, ties 1/2, lower-is-better flips it") {
  const std::vector<double> x = {1, 2, 3}, y = {2, 2};
  // (1,2) 0, (1,2) 0, (2,2) 1/2, (2,2) 1/2, (3,2) 1, (3,2) 1 -> 3 / 6
  CHECK(probability_of_improvement(x, y, true) == 0.5);
  const std::vector<double> hi = {3, 4}, lo = {1, 2};
  CHECK(probability_of_improvement(hi, lo, true) == 1.0);
  CHECK(probability_of_improvement(hi, lo, false) == 0.0);
  const std::vector<double> a = {0.1, 0.5}, b = {0.3};
  CHECK(probability_of_improvement(a, b, false) == 0.5);  // 0.1 < 0.3 wins, 0.5 loses
  const IntervalEstimate all = probability_of_improvement_interval({3, 4}, {1, 2}, true, {});
  CHECK(all.estimate == 1.0);
  CHECK(all.lower == 1.0);  // every resample keeps x above y
  CHECK(all.upper == 1.0);
  const IntervalEstimate mixed = probability_of_improvement_interval({1, 2, 3}, {2, 2}, true, {});
  CHECK(mixed.lower < 0.5);
  CHECK(mixed.upper > 0.5);
  CHECK(mixed.lower >= 0.0);
  CHECK(mixed.upper <= 1.0);
  CHECK_THROWS_WITH_AS(probability_of_improvement(std::vector<double>{}, y, true),
                       doctest::Contains("the sample is empty"), std::invalid_argument);
}

TEST_CASE("performance profile: fraction strictly above (or below) each threshold, Wilson interval") {
  const std::vector<double> success = {0.5, 0.9, 1.0, 1.0};
  const std::vector<double> taus = {0.0, 0.9, 1.0};
  const std::vector<ProfilePoint> p = performance_profile(success, taus, true);
  REQUIRE(p.size() == 3);
  CHECK(p[0].fraction.estimate == 1.0);
  CHECK(p[1].fraction.estimate == 0.5);  // 1.0 and 1.0 are above 0.9
  CHECK(p[1].fraction.lower == doctest::Approx(wilson_interval(2, 4).lower));
  CHECK(p[2].fraction.estimate == 0.0);
  CHECK(p[2].runs == 4);
  const std::vector<double> risk = {0.2, 0.6, 0.7}, rtaus = {0.65};
  CHECK(performance_profile(risk, rtaus, false)[0].fraction.estimate == doctest::Approx(2.0 / 3.0));
}

TEST_CASE("learning curves: each run's latest value at the grid point, IQM across runs") {
  const std::vector<RunCurve> runs = {{{0, 10, 20}, {0.0, 0.5, 1.0}}, {{5, 15}, {0.2, 0.4}}};
  const std::vector<double> grid = {0, 10, 20};
  const std::vector<IntervalEstimate> c = aggregate_curves(runs, grid, {});
  REQUIRE(c.size() == 3);
  CHECK(c[0].runs == 1);  // the second run starts at 5
  CHECK(c[0].estimate == 0.0);
  CHECK(c[1].runs == 2);
  CHECK(c[1].estimate == doctest::Approx(0.35));  // 0.5 and 0.2 (the second's value at 5)
  CHECK(c[2].estimate == doctest::Approx(0.7));   // 1.0 and 0.4 (the second's last value, kept)
  CHECK(c[2].lower <= c[2].estimate);
  CHECK(c[2].upper >= c[2].estimate);
  const std::vector<double> early = {-1};
  CHECK(std::isnan(aggregate_curves(runs, early, {})[0].estimate));
  CHECK_THROWS_WITH_AS(aggregate_curves({{{2, 1}, {0, 0}}}, grid, {}), doctest::Contains("not ascending"),
                       std::invalid_argument);
  CHECK(linear_grid(0, 10, 3) == std::vector<double>{0, 5, 10});
  CHECK(linear_grid(0, 10, 1) == std::vector<double>{10});
  CHECK_THROWS_WITH_AS(linear_grid(0, 1, 0), doctest::Contains("count 0"), std::invalid_argument);
}
