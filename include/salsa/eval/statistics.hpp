// Rank statistics of the evaluation protocol (MODEL 7): Kruskal-Wallis H with
// tie correction, post-hoc pairwise Dunn tests with Bonferroni correction, and
// the descriptive helpers (median, linear-interpolation quantiles, IQR).
// Formulas, tie handling and the meaning of "undefined": docs/statistics.md.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace salsa {

// Median of a sample: quantile(values, 0.5). Throws std::invalid_argument on
// an empty sample or a non-finite value.
double median(std::span<const double> values);

// Quantile q in [0, 1] by linear interpolation between order statistics
// (numpy's default "linear", Hyndman & Fan type 7): with the sorted sample
// x[0..n-1] and h = (n - 1) q, the value x[floor h] + (h - floor h)
// (x[floor h + 1] - x[floor h]). Throws std::invalid_argument on an empty
// sample, a non-finite value, or q outside [0, 1].
double quantile(std::span<const double> values, double q);

// Several quantiles of one sample (same definition), in the order of `qs`.
std::vector<double> quantiles(std::span<const double> values, std::span<const double> qs);

// Interquartile range quantile(0.75) - quantile(0.25) (same definition).
double interquartile_range(std::span<const double> values);

// Ranks 1..n of the values in their original order; tied values share the
// average of the ranks they occupy (ties are exact equality). Throws
// std::invalid_argument on a non-finite value.
std::vector<double> average_ranks(std::span<const double> values);

// Kruskal-Wallis H test across k groups. When `defined` is false every number
// below except the sizes keeps its initial value and `message` says why.
struct KruskalWallisResult {
  bool defined = false;  // false: H, p and the effect size are not meaningful; see message
  std::string message = "kruskal_wallis was not called";  // "ok" or the reason it is undefined
  int groups = 0;                                         // [-] number of groups k
  int total = 0;                                          // [-] pooled sample size N
  std::vector<int> group_sizes;                           // [-] n_i per group (k entries)
  std::vector<double> mean_ranks;  // [-] mean pooled rank of each group (k entries; empty if undefined)
  double tie_sum = 0.0;            // [-] sum over tie groups of t^3 - t
  double tie_correction = 1.0;     // [-] C = 1 - tie_sum / (N^3 - N); 1 without ties
  double h_uncorrected = 0.0;      // [-] H before the tie correction
  double h = 0.0;                  // [-] tie-corrected H = h_uncorrected / C
  int df = 0;                      // [-] degrees of freedom k - 1
  double p_value = 1.0;            // [-] P(chi-square(df) >= h)
  double epsilon_squared = 0.0;    // [-] effect size H / ((N^2 - 1) / (N + 1)) = H / (N - 1)

  // One line, e.g. "Kruskal-Wallis H(2) = 427.55, p = 1.2e-93, epsilon^2 = 0.714, N = 600"
  // or "Kruskal-Wallis undefined: <message>".
  std::string brief_report() const;
};

// Runs the Kruskal-Wallis test on the groups (each a sample of finite
// doubles). Undefined (never NaN) when there are fewer than 2 groups, a group
// is empty, or all pooled values are equal. Throws std::invalid_argument on a
// non-finite value, naming the group and the index.
KruskalWallisResult kruskal_wallis(const std::vector<std::vector<double>>& groups);

// One pairwise Dunn comparison of group i against group j (i < j).
struct DunnPair {
  int i = 0;                          // [-] index of the first group
  int j = 0;                          // [-] index of the second group
  double mean_rank_difference = 0.0;  // [-] mean_rank_i - mean_rank_j
  double z = 0.0;                     // [-] Dunn z statistic (sign of mean_rank_difference)
  double p_value = 1.0;               // [-] two-sided p from the standard normal, unadjusted
  double p_adjusted = 1.0;            // [-] Bonferroni: min(1, p_value * number_of_pairs)
  double median_difference = 0.0;     // [same unit as the data] median_i - median_j
};

// Post-hoc Dunn tests of every pair of groups.
struct DunnResult {
  bool defined = false;                              // false: `pairs` is empty; see message
  std::string message = "dunn_test was not called";  // "ok" or the reason it is undefined
  int groups = 0;                                    // [-] number of groups k
  int total = 0;                                     // [-] pooled sample size N
  int number_of_pairs = 0;                           // [-] k (k - 1) / 2, the Bonferroni factor
  double tie_sum = 0.0;                              // [-] sum over tie groups of t^3 - t
  std::vector<DunnPair> pairs;                       // (0,1), (0,2), ..., (0,k-1), (1,2), ..., (k-2,k-1)

  // One line per pair, "A vs B: z = ..., p_bonf = ..., median diff = ...",
  // naming groups by `labels` when given (k entries), else "group i".
  std::string brief_report(const std::vector<std::string>& labels = {}) const;
};

// Runs Dunn's test on every pair: z = (R_i - R_j) / sqrt((N(N+1)/12 -
// tie_sum/(12(N-1))) (1/n_i + 1/n_j)). Undefined in the same cases as
// kruskal_wallis; throws std::invalid_argument on a non-finite value.
DunnResult dunn_test(const std::vector<std::vector<double>>& groups);

}  // namespace salsa
