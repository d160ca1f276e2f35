#include "salsa/eval/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>

namespace salsa {

namespace {

// Throws std::invalid_argument when a value is NaN or infinite; `where` names the sample.
void require_finite(std::span<const double> values, const std::string& where) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      std::ostringstream out;
      out << where << ": value " << values[i] << " at index " << i
          << " is not finite; drop not-applicable entries before the statistics";
      throw std::invalid_argument(out.str());
    }
  }
}

// Sorted copy of a non-empty finite sample; throws std::invalid_argument otherwise.
std::vector<double> sorted_sample(std::span<const double> values, const char* what) {
  if (values.empty())
    throw std::invalid_argument(std::string(what) +
                                " of an empty sample is undefined; pass at least one value");
  require_finite(values, what);
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

// Linear-interpolation quantile of an already sorted non-empty sample.
double quantile_of_sorted(const std::vector<double>& sorted, double q) {
  if (!(q >= 0.0 && q <= 1.0)) {
    std::ostringstream out;
    out << "quantile q = " << q << ": must be in [0, 1]";
    throw std::invalid_argument(out.str());
  }
  const double h = static_cast<double>(sorted.size() - 1) * q;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return std::lerp(sorted[lo], sorted[lo + 1], h - static_cast<double>(lo));
}

// Average ranks and the tie sum sum(t^3 - t) of one pooled sample.
struct PooledRanks {
  std::vector<double> ranks;    // rank of each value, in input order
  double tie_sum = 0.0;         // sum over tie groups of t^3 - t
  std::size_t largest_tie = 0;  // size of the largest group of equal values
};

// Ranks the values (average ranks for ties) and counts the ties.
PooledRanks rank_pooled(std::span<const double> values) {
  const std::size_t n = values.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  PooledRanks out;
  out.ranks.assign(n, 0.0);
  for (std::size_t start = 0; start < n;) {
    std::size_t end = start + 1;
    while (end < n && values[order[end]] == values[order[start]]) ++end;
    // Positions start..end-1 hold ranks start+1..end; their average:
    const double rank = 0.5 * static_cast<double>(start + 1 + end);
    for (std::size_t p = start; p < end; ++p) out.ranks[order[p]] = rank;
    const double t = static_cast<double>(end - start);
    out.tie_sum += t * t * t - t;
    out.largest_tie = std::max(out.largest_tie, end - start);
    start = end;
  }
  return out;
}

// What both tests need from the groups: sizes, mean ranks, ties, or why they are undefined.
struct GroupRanks {
  std::string undefined_reason;  // empty: defined
  int groups = 0;
  int total = 0;
  std::vector<int> sizes;
  std::vector<double> mean_ranks;
  double tie_sum = 0.0;
};

// Validates the groups, pools them and computes each group's mean rank.
GroupRanks rank_groups(const std::vector<std::vector<double>>& groups) {
  GroupRanks g;
  g.groups = static_cast<int>(groups.size());
  std::vector<double> pooled;
  for (std::size_t i = 0; i < groups.size(); ++i) {
    require_finite(groups[i], "group " + std::to_string(i));
    g.sizes.push_back(static_cast<int>(groups[i].size()));
    pooled.insert(pooled.end(), groups[i].begin(), groups[i].end());
  }
  g.total = static_cast<int>(pooled.size());
  std::ostringstream why;
  if (groups.size() < 2) {
    why << groups.size() << " group(s) given; the test compares at least 2 groups";
  } else if (auto it = std::find(g.sizes.begin(), g.sizes.end(), 0); it != g.sizes.end()) {
    why << "group " << (it - g.sizes.begin()) << " of " << groups.size()
        << " is empty; every group needs at least one value";
  }
  if (!why.str().empty()) {
    g.undefined_reason = why.str();
    return g;
  }
  const PooledRanks r = rank_pooled(pooled);
  g.tie_sum = r.tie_sum;
  if (r.largest_tie == pooled.size()) {
    why << "all " << pooled.size() << " pooled values are equal (" << pooled.front()
        << "): the ranks carry no information and the tie correction is 0";
    g.undefined_reason = why.str();
    return g;
  }
  std::size_t offset = 0;
  for (int size : g.sizes) {
    double sum = 0.0;
    for (int k = 0; k < size; ++k) sum += r.ranks[offset + static_cast<std::size_t>(k)];
    g.mean_ranks.push_back(sum / size);
    offset += static_cast<std::size_t>(size);
  }
  return g;
}

// printf-style formatting of one number.
std::string format_number(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace

double median(std::span<const double> values) {
  return quantile_of_sorted(sorted_sample(values, "median"), 0.5);
}

double quantile(std::span<const double> values, double q) {
  return quantile_of_sorted(sorted_sample(values, "quantile"), q);
}

std::vector<double> quantiles(std::span<const double> values, std::span<const double> qs) {
  const std::vector<double> sorted = sorted_sample(values, "quantiles");
  std::vector<double> out;
  out.reserve(qs.size());
  for (double q : qs) out.push_back(quantile_of_sorted(sorted, q));
  return out;
}

double interquartile_range(std::span<const double> values) {
  const std::vector<double> sorted = sorted_sample(values, "interquartile_range");
  return quantile_of_sorted(sorted, 0.75) - quantile_of_sorted(sorted, 0.25);
}

std::vector<double> average_ranks(std::span<const double> values) {
  require_finite(values, "average_ranks");
  return rank_pooled(values).ranks;
}

KruskalWallisResult kruskal_wallis(const std::vector<std::vector<double>>& groups) {
  const GroupRanks g = rank_groups(groups);
  KruskalWallisResult r;
  r.groups = g.groups;
  r.total = g.total;
  r.group_sizes = g.sizes;
  if (!g.undefined_reason.empty()) {
    r.message = g.undefined_reason;
    return r;
  }
  const double n = g.total;
  // H = 12 / (N (N + 1)) * sum n_i (R_i - (N + 1) / 2)^2, the deviation form of
  // 12 / (N (N + 1)) * sum R_i^2 / n_i - 3 (N + 1): equal, but never negative.
  double spread = 0.0;
  for (int i = 0; i < g.groups; ++i) {
    const double d = g.mean_ranks[i] - 0.5 * (n + 1.0);
    spread += g.sizes[i] * d * d;
  }
  r.mean_ranks = g.mean_ranks;
  r.tie_sum = g.tie_sum;
  r.tie_correction = 1.0 - g.tie_sum / (n * n * n - n);
  r.h_uncorrected = 12.0 / (n * (n + 1.0)) * spread;
  r.h = r.h_uncorrected / r.tie_correction;
  r.df = g.groups - 1;
  const boost::math::chi_squared_distribution<double> chi2(r.df);
  r.p_value = boost::math::cdf(boost::math::complement(chi2, r.h));
  r.epsilon_squared = r.h / ((n * n - 1.0) / (n + 1.0));
  r.defined = true;
  r.message = "ok";
  return r;
}

DunnResult dunn_test(const std::vector<std::vector<double>>& groups) {
  const GroupRanks g = rank_groups(groups);
  DunnResult r;
  r.groups = g.groups;
  r.total = g.total;
  r.number_of_pairs = g.groups * (g.groups - 1) / 2;
  if (!g.undefined_reason.empty()) {
    r.message = g.undefined_reason;
    return r;
  }
  r.tie_sum = g.tie_sum;
  const double n = g.total;
  const double variance = n * (n + 1.0) / 12.0 - g.tie_sum / (12.0 * (n - 1.0));
  const boost::math::normal_distribution<double> normal;
  std::vector<double> medians;
  for (const auto& group : groups) medians.push_back(median(group));
  for (int i = 0; i < g.groups; ++i) {
    for (int j = i + 1; j < g.groups; ++j) {
      DunnPair p;
      p.i = i;
      p.j = j;
      p.mean_rank_difference = g.mean_ranks[i] - g.mean_ranks[j];
      p.z = p.mean_rank_difference / std::sqrt(variance * (1.0 / g.sizes[i] + 1.0 / g.sizes[j]));
      p.p_value = 2.0 * boost::math::cdf(boost::math::complement(normal, std::abs(p.z)));
      p.p_adjusted = std::min(1.0, p.p_value * r.number_of_pairs);
      p.median_difference = medians[i] - medians[j];
      r.pairs.push_back(p);
    }
  }
  r.defined = true;
  r.message = "ok";
  return r;
}

std::string KruskalWallisResult::brief_report() const {
  if (!defined) return "Kruskal-Wallis undefined: " + message;
  return "Kruskal-Wallis H(" + std::to_string(df) + ") = " + format_number("%.2f", h) +
         ", p = " + format_number("%.3g", p_value) +
         ", epsilon^2 = " + format_number("%.3f", epsilon_squared) + ", N = " + std::to_string(total);
}

std::string DunnResult::brief_report(const std::vector<std::string>& labels) const {
  if (!defined) return "Dunn undefined: " + message;
  const bool named = static_cast<int>(labels.size()) == groups;
  auto name = [&](int i) { return named ? labels[i] : "group " + std::to_string(i); };
  std::string out;
  for (const DunnPair& p : pairs) {
    if (!out.empty()) out += '\n';
    out += name(p.i) + " vs " + name(p.j) + ": z = " + format_number("%.3f", p.z) +
           ", p_bonf = " + format_number("%.3g", p.p_adjusted) +
           ", median diff = " + format_number("%.4g", p.median_difference);
  }
  return out;
}

}  // namespace salsa
