// Statistics of counts: the Wilson score interval of a proportion, and two
// tests of whether two proportions differ (the pooled two-proportion z-test
// and Fisher's exact test). Used wherever a report states "k of n" (salsa
// rates of the replan backends, seeds that reach a claim). Formulas:
// docs/statistics.md.
#pragma once

namespace salsa {

// A two-sided confidence interval [lower, upper] of a proportion.
struct ProportionInterval {
  double estimate = 0.0;  // [-] k / n
  double lower = 0.0;     // [-]
  double upper = 0.0;     // [-]
};

// The Wilson score interval of k successes in n trials at normal quantile z
// (1.959963984540054 for 95 %): (p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) /
// (1 + z^2/n). Unlike the Wald interval it stays inside [0, 1] and is not
// empty at k = 0 or k = n. Throws std::invalid_argument unless 0 <= k <= n,
// n >= 1 and z > 0.
ProportionInterval wilson_interval(long k, long n, double z = 1.959963984540054);

// The result of a test that two proportions k1/n1 and k2/n2 are equal.
struct ProportionTest {
  double difference = 0.0;  // [-] k1/n1 - k2/n2
  double statistic = 0.0;   // [-] z (the z-test), or 0 (Fisher's test has none)
  double p_value = 1.0;     // [-] two-sided
};

// The pooled two-proportion z-test: z = (p1 - p2) / sqrt(p (1 - p) (1/n1 +
// 1/n2)) with p = (k1 + k2) / (n1 + n2), two-sided p from the standard
// normal. When p is 0 or 1 the proportions are equal: z = 0, p = 1. Throws
// std::invalid_argument unless 0 <= k <= n and n >= 1 for both.
ProportionTest two_proportion_z_test(long k1, long n1, long k2, long n2);

// Fisher's exact test of the 2x2 table [[k1, n1 - k1], [k2, n2 - k2]],
// two-sided as R's fisher.test: the sum of the hypergeometric probabilities of
// every table with the same margins that is no more likely than the observed
// one (relative tolerance 1e-7). Exact at small counts, where the z-test is
// not. Same argument checks as the z-test.
ProportionTest fisher_exact_test(long k1, long n1, long k2, long n2);

}  // namespace salsa
