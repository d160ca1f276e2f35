// Statistics over runs, top to bottom: options, IQM, the stratified bootstrap,
// the probability of improvement, performance profiles, learning curves.
#include "salsa/eval/run_aggregates.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "salsa/core/validate.hpp"
#include "salsa/eval/statistics.hpp"

namespace salsa {

namespace {

// Throws unless the sample is non-empty and finite.
void check_sample(std::span<const double> values, const char* who) {
  if (values.empty())
    throw std::invalid_argument(std::string(who) + ": the sample is empty; pass at least one run");
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw std::invalid_argument(std::string(who) + ": value " + std::to_string(i) + " is not finite (" +
                                  std::to_string(values[i]) + "); leave failed runs out");
}

// Throws with the options' message when they are invalid.
void check_options(const BootstrapOptions& options, const char* who) {
  std::string error;
  if (!options.is_valid(&error)) throw std::invalid_argument(std::string(who) + ": " + error);
}

// Draws a resample of `from` (with replacement) into `into`.
void resample(const std::vector<double>& from, std::mt19937_64& rng, std::vector<double>& into) {
  const auto size = static_cast<std::uint64_t>(from.size());
  for (std::size_t i = 0; i < from.size(); ++i) into.push_back(from[static_cast<std::size_t>(rng() % size)]);
}

// The percentile interval of `boot` around `estimate`.
IntervalEstimate percentile_interval(double estimate, const std::vector<double>& boot, double confidence,
                                     int runs) {
  IntervalEstimate out;
  out.estimate = estimate;
  out.lower = quantile(boot, 0.5 * (1.0 - confidence));
  out.upper = quantile(boot, 0.5 * (1.0 + confidence));
  out.runs = runs;
  return out;
}

}  // namespace

bool BootstrapOptions::is_valid(std::string* error) const {
  SALSA_OPTION_GE(BootstrapOptions, resamples, 10);
  if (!(confidence > 0.0 && confidence < 1.0))
    return detail::option_fails(error, "BootstrapOptions::confidence", confidence, "in (0, 1), e.g. 0.95");
  return true;
}

double interquartile_mean(std::span<const double> values) {
  check_sample(values, "interquartile_mean");
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  const std::size_t cut = sorted.size() / 4;
  double sum = 0.0;
  for (std::size_t i = cut; i < sorted.size() - cut; ++i) sum += sorted[i];
  return sum / static_cast<double>(sorted.size() - 2 * cut);
}

IntervalEstimate stratified_bootstrap(const std::vector<std::vector<double>>& strata,
                                      const RunStatistic& statistic, const BootstrapOptions& options) {
  check_options(options, "stratified_bootstrap");
  if (strata.empty())
    throw std::invalid_argument("stratified_bootstrap: no stratum; pass at least one task's runs");
  std::vector<double> pooled;
  for (const std::vector<double>& s : strata) {
    check_sample(s, "stratified_bootstrap");
    pooled.insert(pooled.end(), s.begin(), s.end());
  }
  std::mt19937_64 rng(options.seed);
  std::vector<double> boot, draw;
  boot.reserve(static_cast<std::size_t>(options.resamples));
  for (int b = 0; b < options.resamples; ++b) {
    draw.clear();
    for (const std::vector<double>& s : strata) resample(s, rng, draw);
    boot.push_back(statistic(draw));
  }
  return percentile_interval(statistic(pooled), boot, options.confidence, static_cast<int>(pooled.size()));
}

IntervalEstimate iqm_interval(const std::vector<double>& runs, const BootstrapOptions& options) {
  return stratified_bootstrap(
      {runs}, [](std::span<const double> v) { return interquartile_mean(v); }, options);
}

IntervalEstimate median_interval(const std::vector<double>& runs, const BootstrapOptions& options) {
  return stratified_bootstrap(
      {runs}, [](std::span<const double> v) { return median(v); }, options);
}

namespace {

// Throws unless the sample is non-empty and holds no NaN or -inf (+inf: a censored run).
void check_censored_sample(std::span<const double> values, const char* who) {
  if (values.empty())
    throw std::invalid_argument(std::string(who) + ": the sample is empty; pass at least one run");
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::isnan(values[i]) || values[i] == -std::numeric_limits<double>::infinity())
      throw std::invalid_argument(std::string(who) + ": value " + std::to_string(i) + " is " +
                                  std::to_string(values[i]) + "; pass a time, or +inf for a censored run");
}

// The linear quantile of `sorted` (ascending, may end in +inf), +inf when it touches a +inf value.
double quantile_with_infinity(const std::vector<double>& sorted, double q) {
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const double frac = h - static_cast<double>(lo);
  if (lo + 1 >= sorted.size() || frac == 0.0) return sorted[lo];
  if (std::isinf(sorted[lo + 1])) return std::numeric_limits<double>::infinity();
  return std::lerp(sorted[lo], sorted[lo + 1], frac);
}

}  // namespace

