// Statistics over training runs (seeds), as rliable reports them (Agarwal et
// al. 2021, "Deep RL at the Edge of the Statistical Precipice"): the
// interquartile mean and the median with stratified-bootstrap percentile
// confidence intervals, the probability of improvement between two trainers
// with its interval, performance profiles, and learning curves aggregated on a
// common axis. Every bootstrap is seeded and portable (indices are rng() modulo
// the stratum size of a std::mt19937_64), so a table is a function of its runs
// and options. Formulas: docs/statistics.md "Statistics over runs".
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "salsa/eval/proportions.hpp"

namespace salsa {

// Options of every bootstrap interval.
struct BootstrapOptions {
  int resamples = 2000;      // [-] bootstrap resamples (rliable's examples: 2000); >= 10
  double confidence = 0.95;  // [-] two-sided level of the percentile interval, in (0, 1)
  std::uint64_t seed = 1;    // [-] seed of the std::mt19937_64 that draws the resample indices

  // Ceres-style validation: false and a message naming BootstrapOptions::field, value and rule.
  bool is_valid(std::string* error) const;
};

// A point estimate with its confidence interval; NaN throughout when there are no runs.
struct IntervalEstimate {
  double estimate = std::numeric_limits<double>::quiet_NaN();  // [same unit as the runs]
  double lower = std::numeric_limits<double>::quiet_NaN();     // [same unit]
  double upper = std::numeric_limits<double>::quiet_NaN();     // [same unit]
  int runs = 0;                                                // [-] runs behind it
};

// A statistic of a sample of runs.
using RunStatistic = std::function<double(std::span<const double>)>;

// The interquartile mean, scipy.stats.trim_mean(x, 0.25) as rliable: the mean of
// the sorted values with floor(n / 4) cut from each end. Throws std::invalid_argument
// on an empty sample or a non-finite value.
double interquartile_mean(std::span<const double> values);

// The statistic of the strata pooled, with the percentile interval of a
// stratified bootstrap: each resample draws every stratum's size with
// replacement from that stratum alone (strata in order, indices rng() % size),
// the statistic sees the pooled resample; the interval is the (1 -/+ confidence)
// / 2 quantiles (statistics.hpp's linear quantile) of the resampled statistics.
// Strata are the tasks (one here: the risk-averse scenario). Throws
// std::invalid_argument for invalid options, no stratum, an empty stratum or a non-finite value.
IntervalEstimate stratified_bootstrap(const std::vector<std::vector<double>>& strata,
                                      const RunStatistic& statistic, const BootstrapOptions& options);

// interquartile_mean and median (statistics.hpp) of one trainer's runs, with their intervals (one stratum).
IntervalEstimate iqm_interval(const std::vector<double>& runs, const BootstrapOptions& options);
IntervalEstimate median_interval(const std::vector<double>& runs, const BootstrapOptions& options);

// The median of a sample in which a run that never reached its target counts as
// +inf (right-censored at the end of its training, ranked after every run that
// reached it): the middle order statistic (n odd) or the mean of the two middle
// ones (n even), so +inf as soon as half the runs (n even) or more than half
// (n odd) are censored. Throws std::invalid_argument on an empty sample, a NaN
// or -inf.
double censored_median(std::span<const double> values);

// censored_median with its percentile bootstrap interval, drawn as
// median_interval draws (one stratum, indices rng() % size); the quantiles of
// the resampled medians are statistics.hpp's linear ones, except that a
// quantile that falls on or next to a +inf resample is +inf (an upper bound
// the runs do not bound). `runs` counts every run, censored ones included.
IntervalEstimate censored_median_interval(const std::vector<double>& values, const BootstrapOptions& options);

// P(X > Y) for a run X of x and a run Y of y, ties counting 1/2 (rliable's
// probability of improvement on one task): (1 / (n m)) sum_i sum_j S(x_i, y_j), S = 1, 1/2, 0 for
// x_i >, =, < y_j. `higher_is_better` false compares -x and -y (a risk: X better when lower).
// Throws std::invalid_argument on an empty sample or a non-finite value.
double probability_of_improvement(std::span<const double> x, std::span<const double> y,
                                  bool higher_is_better);

// The same with its bootstrap interval: each resample redraws x, then y, from themselves.
IntervalEstimate probability_of_improvement_interval(const std::vector<double>& x,
                                                     const std::vector<double>& y, bool higher_is_better,
                                                     const BootstrapOptions& options);

// An interval of a probability of improvement that excludes 0.5: the runs tell
// the two apart. False for an undefined (NaN) estimate.
inline bool told_apart(const IntervalEstimate& p) {
  return std::isfinite(p.estimate) && (p.lower > 0.5 || p.upper < 0.5);
}

// One point of a performance profile.
struct ProfilePoint {
  double threshold = 0.0;       // [same unit as the runs] tau
  ProportionInterval fraction;  // [-] runs with value > tau (above) or < tau (below), Wilson 95 % interval
  long runs = 0;                // [-] n
};

// The fraction of runs strictly above (or below) each threshold, with its Wilson interval
// (proportions.hpp). Throws std::invalid_argument on an empty sample or a non-finite value.
std::vector<ProfilePoint> performance_profile(std::span<const double> values,
                                              std::span<const double> thresholds, bool above);

// One run's learning curve: x ascending (env steps or wall seconds), y its value there.
struct RunCurve {
  std::vector<double> x;  // [env steps or s] ascending
  std::vector<double> y;  // [same unit as the metric]
};

// The IQM across runs, with its bootstrap interval, at each grid point. A run's
// value at g is its last y with x <= g (a run holds its latest report; after its
// last point it keeps its final value); a run whose first x is after g is left
// out (`runs` counts those in); no run in: NaN. Throws std::invalid_argument on
// a curve whose x and y differ in length, whose x is not ascending, or whose values are not finite.
std::vector<IntervalEstimate> aggregate_curves(const std::vector<RunCurve>& runs,
                                               std::span<const double> grid, const BootstrapOptions& options);

// `count` points evenly from `first` to `last` (both included); count 1: {last}.
std::vector<double> linear_grid(double first, double last, int count);

}  // namespace salsa
