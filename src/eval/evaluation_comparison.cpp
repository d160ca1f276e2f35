#include "salsa/eval/evaluation_comparison.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <stdexcept>

#include "salsa/eval/csv.hpp"
#include "salsa/rl/episode_record.hpp"

namespace salsa {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string format(const char* fmt, double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// A JSON number, or null for NaN (JSON has no NaN).
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace

const std::vector<ComparedMetric>& compared_metrics() {
  static const std::vector<ComparedMetric> m = {
      {"max_norm_risk_0", "normalised max risk", "-"},
      {"steer_input_0", "CEI steering input", "s"},
      {"sidestep_input_0", "CEI sidestepping input", "s"},
      {"robot_finish_s", "robot time to finish", "s"},
      {"min_distance", "minimum distance", "m"},
      // Beside the paper's metric (docs/statistics.md); absent from files of before them: no values.
      {"max_norm_risk_after_1s_0", "normalised max risk after the first second", "-"},
      {"mean_norm_risk_until_pass_0", "mean normalised risk until the agents pass", "-"},
      {"max_norm_risk_recorded_0", "normalised max risk as the reference code records it", "-"},
  };
  return m;
}

bool is_beside_paper(const std::string& column) {
  return column == "max_norm_risk_after_1s_0" || column == "mean_norm_risk_until_pass_0" ||
         column == "max_norm_risk_recorded_0";
}

namespace {

// Refuses a file that is not one robot's evaluation: several robots mixed, or
// a salsa simulate output (agent 1 a CEI pedestrian, no robot). A file without
// a robot column is taken as one robot's.
void check_one_robot(const CsvTable& table, const std::filesystem::path& path) {
  if (!table.has_column("robot")) return;  // a hand-made file of the compared metrics only
  const std::vector<std::string>& robots = table.column("robot");
  for (std::size_t row = 0; row < robots.size(); ++row) {
    if (robots[row] == "cei")
      throw std::runtime_error(path.string() + " line " + std::to_string(table.line_of_row(row)) +
                               ": robot 'cei' is a salsa simulate output (two CEI pedestrians, no robot); "
                               "give the folders of salsa evaluate runs");
    if (robots[row] != robots.front())
      throw std::runtime_error(path.string() + " line " + std::to_string(table.line_of_row(row)) +
                               ": robot '" + robots[row] + "' after '" + robots.front() + "' on line " +
                               std::to_string(table.line_of_row(0)) +
                               ": one file must hold one robot's evaluation; split it by robot");
  }
}

}  // namespace

EvaluationSample read_evaluation(const std::filesystem::path& episodes_csv, const std::string& label) {
  if (!std::filesystem::exists(episodes_csv))
    throw std::runtime_error(episodes_csv.string() +
                             ": no such folder or file; expected an evaluation folder "
                             "holding episodes.csv (from salsa evaluate) or the episodes.csv itself");
  const std::filesystem::path path =
      std::filesystem::is_directory(episodes_csv) ? episodes_csv / "episodes.csv" : episodes_csv;
  const CsvTable table = CsvTable::read(path);
  if (table.row_count() == 0)
    throw std::runtime_error(path.string() + ": no episodes (only a header); rerun the evaluation");
  check_one_robot(table, path);
  EvaluationSample s;
  s.label = label;
  s.source = path.string();
  s.episodes = static_cast<int>(table.row_count());
  const auto& end_states = table.column("end_state");
  for (std::size_t row = 0; row < end_states.size(); ++row) {
    const std::string& e = end_states[row];
    if (e == "finished") ++s.finished;
    else if (e == "collision") ++s.collision;
    else if (e == "out_of_bounds") ++s.out_of_bounds;
    else if (e == "timeout") ++s.timeout;
    else
      throw std::runtime_error(path.string() + " line " + std::to_string(table.line_of_row(row)) +
                               ", column 'end_state': '" + e +
                               "' is not an end state; valid: finished, collision, out_of_bounds, timeout");
  }
  for (const ComparedMetric& m : compared_metrics()) {
    std::vector<double> v;
    if (is_beside_paper(m.column) && !table.has_column(m.column)) {  // an episodes.csv of before them
      s.values.push_back(std::move(v));
      continue;
    }
    for (const auto& x : table.numeric_column(m.column))
      if (x) v.push_back(*x);
    if (m.column == "max_norm_risk_0")
      for (double x : v) s.threshold_reached += reached_threshold(x);
    s.values.push_back(std::move(v));
  }
  return s;
}

EvaluationComparison compare_evaluations(std::vector<EvaluationSample> samples) {
  if (samples.empty()) throw std::invalid_argument("compare_evaluations: no evaluation given");
  std::set<std::string> seen;
  for (const auto& s : samples) {
    if (!seen.insert(s.label).second)
      throw std::invalid_argument("compare_evaluations: the label '" + s.label +
                                  "' is given twice; give every evaluation its own label");
    if (s.values.size() != compared_metrics().size())
      throw std::invalid_argument("compare_evaluations: '" + s.label + "' was not read by read_evaluation");
  }
  EvaluationComparison c;
  c.samples = std::move(samples);
  for (std::size_t m = 0; m < compared_metrics().size(); ++m) {
    MetricComparison mc;
    mc.metric = compared_metrics()[m];
    std::vector<std::vector<double>> groups;
    for (const auto& s : c.samples) {
      const auto& v = s.values[m];
      groups.push_back(v);
      mc.count.push_back(static_cast<int>(v.size()));
      mc.median.push_back(v.empty() ? kNaN : median(v));
      mc.q25.push_back(v.empty() ? kNaN : quantile(v, 0.25));
      mc.q75.push_back(v.empty() ? kNaN : quantile(v, 0.75));
    }
    mc.kruskal_wallis = kruskal_wallis(groups);
    mc.dunn = dunn_test(groups);
    c.metrics.push_back(std::move(mc));
  }
  return c;
}

const MetricComparison& EvaluationComparison::metric(const std::string& column) const {
  for (const auto& m : metrics)
    if (m.metric.column == column) return m;
  throw std::out_of_range("EvaluationComparison: no metric '" + column + "'");
}

std::string format_p_value(double p) {
  if (p == 0.0) return "< 1e-300";
  return format(p < 1e-3 ? "%.3g" : "%.4f", p);
}

nlohmann::json EvaluationComparison::to_json() const {
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& s : samples)
    robots.push_back({{"label", s.label},
                      {"source", s.source},
                      {"episodes", s.episodes},
                      {"finished", s.finished},
                      {"collision", s.collision},
                      {"out_of_bounds", s.out_of_bounds},
                      {"timeout", s.timeout},
                      {"threshold_reached", s.threshold_reached}});
  nlohmann::json out_metrics = nlohmann::json::array();
  for (const auto& m : metrics) {
    nlohmann::json per_robot = nlohmann::json::array();
    for (std::size_t g = 0; g < samples.size(); ++g)
      per_robot.push_back({{"label", samples[g].label},
                           {"count", m.count[g]},
                           {"median", number_or_null(m.median[g])},
                           {"q25", number_or_null(m.q25[g])},
                           {"q75", number_or_null(m.q75[g])}});
    const auto& kw = m.kruskal_wallis;
    nlohmann::json kw_json = {
        {"defined", kw.defined}, {"message", kw.message}, {"N", kw.total}, {"df", kw.df}};
    kw_json["H"] = kw.defined ? nlohmann::json(kw.h) : nlohmann::json();
    kw_json["p"] = kw.defined ? nlohmann::json(kw.p_value) : nlohmann::json();
    kw_json["epsilon_squared"] = kw.defined ? nlohmann::json(kw.epsilon_squared) : nlohmann::json();
    kw_json["tie_correction"] = kw.defined ? nlohmann::json(kw.tie_correction) : nlohmann::json();
    nlohmann::json pairs = nlohmann::json::array();
    for (const auto& p : m.dunn.pairs)
      pairs.push_back({{"a", samples[p.i].label},
                       {"b", samples[p.j].label},
                       {"mean_rank_difference", p.mean_rank_difference},
                       {"z", p.z},
                       {"p", p.p_value},
                       {"p_bonferroni", p.p_adjusted},
                       {"median_difference", p.median_difference}});
    out_metrics.push_back({{"column", m.metric.column},
                           {"title", m.metric.title},
                           {"unit", m.metric.unit},
                           {"robots", per_robot},
                           {"kruskal_wallis", kw_json},
                           {"dunn",
                            {{"defined", m.dunn.defined},
                             {"message", m.dunn.message},
                             {"correction", "bonferroni"},
                             {"pairs", pairs}}}});
  }
  return {{"robots", robots}, {"metrics", out_metrics}};
}

std::string EvaluationComparison::markdown() const {
  std::string out =
      "| robot | episodes | finished | collision | out of bounds | timeout | CEI at its threshold |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const auto& s : samples)
    out += "| " + s.label + " | " + std::to_string(s.episodes) + " | " + std::to_string(s.finished) + " | " +
           std::to_string(s.collision) + " | " + std::to_string(s.out_of_bounds) + " | " +
           std::to_string(s.timeout) + " | " + std::to_string(s.threshold_reached) + " |\n";
  for (const auto& m : metrics) {
    const std::string unit = m.metric.unit == "-" ? "" : " [" + m.metric.unit + "]";
    out += "\n### " + m.metric.title + unit + " (`" + m.metric.column + "`)\n\n";
    out += "| robot | episodes | median | q25 | q75 |\n|---|---|---|---|---|\n";
    for (std::size_t g = 0; g < samples.size(); ++g)
      out += "| " + samples[g].label + " | " + std::to_string(m.count[g]) + " | " +
             format("%.4g", m.median[g]) + " | " + format("%.4g", m.q25[g]) + " | " +
             format("%.4g", m.q75[g]) + " |\n";
    const auto& kw = m.kruskal_wallis;
    if (kw.defined) {
      out += "\nKruskal-Wallis H(" + std::to_string(kw.df) + ") = " + format("%.2f", kw.h) +
             ", p = " + format_p_value(kw.p_value) + ", epsilon^2 = " + format("%.3f", kw.epsilon_squared) +
             ", N = " + std::to_string(kw.total) + ".\n";
    } else {
      out += "\nKruskal-Wallis undefined: " + kw.message + ".\n";
    }
    if (m.dunn.defined && !m.dunn.pairs.empty()) {
      out += "\n| pair (Dunn) | z | p (Bonferroni) | median difference |\n|---|---|---|---|\n";
      for (const auto& p : m.dunn.pairs)
        out += "| " + samples[p.i].label + " vs " + samples[p.j].label + " | " + format("%.2f", p.z) + " | " +
               format_p_value(p.p_adjusted) + " | " + format("%.4g", p.median_difference) + " |\n";
    }
  }
  return out;
}

}  // namespace salsa
