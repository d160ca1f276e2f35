#include "salsa/eval/proportions.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <boost/math/distributions/normal.hpp>

namespace salsa {
namespace {

void check_counts(long k, long n, const char* what) {
  if (n < 1 || k < 0 || k > n)
    throw std::invalid_argument(std::string(what) + ": need 0 <= k <= n and n >= 1, got k = " +
                                std::to_string(k) + ", n = " + std::to_string(n));
}

// log C(n, k)
double log_choose(long n, long k) {
  return std::lgamma(static_cast<double>(n) + 1.0) - std::lgamma(static_cast<double>(k) + 1.0) -
         std::lgamma(static_cast<double>(n - k) + 1.0);
}

}  // namespace

ProportionInterval wilson_interval(long k, long n, double z) {
  check_counts(k, n, "wilson_interval");
  if (!(z > 0.0) || !std::isfinite(z))
    throw std::invalid_argument("wilson_interval: z must be positive and finite, got " + std::to_string(z));
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double centre = (p + z2 / (2.0 * nn)) / (1.0 + z2 / nn);
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / (1.0 + z2 / nn);
  // At k = 0 (k = n) the lower (upper) bound is exactly 0 (1); clamp the rounding.
  return {p, k == 0 ? 0.0 : std::max(0.0, centre - half), k == n ? 1.0 : std::min(1.0, centre + half)};
}

ProportionTest two_proportion_z_test(long k1, long n1, long k2, long n2) {
  check_counts(k1, n1, "two_proportion_z_test");
  check_counts(k2, n2, "two_proportion_z_test");
  const double p1 = static_cast<double>(k1) / static_cast<double>(n1);
  const double p2 = static_cast<double>(k2) / static_cast<double>(n2);
  const double pooled = static_cast<double>(k1 + k2) / static_cast<double>(n1 + n2);
  ProportionTest t;
  t.difference = p1 - p2;
  if (pooled <= 0.0 || pooled >= 1.0) return t;  // both all-0 or all-1: no evidence of a difference
  const double se =
      std::sqrt(pooled * (1.0 - pooled) * (1.0 / static_cast<double>(n1) + 1.0 / static_cast<double>(n2)));
  t.statistic = t.difference / se;
  const boost::math::normal_distribution<double> normal;
  t.p_value = std::min(1.0, 2.0 * boost::math::cdf(boost::math::complement(normal, std::abs(t.statistic))));
  return t;
}

ProportionTest fisher_exact_test(long k1, long n1, long k2, long n2) {
  check_counts(k1, n1, "fisher_exact_test");
  check_counts(k2, n2, "fisher_exact_test");
  // Margins: row sums n1, n2; the first column sums to m = k1 + k2. The count
  // x in the top-left cell is hypergeometric on [max(0, m - n2), min(n1, m)].
  const long m = k1 + k2;
  const long lo = std::max(0L, m - n2), hi = std::min(n1, m);
  const double log_total = log_choose(n1 + n2, m);
  const auto log_prob = [&](long x) { return log_choose(n1, x) + log_choose(n2, m - x) - log_total; };
  const double observed = log_prob(k1);
  double p = 0.0;
  for (long x = lo; x <= hi; ++x) {
    const double lp = log_prob(x);
    if (lp <= observed + 1e-7) p += std::exp(lp);  // "no more likely", with R's relative tolerance
  }
  ProportionTest t;
  t.difference =
      static_cast<double>(k1) / static_cast<double>(n1) - static_cast<double>(k2) / static_cast<double>(n2);
  t.p_value = std::min(1.0, p);
  return t;
}

}  // namespace salsa
