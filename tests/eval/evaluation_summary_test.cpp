// The evaluation summary (MODEL 7): end-state counts, the CEI threshold count,
// and the median and IQR of each metric over the episodes where it applies.
// The quantile definition itself is tested in statistics_test.cpp.
#include "salsa/eval/evaluation_summary.hpp"

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace salsa;

namespace {

// An episode with agent 0 a CEI pedestrian of the given metrics.
EpisodeRecord cei_episode(EndState end, double max_norm_risk, double steer, int replans) {
  EpisodeRecord r;
  r.end_state = end;
  CeiMetrics m;
  m.max_norm_risk = max_norm_risk;
  m.steer_input = steer;
  m.replans = replans;
  r.cei[0] = m;
  return r;
}

// Five episodes: 3 finished, 1 collision, 1 timeout; the timeout has no CEI agent 0.
std::vector<EpisodeRecord> five_episodes() {
  std::vector<EpisodeRecord> v = {
      cei_episode(EndState::finished, 0.5, 0.10, 0),
      cei_episode(EndState::finished, 1.0, 0.40, 3),
      cei_episode(EndState::collision, 1.2, 0.30, 5),
      cei_episode(EndState::finished, 0.8, 0.20, 2),
      EpisodeRecord{},
  };
  v[4].end_state = EndState::timeout;
  v[4].cei[1] = CeiMetrics{};  // a CEI agent 1 is not agent 0: it counts nowhere here
  const double min_distance[5] = {1.0, 2.0, 0.2, kNotApplicable, 4.0};
  const double finish[5] = {11.0, 12.5, kNotApplicable, 12.0, kNotApplicable};
  for (int i = 0; i < 5; ++i) {
    v[i].min_distance_m = min_distance[i];
    v[i].robot_finish_s = finish[i];
    v[i].duration_s = 10.0 + i;
    v[i].wall_s = 0.5;
  }
  return v;
}

const MetricSummary& metric(const EvaluationSummary& s, const std::string& name) {
  for (const MetricSummary& m : s.metrics)
    if (m.name == name) return m;
  FAIL("no metric " << name);
  return s.metrics.front();
}

}  // namespace

TEST_CASE("summarise_evaluation: end states, CEI episodes and threshold_reached (>= 1)") {
  const EvaluationSummary s = summarise_evaluation(five_episodes());
  CHECK(s.episodes == 5);
  CHECK(s.finished == 3);
  CHECK(s.collision == 1);
  CHECK(s.out_of_bounds == 0);
  CHECK(s.timeout == 1);
  CHECK(s.cei_episodes == 4);
  CHECK(s.threshold_reached == 2);  // 1.0 counts (it reached theta), 1.2 too; 0.5, 0.8 not
}

TEST_CASE("summarise_evaluation: the metrics of MODEL 7, in episodes.csv's order") {
  const EvaluationSummary s = summarise_evaluation(five_episodes());
  std::vector<std::string> names;
  for (const MetricSummary& m : s.metrics) names.push_back(m.name);
  CHECK(names == std::vector<std::string>{
                     "max_norm_risk_0", "steer_input_0", "sidestep_input_0", "replans_0", "solver_failures_0",
                     "switches_0", "min_distance", "lateral_distance_at_pass", "lateral_difference_at_pass",
                     "robot_finish_s", "duration_s", "return", "wall_s", "max_norm_risk_after_1s_0",
                     "mean_norm_risk_until_pass_0", "max_norm_risk_recorded_0"});
}

TEST_CASE("summarise_evaluation: the metrics beside the paper's, from each episode's CEI metrics") {
  // Three CEI episodes; the mean until the pass is sum / steps (0.9 / 3 = 0.3, 2.0 / 4 = 0.5, 0.4 / 1),
  // the episode shorter than 1 s has no max after 1 s (left out: 2 episodes, median of 0.6 and 0.7).
  std::vector<EpisodeRecord> v;
  const double after_1s[] = {0.6, 0.7, kNotApplicable};
  const double sums[] = {0.9, 2.0, 0.4};
  const int steps[] = {3, 4, 1};
  const double recorded[] = {0.95, 1.1, 0.5};
  for (int k = 0; k < 3; ++k) {
    EpisodeRecord r = cei_episode(EndState::finished, 1.0, 0.0, 0);
    r.cei[0]->max_norm_risk_after_1s = after_1s[k];
    r.cei[0]->norm_risk_sum_until_pass = sums[k];
    r.cei[0]->steps_until_pass = steps[k];
    r.cei[0]->max_norm_risk_recorded = recorded[k];
    v.push_back(r);
  }
  const EvaluationSummary s = summarise_evaluation(v);
  const auto get = [&](const std::string& name) {
    for (const MetricSummary& m : s.metrics)
      if (m.name == name) return m;
    FAIL("no metric " << name);
    return MetricSummary{};
  };
  CHECK(get("max_norm_risk_after_1s_0").count == 2);
  CHECK(get("max_norm_risk_after_1s_0").median == doctest::Approx(0.65));
  CHECK(get("mean_norm_risk_until_pass_0").count == 3);
  CHECK(get("mean_norm_risk_until_pass_0").median == doctest::Approx(0.4));  // of 0.3, 0.5, 0.4
  CHECK(get("max_norm_risk_recorded_0").median == doctest::Approx(0.95));
}

