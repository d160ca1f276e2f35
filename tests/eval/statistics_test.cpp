#include "salsa/eval/statistics.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "golden.hpp"

using namespace salsa;

// Expected values below come from two sources, named at each case:
// - "by hand": worked on paper from the formulas of docs/statistics.md;
// - "scipy": scipy 1.10.1 on Debian 12, H and p from scipy.stats.kruskal(*groups),
//   Dunn from a separate Python implementation of the formula on
//   scipy.stats.rankdata and 2 * scipy.stats.norm.sf(|z|), medians and quantiles
//   from numpy 1.24.2 (np.median, np.quantile, default "linear"). Printed with repr().

namespace {

constexpr double kRel = 1e-12;  // H, z, ranks: a few ulps of accumulated rounding
constexpr double kPRel = 1e-9;  // p values: Boost.Math vs scipy special functions

// Checks one Dunn pair against expected values (z, unadjusted p, Bonferroni p, median diff).
void check_pair(const DunnPair& p, int i, int j, double z, double pv, double padj, double md) {
  CHECK(p.i == i);
  CHECK(p.j == j);
  CHECK_GOLDEN(p.z, z, kRel, 1e-14, "z " << i << "-" << j);
  CHECK_GOLDEN(p.p_value, pv, kPRel, 0.0, "p " << i << "-" << j);
  CHECK_GOLDEN(p.p_adjusted, padj, kPRel, 0.0, "p_adjusted " << i << "-" << j);
  CHECK_GOLDEN(p.median_difference, md, kRel, 1e-14, "median diff " << i << "-" << j);
}

}  // namespace

TEST_CASE("median, quantile and IQR use numpy's linear interpolation") {
  // scipy/numpy: np.quantile(x, [0, .1, .25, .5, .75, .9, 1]) and np.median(x).
  const std::vector<double> x = {3.0, 1.0, 4.0, 1.5, 9.0, 2.6, 5.0};
  CHECK(quantile(x, 0.0) == 1.0);
  CHECK_GOLDEN(quantile(x, 0.1), 1.3, kRel, 0.0, "q0.1");
  CHECK_GOLDEN(quantile(x, 0.25), 2.05, kRel, 0.0, "q0.25");
  CHECK(quantile(x, 0.5) == 3.0);
  CHECK_GOLDEN(quantile(x, 0.75), 4.5, kRel, 0.0, "q0.75");
  CHECK_GOLDEN(quantile(x, 0.9), 6.6, kRel, 0.0, "q0.9");
  CHECK(quantile(x, 1.0) == 9.0);
  CHECK(median(x) == 3.0);
  CHECK_GOLDEN(interquartile_range(x), 2.45, kRel, 0.0, "iqr");

  // By hand: sorted {1,2,3,4}, h = 3q: q=.25 -> 1.75, q=.5 -> 2.5, q=.75 -> 3.25.
  const std::vector<double> y = {4.0, 1.0, 3.0, 2.0};
  const std::vector<double> qs = {0.25, 0.5, 0.75};
  const std::vector<double> got = quantiles(y, qs);
  REQUIRE(got.size() == 3);
  CHECK(got[0] == 1.75);
  CHECK(got[1] == 2.5);
  CHECK(got[2] == 3.25);
  CHECK(median(y) == 2.5);
  CHECK(interquartile_range(y) == 1.5);

  const std::vector<double> one = {7.5};
  CHECK(median(one) == 7.5);
  CHECK(quantile(one, 0.3) == 7.5);
  CHECK(interquartile_range(one) == 0.0);
}

