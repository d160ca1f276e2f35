// The statistics over runs against values worked out by hand.
#include "salsa/eval/run_aggregates.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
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

TEST_CASE("censored median: a run that never reached the target counts as +inf") {
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(censored_median(std::vector<double>{3, 1, 2}) == 2.0);
  CHECK(censored_median(std::vector<double>{4, 1, 3, 2}) == 2.5);           // finite: the ordinary median
  CHECK(censored_median(std::vector<double>{1, 2, 3, inf, inf}) == 3.0);    // 2 of 5 censored: the 3rd value
  CHECK(censored_median(std::vector<double>{1, 2, inf, inf, inf}) == inf);  // 3 of 5: not reached by half
  CHECK(censored_median(std::vector<double>{5, 1, inf, 2}) == 3.5);         // n even: mean of 2 and 5
  CHECK(censored_median(std::vector<double>{1, 2, inf, inf}) == inf);       // half censored: the upper middle
  CHECK_THROWS_WITH_AS(censored_median(std::vector<double>{}), doctest::Contains("the sample is empty"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(censored_median(std::vector<double>{1, NAN}),
                       doctest::Contains("+inf for a censored run"), std::invalid_argument);
  CHECK_THROWS_AS(censored_median(std::vector<double>{-inf}), std::invalid_argument);
}

TEST_CASE("censored median interval: hand-worked resampling distributions") {
  const double inf = std::numeric_limits<double>::infinity();
  // Constant: zero width.
  const IntervalEstimate c = censored_median_interval({5, 5, 5}, {});
  CHECK(c.estimate == 5.0);
  CHECK(c.lower == 5.0);
  CHECK(c.upper == 5.0);
  CHECK(c.runs == 3);
  // {1, inf}: resampled medians 1 (both draws 1, p = 1/4) or inf (p = 3/4), so of 2000 resamples about
  // 500 are 1: the 2.5 % quantile is 1, the 97.5 % one inf, and the estimate (n even, upper middle inf) inf.
  const IntervalEstimate half = censored_median_interval({1, inf}, {});
  CHECK(half.estimate == inf);
  CHECK(half.lower == 1.0);
  CHECK(half.upper == inf);
  CHECK(half.runs == 2);
  // {2, 4, inf}: the resampled median is 2 when >= 2 of 3 draws are 2 (p = 7/27), inf likewise (7/27),
  // else 4 (13/27): the interval is [2, inf], the estimate 4.
  const IntervalEstimate three = censored_median_interval({4, inf, 2}, {});
  CHECK(three.estimate == 4.0);
  CHECK(three.lower == 2.0);
  CHECK(three.upper == inf);
  // No run censored: the same estimate and interval as median_interval (same draws, same quantiles).
  BootstrapOptions o;
  o.seed = 11;
  const std::vector<double> finite = {3, 9, 4, 7, 1, 8};
  const IntervalEstimate a = censored_median_interval(finite, o), b = median_interval(finite, o);
  CHECK(a.estimate == b.estimate);
  CHECK(a.lower == b.lower);
  CHECK(a.upper == b.upper);
  // The draws are rng() % size as everywhere: 10 resamples recomputed by hand.
  o.resamples = 10;
  const std::vector<double> v = {1, 2, inf};
  std::mt19937_64 rng(11);
  std::vector<double> meds;
  for (int r = 0; r < 10; ++r) {
    std::vector<double> d;
    for (int i = 0; i < 3; ++i) d.push_back(v[rng() % 3]);
    meds.push_back(censored_median(d));
  }
  std::sort(meds.begin(), meds.end());
  // 10 values: the 2.5 % quantile lies between the 1st and 2nd (h = 0.225), the 97.5 % between the 9th and
  // 10th (h = 8.775); next to an inf it is inf.
  const IntervalEstimate got = censored_median_interval(v, o);
  if (meds[1] == meds[0]) CHECK(got.lower == meds[0]);
  else if (std::isinf(meds[1])) CHECK(got.lower == inf);
  else CHECK(got.lower == doctest::Approx(meds[0] + 0.225 * (meds[1] - meds[0])));
  if (meds[9] == meds[8]) CHECK(got.upper == meds[8]);
  else if (std::isinf(meds[9])) CHECK(got.upper == inf);
  else CHECK(got.upper == doctest::Approx(meds[8] + 0.775 * (meds[9] - meds[8])));
}
