// salsa-bench's statistics over seeds: per trainer IQM and median with
// bootstrap intervals, the fraction reaching the paper's result (Wilson), the
// probability of improvement of every pair, performance profiles, and the
// learning curves' IQM bands. Writes aggregate.csv, aggregate_curves.csv.
#include "bench_aggregate.hpp"

#include <algorithm>
#include <cmath>

#include "experiment.hpp"
#include "salsa/eval/csv.hpp"

namespace salsa::cli {
namespace {

namespace fs = std::filesystem;

// A double or an empty field.
CsvField number(double v) { return std::isfinite(v) ? CsvField(v) : CsvField(std::nullopt); }

// The finite values of one metric over a trainer's runs.
std::vector<double> finite_values(const TrainerRuns& t, double RunMetrics::*field) {
  std::vector<double> v;
  for (const RunMetrics& m : t.metrics)
    if (std::isfinite(m.*field)) v.push_back(m.*field);
  return v;
}

// "0.95 [0.9, 1]" or "-".
std::string interval_text(const IntervalEstimate& e) {
  if (!std::isfinite(e.estimate)) return "-";
  return format_number(e.estimate) + " [" + format_number(e.lower) + ", " + format_number(e.upper) + "]";
}

// The two metrics the statistics are about: the name, the field, higher is better.
struct Metric {
  const char* name;
  double RunMetrics::*field;
  bool higher_is_better;
};
const Metric kMetrics[] = {{"success_rate", &RunMetrics::success_rate, true},
                           {"max_norm_risk", &RunMetrics::max_norm_risk, false}};

// A row of aggregate.csv.
void put_row(CsvWriter& out, const std::string& trainer, const std::string& other, const std::string& metric,
             const std::string& statistic, double threshold, double estimate, double lower, double upper,
             long runs) {
  out.write_row({trainer, other, metric, statistic, number(threshold), number(estimate), number(lower),
                 number(upper), runs});
}

// The per-trainer rows (IQM, median, profiles, paper's result) and the summary table.
std::string per_trainer(CsvWriter& out, const std::vector<TrainerRuns>& trainers, const BootstrapOptions& o) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::string md =
      "| trainer | runs | success IQM | success median | risk IQM | risk median | paper's result | "
      "success > 0.9 | risk < 1 |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const TrainerRuns& t : trainers) {
    std::string cells;
    for (const Metric& m : kMetrics) {
      const std::vector<double> v = finite_values(t, m.field);
      const IntervalEstimate iqm = v.empty() ? IntervalEstimate{} : iqm_interval(v, o);
      const IntervalEstimate med = v.empty() ? IntervalEstimate{} : median_interval(v, o);
      put_row(out, t.label, "", m.name, "iqm", nan, iqm.estimate, iqm.lower, iqm.upper, iqm.runs);
      put_row(out, t.label, "", m.name, "median", nan, med.estimate, med.lower, med.upper, med.runs);
      cells += " | " + interval_text(iqm) + " | " + interval_text(med);
      if (v.empty()) continue;
      const std::vector<double> taus = m.higher_is_better ? success_thresholds() : risk_thresholds();
      for (const ProfilePoint& p : performance_profile(v, taus, m.higher_is_better))
        put_row(out, t.label, "", m.name, m.higher_is_better ? "profile_above" : "profile_below", p.threshold,
                p.fraction.estimate, p.fraction.lower, p.fraction.upper, p.runs);
    }
    const long k = std::count(t.paper.begin(), t.paper.end(), true), n = static_cast<long>(t.paper.size());
    const ProportionInterval w = wilson_interval(k, n);
    put_row(out, t.label, "", "paper_result", "fraction", nan, w.estimate, w.lower, w.upper, n);
    const auto profile_cell = [&](double RunMetrics::*field, double tau, bool above) {
      const std::vector<double> v = finite_values(t, field);
      if (v.empty()) return std::string("-");
      const ProfilePoint p = performance_profile(v, std::vector<double>{tau}, above)[0];
      return format_number(p.fraction.estimate) + " [" + format_number(p.fraction.lower) + ", " +
             format_number(p.fraction.upper) + "]";
    };
    md += "| " + t.label + " | " + std::to_string(n) + cells + " | " + std::to_string(k) + "/" +
          std::to_string(n) + " [" + format_number(w.lower) + ", " + format_number(w.upper) + "] | " +
          profile_cell(&RunMetrics::success_rate, 0.9, true) + " | " +
          profile_cell(&RunMetrics::max_norm_risk, 1.0, false) + " |\n";
  }
  return md;
}