double censored_median(std::span<const double> values) {
  check_censored_sample(values, "censored_median");
  std::vector<double> v(values.begin(), values.end());
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  if (n % 2 == 1) return v[n / 2];
  if (std::isinf(v[n / 2])) return std::numeric_limits<double>::infinity();
  return std::lerp(v[n / 2 - 1], v[n / 2], 0.5);  // as median(): the same bits on finite samples
}

IntervalEstimate censored_median_interval(const std::vector<double>& values,
                                          const BootstrapOptions& options) {
  check_options(options, "censored_median_interval");
  IntervalEstimate out;
  out.estimate = censored_median(values);
  std::mt19937_64 rng(options.seed);
  std::vector<double> boot, draw;
  boot.reserve(static_cast<std::size_t>(options.resamples));
  for (int b = 0; b < options.resamples; ++b) {
    draw.clear();
    resample(values, rng, draw);
    boot.push_back(censored_median(draw));
  }
  std::sort(boot.begin(), boot.end());
  out.lower = quantile_with_infinity(boot, 0.5 * (1.0 - options.confidence));
  out.upper = quantile_with_infinity(boot, 0.5 * (1.0 + options.confidence));
  out.runs = static_cast<int>(values.size());
  return out;
}

double probability_of_improvement(std::span<const double> x, std::span<const double> y,
                                  bool higher_is_better) {
  check_sample(x, "probability_of_improvement");
  check_sample(y, "probability_of_improvement");
  double wins = 0.0;
  for (double a : x)
    for (double b : y) {
      const double d = higher_is_better ? a - b : b - a;
      wins += d > 0.0 ? 1.0 : d == 0.0 ? 0.5 : 0.0;
    }
  return wins / (static_cast<double>(x.size()) * static_cast<double>(y.size()));
}

IntervalEstimate probability_of_improvement_interval(const std::vector<double>& x,
                                                     const std::vector<double>& y, bool higher_is_better,
                                                     const BootstrapOptions& options) {
  check_options(options, "probability_of_improvement_interval");
  const double estimate = probability_of_improvement(x, y, higher_is_better);
  std::mt19937_64 rng(options.seed);
  std::vector<double> boot, bx, by;
  for (int b = 0; b < options.resamples; ++b) {
    bx.clear();
    by.clear();
    resample(x, rng, bx);
    resample(y, rng, by);
    boot.push_back(probability_of_improvement(bx, by, higher_is_better));
  }
  return percentile_interval(estimate, boot, options.confidence, static_cast<int>(x.size() + y.size()));
}

std::vector<ProfilePoint> performance_profile(std::span<const double> values,
                                              std::span<const double> thresholds, bool above) {
  check_sample(values, "performance_profile");
  std::vector<ProfilePoint> out;
  for (double tau : thresholds) {
    long k = 0;
    for (double v : values) k += above ? v > tau : v < tau;
    ProfilePoint p;
    p.threshold = tau;
    p.runs = static_cast<long>(values.size());
    p.fraction = wilson_interval(k, p.runs);
    out.push_back(p);
  }
  return out;
}

std::vector<IntervalEstimate> aggregate_curves(const std::vector<RunCurve>& runs,
                                               std::span<const double> grid,
                                               const BootstrapOptions& options) {
  check_options(options, "aggregate_curves");
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const RunCurve& c = runs[r];
    if (c.x.size() != c.y.size() || !std::is_sorted(c.x.begin(), c.x.end()))
      throw std::invalid_argument("aggregate_curves: run " + std::to_string(r) +
                                  " has x and y of different lengths or an x that is not ascending");
    if (!c.y.empty()) check_sample(c.y, "aggregate_curves");
  }
  std::vector<IntervalEstimate> out;
  for (double g : grid) {
    std::vector<double> at;
    for (const RunCurve& c : runs) {
      const auto it = std::upper_bound(c.x.begin(), c.x.end(), g);  // first x > g
      if (it != c.x.begin()) at.push_back(c.y[static_cast<std::size_t>(it - c.x.begin()) - 1]);
    }
    out.push_back(at.empty() ? IntervalEstimate{} : iqm_interval(at, options));
  }
  return out;
}

std::vector<double> linear_grid(double first, double last, int count) {
  if (count < 1) throw std::invalid_argument("linear_grid: count " + std::to_string(count) + " must be >= 1");
  if (count == 1) return {last};
  std::vector<double> g(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) g[static_cast<std::size_t>(i)] = first + (last - first) * i / (count - 1.0);
  return g;
}

}  // namespace salsa
