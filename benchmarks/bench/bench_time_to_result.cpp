// Time to the paper's result in the periodic evaluation: 1. the values of a metric with
// censored runs as +inf, 2. which of two trainers gets there first, 3. the per-run file,
// 4. the per-trainer file and table.
#include "bench_time_to_result.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "experiment.hpp"
#include "salsa/eval/csv.hpp"

namespace salsa::cli {
namespace {

namespace fs = std::filesystem;

// ---- 1. The values of a metric, censored runs as +inf ------------------------------

// The metrics of a time to result: the name and where it lives.
struct TimeMetric {
  const char* name;
  double TimeToResult::*field;
};
constexpr TimeMetric kTimeMetrics[] = {{"wall_s", &TimeToResult::wall_s},
                                       {"env_steps", &TimeToResult::env_steps}};

// A number, "inf" for +inf, empty for NaN.
CsvField time_field(double v) {
  if (std::isinf(v)) return CsvField("inf");
  return std::isnan(v) ? CsvField(std::nullopt) : CsvField(v);
}

// "inf" or the number.
std::string time_text(double v) { return std::isinf(v) ? "inf" : format_number(v); }

// A trainer's values of one metric, a censored run as `censored`; empty when a reached run
// has no value (wall_s of a --no-wall-time run).
std::vector<double> run_values(const TrainerTimes& t, double TimeToResult::*field, double censored) {
  std::vector<double> v;
  for (const TimeToResult& r : t.runs) {
    if (r.reached && std::isnan(r.*field)) return {};
    v.push_back(r.reached ? r.*field : censored);
  }
  return v;
}

// The interval of one metric over a trainer's runs (censored: +inf); NaN throughout when a
// reached run has no value.
IntervalEstimate metric_interval(const TrainerTimes& t, double TimeToResult::*field,
                                 const BootstrapOptions& options) {
  const std::vector<double> v = run_values(t, field, std::numeric_limits<double>::infinity());
  if (v.empty()) return IntervalEstimate{};
  return censored_median_interval(v, options);
}

// "12.3 [8.1, inf]", "not reached by half the seeds (CI from 8.1)" or "-".
std::string cell_text(const IntervalEstimate& e) {
  if (std::isnan(e.estimate)) return "-";
  if (std::isinf(e.estimate))
    return "censored: not reached by half the seeds" +
           (std::isfinite(e.lower) ? " (95 % CI from " + time_text(e.lower) + ")" : std::string());
  return time_text(e.estimate) + " [" + time_text(e.lower) + ", " + time_text(e.upper) + "]";
}

// ---- 2. Which of two trainers gets there first ---------------------------------------

// P(a run of A gets there before a run of B), ties 1/2, with its bootstrap interval;
// NaN when either has no comparable times.
IntervalEstimate probability_first(const TrainerTimes& a, const TrainerTimes& b, double TimeToResult::*field,
                                   const BootstrapOptions& options) {
  // A censored run reads as "never", after every run that got there and tied with the other
  // censored runs (docs/statistics.md), through a finite stand-in for +inf that
  // probability_of_improvement accepts.
  constexpr double never = std::numeric_limits<double>::max();
  const std::vector<double> x = run_values(a, field, never), y = run_values(b, field, never);
  if (x.empty() || y.empty()) return IntervalEstimate{};
  return probability_of_improvement_interval(x, y, /*higher_is_better=*/false, options);
}

// The rows of every ordered pair (time_to_result.csv) and the markdown table, each pair once.
std::string pair_rows(CsvWriter& out, const std::vector<TrainerTimes>& trainers,
                      const BootstrapOptions& options) {
  std::string md =
      "\n### Which trainer gets there first\n\n"
      "| A | B | P(A first) in train wall s [95 % CI] | P(A first) in env steps [95 % CI] | told apart |\n"
      "|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < trainers.size(); ++i)
    for (std::size_t j = 0; j < trainers.size(); ++j) {
      if (i == j) continue;
      std::string cells, apart;
      for (const TimeMetric& m : kTimeMetrics) {
        const IntervalEstimate p = probability_first(trainers[i], trainers[j], m.field, options);
        out.write_row({trainers[i].label, trainers[j].label, m.name, "probability_first",
                       time_field(p.estimate), time_field(p.lower), time_field(p.upper),
                       CsvField(std::nullopt), CsvField(std::nullopt), static_cast<long>(p.runs)});
        cells += " | " + cell_text(p);  // a probability: finite, or "-" when undefined
        if (told_apart(p)) apart += std::string(apart.empty() ? "" : ", ") + m.name;
      }
      if (i < j)
        md += "| " + trainers[i].label + " | " + trainers[j].label + cells + " | " +
              (apart.empty() ? "no" : apart) + " |\n";
    }
  return md +
         "\nP(A first): the probability that a run of A meets the paper's result at a smaller train wall "
         "time (env steps) than a run of B, over all pairs of their seeds; a censored run reads as never: "
         "two censored runs tie (1/2), a censored run comes after every run that got there. Percentile "
         "bootstrap 95 % interval, each "
         "trainer's runs redrawn from themselves. Told apart: the interval excludes 0.5.\n";
}

// ---- 3. The per-run file --------------------------------------------------------------

// Runs that reached the target.
int reached_count(const TrainerTimes& t) {
  int n = 0;
  for (const TimeToResult& r : t.runs) n += r.reached;
  return n;
}

// Writes time_to_result_runs.csv.
void write_runs(const fs::path& path, const std::vector<TrainerTimes>& trainers) {
  CsvWriter out(path, {"trainer", "seed", "reached", "wall_s", "env_steps", "episodes", "evaluations"});
  for (const TrainerTimes& t : trainers)
    for (std::size_t i = 0; i < t.runs.size(); ++i) {
      const TimeToResult& r = t.runs[i];
      out.write_row({t.label, t.seeds[i], r.reached ? "1" : "0", time_field(r.wall_s),
                     time_field(r.env_steps), time_field(r.episodes), static_cast<long>(r.evaluations)});
    }
  out.commit();
}

}  // namespace

// ---- 4. The per-trainer file and table ----------------------------------------------

std::string write_time_to_result(const fs::path& dir, const std::vector<TrainerTimes>& trainers,
                                 const ResultCriterion& criterion, const BootstrapOptions& options) {
  write_runs(dir / "time_to_result_runs.csv", trainers);
  CsvWriter out(dir / "time_to_result.csv", {"trainer", "other", "metric", "statistic", "estimate", "lower",
                                             "upper", "reached", "censored", "runs"});
  std::string md =
      "## Wall time to the paper's result\n\n"
      "| trainer | reached | censored | median train wall s [95 % CI] | median env steps [95 % CI] |\n"
      "|---|---|---|---|---|\n";
  for (const TrainerTimes& t : trainers) {
    const int reached = reached_count(t), runs = static_cast<int>(t.runs.size());
    md += "| " + t.label + " | " + std::to_string(reached) + "/" + std::to_string(runs) + " | " +
          std::to_string(runs - reached);
    for (const TimeMetric& m : kTimeMetrics) {
      const IntervalEstimate e = metric_interval(t, m.field, options);
      out.write_row({t.label, CsvField(std::nullopt), m.name, "censored_median", time_field(e.estimate),
                     time_field(e.lower), time_field(e.upper), reached, runs - reached, runs});
      md += " | " + cell_text(e);
    }
    md += " |\n";
  }
  const std::string pairs = pair_rows(out, trainers, options);
  out.commit();
  char buf[160];
  std::snprintf(buf, sizeof buf, "eval_success_rate >= %.2f and eval_threshold_reached_rate <= %.2f",
                criterion.min_success_rate, criterion.max_threshold_reached_rate);
  return md +
         "\nPer run: the training wall time (`wall_s`, summed over resumed sessions) and env steps of "
         "the first curve.csv row whose periodic evaluation (`--eval-every`: mean action, the run's "
         "fixed evaluation episodes, not in the budget) has " +
         std::string(buf) +
         " (the paper's result, as the final criterion above reads it); a run with no such row is "
         "censored at the end of its training. Per trainer: the median over "
         "seeds with censored runs counted as +inf (so it is censored itself once half the seeds, or more "
         "than half for an odd count, are), and its " +
         std::to_string(options.resamples) + "-resample percentile bootstrap 95 % interval (seed " +
         std::to_string(options.seed) +
         "), whose bound is inf where it falls on a censored resample. Per run: time_to_result_runs.csv; "
         "per trainer and pair: time_to_result.csv.\n" +
         pairs;
}

}  // namespace salsa::cli