TEST_CASE("descriptive helpers reject empty samples, NaN and q outside [0, 1]") {
  const std::vector<double> empty;
  CHECK_THROWS_WITH_AS(median(empty), doctest::Contains("empty sample"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(interquartile_range(empty), doctest::Contains("empty sample"), std::invalid_argument);
  const std::vector<double> x = {1.0, 2.0};
  CHECK_THROWS_WITH_AS(quantile(x, 1.5), doctest::Contains("q = 1.5: must be in [0, 1]"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(quantile(x, std::nan("")), doctest::Contains("must be in [0, 1]"),
                       std::invalid_argument);
  const std::vector<double> bad = {1.0, std::nan("")};
  CHECK_THROWS_WITH_AS(median(bad), doctest::Contains("index 1 is not finite"), std::invalid_argument);
}

TEST_CASE("average_ranks gives tied values the mean of their ranks") {
  // scipy: stats.rankdata([3, 1, 3, 2, 3, 0.5]) = [5, 2, 5, 3, 5, 1].
  const std::vector<double> x = {3.0, 1.0, 3.0, 2.0, 3.0, 0.5};
  const std::vector<double> expected = {5.0, 2.0, 5.0, 3.0, 5.0, 1.0};
  CHECK(average_ranks(x) == expected);
}

TEST_CASE("Kruskal-Wallis and Dunn, k = 3 without ties (by hand)") {
  // By hand: N = 6, ranks are the values, mean ranks 1.5, 3.5, 5.5, (N+1)/2 = 3.5.
  // H = 12/(6*7) * (2*4 + 0 + 2*4) = 32/7; no ties, C = 1; df = 2, and for
  // df = 2 the chi-square survival is exp(-H/2), so p = exp(-16/7).
  // epsilon^2 = H / (N - 1) = 32/35. Dunn: variance N(N+1)/12 = 3.5, times
  // (1/2 + 1/2) = 1, so z = -2/sqrt(3.5), -4/sqrt(3.5), -2/sqrt(3.5); the two-sided
  // p values 0.28504940740261275 and 0.03250944464571951 are scipy's norm.sf.
  const std::vector<std::vector<double>> g = {{1, 2}, {3, 4}, {5, 6}};
  const KruskalWallisResult kw = kruskal_wallis(g);
  REQUIRE(kw.defined);
  CHECK(kw.message == "ok");
  CHECK(kw.groups == 3);
  CHECK(kw.total == 6);
  CHECK(kw.group_sizes == std::vector<int>{2, 2, 2});
  CHECK(kw.mean_ranks == std::vector<double>{1.5, 3.5, 5.5});
  CHECK(kw.tie_sum == 0.0);
  CHECK(kw.tie_correction == 1.0);
  CHECK(kw.df == 2);
  CHECK_GOLDEN(kw.h, 32.0 / 7.0, kRel, 0.0, "H");
  CHECK_GOLDEN(kw.h_uncorrected, 32.0 / 7.0, kRel, 0.0, "H uncorrected");
  CHECK_GOLDEN(kw.p_value, std::exp(-16.0 / 7.0), kPRel, 0.0, "p");
  CHECK_GOLDEN(kw.epsilon_squared, 32.0 / 35.0, kRel, 0.0, "epsilon^2");

  const DunnResult d = dunn_test(g);
  REQUIRE(d.defined);
  CHECK(d.number_of_pairs == 3);
  REQUIRE(d.pairs.size() == 3);
  const double s = std::sqrt(3.5);
  check_pair(d.pairs[0], 0, 1, -2.0 / s, 0.28504940740261275, 3 * 0.28504940740261275, -2.0);
  check_pair(d.pairs[1], 0, 2, -4.0 / s, 0.03250944464571951, 3 * 0.03250944464571951, -4.0);
  check_pair(d.pairs[2], 1, 2, -2.0 / s, 0.28504940740261275, 3 * 0.28504940740261275, -2.0);
  CHECK(d.pairs[1].mean_rank_difference == -4.0);
}

TEST_CASE("Kruskal-Wallis and Dunn with ties, k = 2 (by hand and scipy)") {
  // By hand: pooled {1,2,2,2,3}; the three 2s share ranks 2,3,4 -> 3. Mean ranks
  // 7/3 and 4, (N+1)/2 = 3: H = 12/30 * (3*(4/9) + 2*1) = 4/3. Ties: one group of
  // t = 3, sum = 24, C = 1 - 24/120 = 0.8, H = 5/3. Dunn: z = (7/3 - 4) /
  // sqrt((30/12 - 24/48) (1/3 + 1/2)) = -sqrt(5/3); for k = 2, z^2 = H.
  // scipy: kruskal -> H = 1.6666666666666652, p = 0.1967056024589434.
  const std::vector<std::vector<double>> g = {{1, 2, 2}, {2, 3}};
  const KruskalWallisResult kw = kruskal_wallis(g);
  REQUIRE(kw.defined);
  CHECK(kw.tie_sum == 24.0);
  CHECK_GOLDEN(kw.tie_correction, 0.8, kRel, 0.0, "C");
  CHECK_GOLDEN(kw.h_uncorrected, 4.0 / 3.0, kRel, 0.0, "H uncorrected");
  CHECK_GOLDEN(kw.h, 5.0 / 3.0, kRel, 0.0, "H");
  CHECK(kw.df == 1);
  CHECK_GOLDEN(kw.p_value, 0.1967056024589434, kPRel, 0.0, "p");
  CHECK_GOLDEN(kw.epsilon_squared, 5.0 / 12.0, kRel, 0.0, "epsilon^2");

  const DunnResult d = dunn_test(g);
  REQUIRE(d.defined);
  REQUIRE(d.pairs.size() == 1);
  // One pair: Bonferroni changes nothing; median diff 2 - 2.5.
  check_pair(d.pairs[0], 0, 1, -std::sqrt(5.0 / 3.0), 0.1967056024589434, 0.1967056024589434, -0.5);
  CHECK_GOLDEN(d.pairs[0].z * d.pairs[0].z, kw.h, kRel, 0.0, "z^2 = H for k = 2");
}

TEST_CASE("Kruskal-Wallis and Dunn, k = 3 like the paper: risk capped at 1.0 (scipy)") {
  // Social forces mostly at 1.0, basic RL in between, risk-averse low.
  // scipy: H = 14.81125007162913, p = 0.000607824094682786, N = 24,
  // sum(t^3 - t) = 504 (eight 1.0s), C = 0.9634782608695652.
  const std::vector<std::vector<double>> g = {{1.0, 1.0, 1.0, 1.0, 0.97, 1.0, 1.0, 0.99},
                                              {0.82, 1.0, 0.91, 0.77, 0.88, 0.95, 0.80},
                                              {0.41, 0.55, 0.38, 0.62, 0.47, 0.50, 1.0, 0.44, 0.52}};
  const KruskalWallisResult kw = kruskal_wallis(g);
  REQUIRE(kw.defined);
  CHECK(kw.total == 24);
  CHECK(kw.df == 2);
  CHECK(kw.tie_sum == 504.0);
  CHECK_GOLDEN(kw.tie_correction, 0.9634782608695652, kRel, 0.0, "C");
  CHECK_GOLDEN(kw.h, 14.81125007162913, kRel, 0.0, "H");
  CHECK_GOLDEN(kw.p_value, 0.000607824094682786, kPRel, 0.0, "p");
  CHECK_GOLDEN(kw.epsilon_squared, 0.6439673944186578, kRel, 0.0, "epsilon^2");
  CHECK_GOLDEN(kw.mean_ranks[0], 19.25, kRel, 0.0, "R0");
  CHECK_GOLDEN(kw.mean_ranks[1], 12.785714285714286, kRel, 0.0, "R1");
  CHECK_GOLDEN(kw.mean_ranks[2], 6.277777777777778, kRel, 0.0, "R2");
  CHECK(kw.brief_report() == "Kruskal-Wallis H(2) = 14.81, p = 0.000608, epsilon^2 = 0.644, N = 24");

  const DunnResult d = dunn_test(g);
  REQUIRE(d.defined);
  REQUIRE(d.pairs.size() == 3);
  check_pair(d.pairs[0], 0, 1, 1.7995460528194274, 0.07193234591928728, 0.21579703775786185, 0.12);
  check_pair(d.pairs[1], 0, 2, 3.846362440414214, 0.0001198843866894896, 0.0003596531600684688, 0.5);
  check_pair(d.pairs[2], 1, 2, 1.8605769163140853, 0.06280394716940614, 0.18841184150821844, 0.38);
  const std::string report = d.brief_report({"social-forces", "basic", "risk-averse"});
  CHECK(report.find("social-forces vs risk-averse: z = 3.846, p_bonf = 0.00036") != std::string::npos);
  CHECK(d.brief_report().find("group 1 vs group 2") != std::string::npos);
}

TEST_CASE("identical groups give H = 0, p = 1 and z = 0 (scipy)") {
  // scipy: kruskal([1,2,3],[1,2,3],[1,2,3]) -> H = 0.0, p = 1.0 (C = 0.9).
  const std::vector<std::vector<double>> g = {{1, 2, 3}, {1, 2, 3}, {1, 2, 3}};
  const KruskalWallisResult kw = kruskal_wallis(g);
  REQUIRE(kw.defined);
  CHECK(kw.h == 0.0);
  CHECK(kw.p_value == 1.0);
  CHECK(kw.epsilon_squared == 0.0);
  CHECK(kw.tie_sum == 72.0);
  CHECK_GOLDEN(kw.tie_correction, 0.9, kRel, 0.0, "C");
  const DunnResult d = dunn_test(g);
  REQUIRE(d.defined);
  for (const DunnPair& p : d.pairs) {
    CHECK(p.z == 0.0);
    CHECK(p.p_value == 1.0);
    CHECK(p.p_adjusted == 1.0);
    CHECK(p.median_difference == 0.0);
  }
}

TEST_CASE("a group of size 1 is a valid group (scipy)") {
  // scipy: kruskal([2.5], [1,3,4,6], [5,7,8]) -> H = 4.055555555555557,
  // p = 0.13162770238773852; Bonferroni caps the first pair at 1.
  const std::vector<std::vector<double>> g = {{2.5}, {1.0, 3.0, 4.0, 6.0}, {5.0, 7.0, 8.0}};
  const KruskalWallisResult kw = kruskal_wallis(g);
  REQUIRE(kw.defined);
  CHECK(kw.group_sizes == std::vector<int>{1, 4, 3});
  CHECK_GOLDEN(kw.h, 4.055555555555557, kRel, 0.0, "H");
  CHECK_GOLDEN(kw.p_value, 0.13162770238773852, kPRel, 0.0, "p");
  CHECK_GOLDEN(kw.epsilon_squared, 0.5793650793650796, kRel, 0.0, "epsilon^2");
  const DunnResult d = dunn_test(g);
  REQUIRE(d.defined);
  REQUIRE(d.pairs.size() == 3);
  check_pair(d.pairs[0], 0, 1, -0.5477225575051661, 0.5838824207703652, 1.0, -1.0);
  check_pair(d.pairs[1], 0, 2, -1.6499158227686108, 0.09896015401940578, 0.29688046205821733, -4.5);
  check_pair(d.pairs[2], 1, 2, -1.6926545321120212, 0.09052124460534798, 0.27156373381604393, -3.5);
}

TEST_CASE("k = 4 with ties across groups gives 6 pairs in order (scipy)") {
  // scipy: kruskal -> H = 5.412857142857142, p = 0.14394463021169912, tie sum 84.
  const std::vector<std::vector<double>> g = {{1, 1, 2, 3}, {2, 2, 3}, {3, 4, 4, 5}, {1, 5}};
  const KruskalWallisResult kw = kruskal_wallis(g);
  REQUIRE(kw.defined);
  CHECK(kw.df == 3);
  CHECK(kw.tie_sum == 84.0);
  CHECK_GOLDEN(kw.h, 5.412857142857142, kRel, 0.0, "H");
  CHECK_GOLDEN(kw.p_value, 0.14394463021169912, kPRel, 0.0, "p");
  const DunnResult d = dunn_test(g);
  REQUIRE(d.defined);
  CHECK(d.number_of_pairs == 6);
  REQUIRE(d.pairs.size() == 6);
  check_pair(d.pairs[0], 0, 1, -0.6, 0.5485062355001472, 1.0, -0.5);
  check_pair(d.pairs[1], 0, 2, -2.268259244442751, 0.02331341040265506, 0.13988046241593036, -2.5);
  check_pair(d.pairs[2], 0, 3, -0.9071147352221454, 0.3643461266335529, 1.0, -1.5);
  check_pair(d.pairs[3], 1, 2, -1.5, 0.13361440253771614, 0.8016864152262968, -2.0);
  check_pair(d.pairs[4], 1, 3, -0.3585685828003181, 0.7199178531944465, 1.0, -1.0);
  check_pair(d.pairs[5], 2, 3, 0.944911182523068, 0.3447042220069576, 1.0, 1.0);
}

TEST_CASE("paper-sized k = 3, 200 each: tiny p values stay finite and positive (scipy)") {
  // Same expressions evaluated in Python; scipy: H = 547.4033772967815,
  // p = 1.3578973238235446e-119, tie sum 6858846.
  std::vector<std::vector<double>> g(3);
  for (int i = 0; i < 200; ++i) {
    g[0].push_back(i % 20 != 0 ? 1.0 : 0.95 + 0.001 * (i % 7));
    g[1].push_back(0.5 + 0.5 * ((i * 37) % 200) / 200);
    g[2].push_back(0.1 + 0.4 * ((i * 53) % 200) / 200);
  }
  const KruskalWallisResult kw = kruskal_wallis(g);
  REQUIRE(kw.defined);
  CHECK(kw.tie_sum == 6858846.0);
  CHECK_GOLDEN(kw.h, 547.4033772967815, kRel, 0.0, "H");
  CHECK_GOLDEN(kw.p_value, 1.3578973238235446e-119, 1e-8, 0.0, "p");
  CHECK_GOLDEN(kw.epsilon_squared, 0.9138620656039759, kRel, 0.0, "epsilon^2");
  const DunnResult d = dunn_test(g);
  REQUIRE(d.defined);
  check_pair(d.pairs[0], 0, 1, 11.6177711278554, 3.3475581623320126e-31, 1.0042674486996038e-30, 0.25125);
  check_pair(d.pairs[1], 0, 2, 23.39646864086478, 4.64238760450044e-121, 1.392716281350132e-120, 0.701);
  check_pair(d.pairs[2], 1, 2, 11.778697513009378, 5.026375307153844e-32, 1.5079125921461532e-31, 0.44975);
}

TEST_CASE("all values equal: undefined with a reason, never NaN") {
  const std::vector<std::vector<double>> g = {{0.5, 0.5}, {0.5}, {0.5, 0.5, 0.5}};
  const KruskalWallisResult kw = kruskal_wallis(g);
  CHECK_FALSE(kw.defined);
  CHECK(kw.message.find("all 6 pooled values are equal (0.5)") != std::string::npos);
  CHECK(kw.message.find("tie correction is 0") != std::string::npos);
  CHECK(kw.total == 6);
  CHECK(kw.group_sizes == std::vector<int>{2, 1, 3});
  CHECK(kw.mean_ranks.empty());
  for (double v : {kw.h, kw.h_uncorrected, kw.p_value, kw.epsilon_squared, kw.tie_correction})
    CHECK_FALSE(std::isnan(v));
  CHECK(kw.brief_report().rfind("Kruskal-Wallis undefined: all 6 pooled values are equal", 0) == 0);

  const DunnResult d = dunn_test(g);
  CHECK_FALSE(d.defined);
  CHECK(d.pairs.empty());
  CHECK(d.message == kw.message);
  CHECK(d.brief_report().rfind("Dunn undefined: all 6", 0) == 0);
}

TEST_CASE("fewer than 2 groups or an empty group: undefined with a reason") {
  const KruskalWallisResult none = kruskal_wallis({});
  CHECK_FALSE(none.defined);
  CHECK(none.message == "0 group(s) given; the test compares at least 2 groups");

  const KruskalWallisResult one = kruskal_wallis({{1.0, 2.0, 3.0}});
  CHECK_FALSE(one.defined);
  CHECK(one.message == "1 group(s) given; the test compares at least 2 groups");
  CHECK_FALSE(dunn_test({{1.0, 2.0, 3.0}}).defined);

  const std::vector<std::vector<double>> g = {{1.0, 2.0}, {}, {3.0}};
  const KruskalWallisResult kw = kruskal_wallis(g);
  CHECK_FALSE(kw.defined);
  CHECK(kw.message == "group 1 of 3 is empty; every group needs at least one value");
  CHECK_FALSE(std::isnan(kw.h));
  const DunnResult d = dunn_test(g);
  CHECK_FALSE(d.defined);
  CHECK(d.message == kw.message);
  CHECK(d.pairs.empty());
}

TEST_CASE("a NaN in a group is an error naming the group and the index") {
  const std::vector<std::vector<double>> g = {{1.0, 2.0}, {3.0, std::nan(""), 4.0}};
  CHECK_THROWS_WITH_AS(kruskal_wallis(g), doctest::Contains("group 1: value nan at index 1"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(dunn_test(g), doctest::Contains("group 1: value nan at index 1"),
                       std::invalid_argument);
}