// The probability-of-improvement rows of every ordered pair and the summary table (each pair once).
std::string pairs(CsvWriter& out, const std::vector<TrainerRuns>& trainers, const BootstrapOptions& o) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::string md = "| A | B | P(A > B) in success | P(A < B) in risk | told apart |\n|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < trainers.size(); ++i)
    for (std::size_t j = 0; j < trainers.size(); ++j) {
      if (i == j) continue;
      std::string cells, apart;
      for (const Metric& m : kMetrics) {
        const std::vector<double> x = finite_values(trainers[i], m.field),
                                  y = finite_values(trainers[j], m.field);
        IntervalEstimate p;
        if (!x.empty() && !y.empty()) p = probability_of_improvement_interval(x, y, m.higher_is_better, o);
        put_row(out, trainers[i].label, trainers[j].label, m.name, "probability_of_improvement", nan,
                p.estimate, p.lower, p.upper, p.runs);
        cells += " | " + interval_text(p);
        if (told_apart(p))
          apart += std::string(apart.empty() ? "" : ", ") + (m.higher_is_better ? "success" : "risk");
      }
      if (i < j)
        md += "| " + trainers[i].label + " | " + trainers[j].label + cells + " | " +
              (apart.empty() ? "no" : apart) + " |\n";
    }
  return md;
}

// aggregate_curves.csv: the IQM band of each trainer's training curves on 50-point grids.
void write_curve_bands(const fs::path& path, const std::vector<TrainerRuns>& trainers,
                       const BootstrapOptions& o) {
  CsvWriter out(path, {"trainer", "axis", "x", "metric", "iqm", "lower", "upper", "runs"});
  for (const TrainerRuns& t : trainers) {
    std::vector<CsvTable> tables;
    for (const fs::path& f : t.curve_files) tables.push_back(CsvTable::read(f));
    for (const char* axis : {"env_steps", "wall_s"})
      for (const char* metric : {"success_rate", "mean_return"}) {
        std::vector<RunCurve> curves;
        double end = 0.0;
        for (const CsvTable& table : tables) {
          if (!table.has_column(axis) || !table.has_column(metric)) continue;
          const auto xs = table.numeric_column(axis), ys = table.numeric_column(metric);
          RunCurve c;
          for (std::size_t r = 0; r < xs.size(); ++r)
            if (xs[r] && ys[r] && std::isfinite(*ys[r]) && (c.x.empty() || *xs[r] >= c.x.back())) {
              c.x.push_back(*xs[r]);
              c.y.push_back(*ys[r]);
            }
          if (!c.x.empty()) end = std::max(end, c.x.back());
          curves.push_back(std::move(c));
        }
        if (curves.empty() || end <= 0.0) continue;
        const std::vector<double> grid = linear_grid(end / 50.0, end, 50);
        const std::vector<IntervalEstimate> band = aggregate_curves(curves, grid, o);
        for (std::size_t g = 0; g < grid.size(); ++g)
          out.write_row({t.label, axis, grid[g], metric, number(band[g].estimate), number(band[g].lower),
                         number(band[g].upper), band[g].runs});
      }
  }
  out.commit();
}

}  // namespace

std::vector<double> success_thresholds() { return linear_grid(0.0, 1.0, 21); }

std::vector<double> risk_thresholds() { return linear_grid(0.0, 1.5, 31); }

std::string write_aggregates(const fs::path& dir, const std::vector<TrainerRuns>& trainers,
                             const BootstrapOptions& options) {
  CsvWriter out(dir / "aggregate.csv", {"trainer", "other", "metric", "statistic", "threshold", "estimate",
                                        "lower", "upper", "runs"});
  const std::string table = per_trainer(out, trainers, options);
  const std::string pair_table = pairs(out, trainers, options);
  out.commit();
  write_curve_bands(dir / "aggregate_curves.csv", trainers, options);
  const int percent = static_cast<int>(std::lround(100 * options.confidence));
  return "## Interval estimates over seeds\n\n" + table + "\nPoint estimate [" + std::to_string(percent) +
         " % interval] over the seeds (Agarwal et al. 2021). "
         "IQM = interquartile mean (mean of the runs with floor(n/4) cut from each end); IQM and median "
         "intervals: percentile stratified bootstrap over the runs (one stratum, " +
         std::to_string(options.resamples) + " resamples, seed " + std::to_string(options.seed) +
         "); success = the evaluation success rate, risk = the median normalised max risk of the evaluation "
         "(lower is better). Paper's result k/n with the Wilson 95 % interval; success > 0.9 and risk < 1: "
         "the fraction of runs above / below that threshold (a point of the performance profile, Wilson 95 "
         "%; "
         "every threshold in aggregate.csv and figures/performance_profiles.svg).\n\n"
         "### Probability of improvement\n\n" +
         pair_table +
         "\nP(A > B) = the probability that a run of A beats a run of B (ties 1/2), with its bootstrap "
         "interval "
         "(A's and B's runs resampled); 'told apart' names the metrics whose interval excludes 0.5. Where it "
         "says 'no', these seeds cannot tell the two trainers apart.\n\n"
         "Learning curves with IQM bands against env steps and wall seconds: aggregate_curves.csv, "
         "figures/learning_curves_ci.svg (the training curves' success rate and mean return per batch or "
         "generation; a search trainer's are over its perturbed candidates, not the deployed mean).\n";
}

}  // namespace salsa::cli
