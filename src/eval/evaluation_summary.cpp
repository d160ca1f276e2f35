#include "salsa/eval/evaluation_summary.hpp"

#include <cmath>
#include <cstdio>

#include "salsa/eval/statistics.hpp"

namespace salsa {

namespace {

using Getter = std::function<double(const EpisodeRecord&)>;

// The metrics of MODEL 7 with how to read each from a record (NaN: n/a).
const std::vector<std::pair<std::string, Getter>>& metric_getters() {
  auto cei = [](auto f) {
    return [f](const EpisodeRecord& r) { return r.cei[0] ? f(*r.cei[0]) : kNotApplicable; };
  };
  static const std::vector<std::pair<std::string, Getter>> g = {
      {"max_norm_risk_0", cei([](const CeiMetrics& m) { return m.max_norm_risk; })},
      {"steer_input_0", cei([](const CeiMetrics& m) { return m.steer_input; })},
      {"sidestep_input_0", cei([](const CeiMetrics& m) { return m.sidestep_input; })},
      {"replans_0", cei([](const CeiMetrics& m) { return double(m.replans); })},
      {"solver_failures_0", cei([](const CeiMetrics& m) { return double(m.solver_failures); })},
      {"switches_0", cei([](const CeiMetrics& m) { return double(m.switches); })},
      {"min_distance", [](const EpisodeRecord& r) { return r.min_distance_m; }},
      {"lateral_distance_at_pass", [](const EpisodeRecord& r) { return r.lateral_distance_at_pass_m; }},
      {"lateral_difference_at_pass", [](const EpisodeRecord& r) { return r.lateral_difference_at_pass_m; }},
      {"robot_finish_s", [](const EpisodeRecord& r) { return r.robot_finish_s; }},
      {"duration_s", [](const EpisodeRecord& r) { return r.duration_s; }},
      {"return", [](const EpisodeRecord& r) { return r.rewards ? r.rewards->total() : kNotApplicable; }},
      {"wall_s", [](const EpisodeRecord& r) { return r.wall_s; }},
      {"max_norm_risk_after_1s_0", cei([](const CeiMetrics& m) { return m.max_norm_risk_after_1s; })},
      {"mean_norm_risk_until_pass_0", cei([](const CeiMetrics& m) { return m.mean_norm_risk_until_pass(); })},
      {"max_norm_risk_recorded_0", cei([](const CeiMetrics& m) { return m.max_norm_risk_recorded; })},
  };
  return g;
}

}  // namespace

EvaluationSummary summarise_evaluation(const std::vector<EpisodeRecord>& records) {
  EvaluationSummary s;
  s.episodes = static_cast<int>(records.size());
  for (const auto& r : records) {
    s.finished += r.end_state == EndState::finished;
    s.collision += r.end_state == EndState::collision;
    s.out_of_bounds += r.end_state == EndState::out_of_bounds;
    s.timeout += r.end_state == EndState::timeout;
    if (r.cei[0]) {
      ++s.cei_episodes;
      s.threshold_reached += reached_threshold(r.cei[0]->max_norm_risk);
    }
  }
  for (const auto& [name, get] : metric_getters()) {
    std::vector<double> v;
    for (const auto& r : records) {
      const double x = get(r);
      if (std::isfinite(x)) v.push_back(x);
    }
    MetricSummary m;
    m.name = name;
    m.count = static_cast<int>(v.size());
    if (!v.empty()) {
      m.median = median(v);
      m.q25 = quantile(v, 0.25);
      m.q75 = quantile(v, 0.75);
    }
    s.metrics.push_back(m);
  }
  return s;
}

std::string EvaluationSummary::brief_report() const {
  char buf[320];
  const double n = episodes > 0 ? episodes : 1;
  std::snprintf(buf, sizeof buf,
                "%d episodes: %d finished (%.1f %%), %d collision, %d out_of_bounds, %d timeout; "
                "CEI threshold reached in %d of %d",
                episodes, finished, 100.0 * finished / n, collision, out_of_bounds, timeout,
                threshold_reached, cei_episodes);
  return buf;
}

std::string EvaluationSummary::markdown() const {
  std::string out = "| metric | episodes | median | q25 | q75 |\n|---|---|---|---|---|\n";
  char buf[200];
  for (const auto& m : metrics) {
    if (m.count == 0) {
      std::snprintf(buf, sizeof buf, "| %s | 0 | | | |\n", m.name.c_str());
    } else {
      std::snprintf(buf, sizeof buf, "| %s | %d | %.4g | %.4g | %.4g |\n", m.name.c_str(), m.count, m.median,
                    m.q25, m.q75);
    }
    out += buf;
  }
  return out;
}

}  // namespace salsa