TEST_CASE("summarise_evaluation: median and quartiles over the episodes where a metric applies") {
  const EvaluationSummary s = summarise_evaluation(five_episodes());
  // max_norm_risk_0 over the 4 CEI episodes, sorted 0.5, 0.8, 1.0, 1.2: median
  // (0.8 + 1.0)/2 = 0.9; q25 at h = 0.75: 0.5 + 0.75 * 0.3 = 0.725; q75 at h = 2.25:
  // 1.0 + 0.25 * 0.2 = 1.05.
  const MetricSummary& risk = metric(s, "max_norm_risk_0");
  CHECK(risk.count == 4);
  CHECK(risk.median == doctest::Approx(0.9).epsilon(1e-15));
  CHECK(risk.q25 == doctest::Approx(0.725).epsilon(1e-15));
  CHECK(risk.q75 == doctest::Approx(1.05).epsilon(1e-15));
  // Integer metrics as doubles: replans 0, 2, 3, 5 -> median 2.5, q25 1.5, q75 3.5.
  const MetricSummary& replans = metric(s, "replans_0");
  CHECK(replans.count == 4);
  CHECK(replans.median == 2.5);
  CHECK(replans.q25 == 1.5);
  CHECK(replans.q75 == 3.5);
  // NaN (not applicable) values are left out: min_distance 0.2, 1, 2, 4 (one n/a).
  const MetricSummary& dist = metric(s, "min_distance");
  CHECK(dist.count == 4);
  CHECK(dist.median == 1.5);
  CHECK(dist.q25 == doctest::Approx(0.8).epsilon(1e-15));  // 0.2 + 0.75 * 0.8
  CHECK(dist.q75 == 2.5);                                  // 2 + 0.25 * 2
  // robot_finish_s of the three finished-robot episodes 11, 12, 12.5.
  const MetricSummary& finish = metric(s, "robot_finish_s");
  CHECK(finish.count == 3);
  CHECK(finish.median == 12.0);
  CHECK(finish.q25 == 11.5);
  CHECK(finish.q75 == 12.25);
  // duration applies to every episode: 10, 11, 12, 13, 14.
  CHECK(metric(s, "duration_s").count == 5);
  CHECK(metric(s, "duration_s").median == 12.0);
}

TEST_CASE("summarise_evaluation: a metric that applies nowhere has count 0") {
  const EvaluationSummary s = summarise_evaluation(five_episodes());
  const MetricSummary& lateral = metric(s, "lateral_distance_at_pass");
  CHECK(lateral.count == 0);
  CHECK(lateral.median == 0.0);
  CHECK(metric(s, "return").count == 0);  // no reward totals: not a robot-training episode
  std::vector<EpisodeRecord> with_rewards = five_episodes();
  with_rewards[0].rewards.emplace();
  CHECK(metric(summarise_evaluation(with_rewards), "return").count == 1);
}

TEST_CASE("EvaluationSummary::brief_report: counts, the finished share and the threshold count") {
  CHECK(summarise_evaluation(five_episodes()).brief_report() ==
        "5 episodes: 3 finished (60.0 %), 1 collision, 0 out_of_bounds, 1 timeout; "
        "CEI threshold reached in 2 of 4");
  // No episode: no division by zero.
  CHECK(summarise_evaluation({}).brief_report() ==
        "0 episodes: 0 finished (0.0 %), 0 collision, 0 out_of_bounds, 0 timeout; "
        "CEI threshold reached in 0 of 0");
}

TEST_CASE("EvaluationSummary::markdown: one row per metric, empty cells where none applies") {
  const std::string md = summarise_evaluation(five_episodes()).markdown();
  CHECK(md.find("| metric | episodes | median | q25 | q75 |\n|---|---|---|---|---|\n") == 0);
  CHECK(md.find("| max_norm_risk_0 | 4 | 0.9 | 0.725 | 1.05 |\n") != std::string::npos);
  CHECK(md.find("| robot_finish_s | 3 | 12 | 11.5 | 12.25 |\n") != std::string::npos);
  CHECK(md.find("| lateral_distance_at_pass | 0 | | | |\n") != std::string::npos);
  int rows = 0;
  for (char ch : md) rows += ch == '\n';
  CHECK(rows == 2 + 16);  // 13 MODEL 7 metrics, then the 3 beside the paper's
}
