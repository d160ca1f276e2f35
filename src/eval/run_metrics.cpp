#include "salsa/eval/run_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "salsa/eval/statistics.hpp"
#include "salsa/rl/episode_record.hpp"

namespace salsa {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The numeric column; throws naming the file when it is missing.
std::vector<std::optional<double>> numbers(const CsvTable& t, std::string_view name) {
  if (!t.has_column(name))
    throw std::runtime_error(t.source() + ": no column '" + std::string(name) +
                             "'; is it a file of the expected kind?");
  return t.numeric_column(name);
}

// The value or NaN.
double value_or_nan(const std::optional<double>& v) { return v ? *v : kNaN; }

// Median of the present values; NaN when none.
double median_of_present(const std::vector<std::optional<double>>& column) {
  std::vector<double> v;
  for (const auto& x : column)
    if (x && std::isfinite(*x)) v.push_back(*x);
  return v.empty() ? kNaN : median(v);
}

}  // namespace

void read_training_metrics(const CsvTable& curve, double success_target, RunMetrics& m) {
  const auto episodes = numbers(curve, "episodes");
  const auto steps = numbers(curve, "env_steps");
  const auto wall = numbers(curve, "wall_s");
  const auto ret = numbers(curve, "mean_return");
  const auto success = numbers(curve, "success_rate");
  if (curve.row_count() == 0) throw std::runtime_error(curve.source() + ": has no rows (no update was made)");
  const std::size_t last = curve.row_count() - 1;
  m.train_episodes = value_or_nan(episodes[last]);
  m.env_steps = value_or_nan(steps[last]);
  m.train_wall_s = value_or_nan(wall[last]);
  m.final_train_return = value_or_nan(ret[last]);
  m.final_train_success = value_or_nan(success[last]);
  m.episodes_to_target = kNaN;
  for (std::size_t i = 0; i < curve.row_count(); ++i) {
    if (success[i] && *success[i] >= success_target) {
      m.episodes_to_target = value_or_nan(episodes[i]);
      break;
    }
  }
}

TimeToResult read_time_to_result(const CsvTable& curve, const ResultCriterion& criterion) {
  if (!curve.has_column("eval_success_rate"))
    throw std::runtime_error(curve.source() +
                             ": no column 'eval_success_rate'; train the run with --eval-every K");
  if (!curve.has_column("eval_threshold_reached_rate"))
    throw std::runtime_error(curve.source() +
                             ": no column 'eval_threshold_reached_rate' (a curve of an older salsa); train "
                             "the run again with this one");
  const auto success = curve.numeric_column("eval_success_rate");
  const auto threshold = curve.numeric_column("eval_threshold_reached_rate");
  const auto episodes = numbers(curve, "episodes");
  const auto steps = numbers(curve, "env_steps");
  const auto wall = numbers(curve, "wall_s");
  if (curve.row_count() == 0) throw std::runtime_error(curve.source() + ": has no rows (no update was made)");
  TimeToResult t;
  for (std::size_t i = 0; i < curve.row_count(); ++i) {
    if (!success[i]) continue;
    t.evaluations += 1;
    if (t.reached || !threshold[i] || !criterion.met(*success[i], *threshold[i])) continue;
    t.reached = true;
    t.wall_s = value_or_nan(wall[i]);
    t.env_steps = value_or_nan(steps[i]);
    t.episodes = value_or_nan(episodes[i]);
  }
  return t;
}

void read_evaluation_metrics(const CsvTable& episodes, RunMetrics& m) {
  if (!episodes.has_column("end_state"))
    throw std::runtime_error(episodes.source() + ": no column 'end_state'; is it an episodes.csv?");
  const auto& end = episodes.column("end_state");
  const auto risk = numbers(episodes, "max_norm_risk_0");
  const auto steer = numbers(episodes, "steer_input_0");
  const auto sidestep = numbers(episodes, "sidestep_input_0");
  const auto finish = numbers(episodes, "robot_finish_s");
  const auto ret = numbers(episodes, "return");
  const std::size_t n = episodes.row_count();
  if (n == 0) throw std::runtime_error(episodes.source() + ": has no rows");
  auto rate = [&](const char* state) {
    return static_cast<double>(std::count(end.begin(), end.end(), state)) / static_cast<double>(n);
  };
  m.eval_episodes = static_cast<double>(n);
  m.success_rate = rate("finished");
  m.collision_rate = rate("collision");
  m.out_of_bounds_rate = rate("out_of_bounds");
  m.timeout_rate = rate("timeout");
  std::vector<std::optional<double>> effort(n);
  int cei = 0, reached = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (steer[i] && sidestep[i]) effort[i] = *steer[i] + *sidestep[i];
    if (risk[i]) {
      ++cei;
      reached += reached_threshold(*risk[i]);
    }
  }
  m.threshold_reached_rate = cei > 0 ? static_cast<double>(reached) / cei : kNaN;
  m.max_norm_risk = median_of_present(risk);
  m.cei_effort = median_of_present(effort);
  m.steer_input = median_of_present(steer);
  m.sidestep_input = median_of_present(sidestep);
  m.robot_finish_s = median_of_present(finish);
  double sum = 0;
  int count = 0;
  for (const auto& r : ret)
    if (r) sum += *r, ++count;
  m.eval_return = count > 0 ? sum / count : kNaN;
}

const std::vector<MetricInfo>& run_metric_infos() {
  static const std::vector<MetricInfo> infos = {
      {"train_episodes", true, &RunMetrics::train_episodes},
      {"env_steps", false, &RunMetrics::env_steps},
      {"train_wall_s", false, &RunMetrics::train_wall_s},
      {"final_train_return", true, &RunMetrics::final_train_return},
      {"final_train_success", true, &RunMetrics::final_train_success},
      {"episodes_to_95", false, &RunMetrics::episodes_to_target},
      {"eval_episodes", true, &RunMetrics::eval_episodes},
      {"success_rate", true, &RunMetrics::success_rate},
      {"collision_rate", false, &RunMetrics::collision_rate},
      {"out_of_bounds_rate", false, &RunMetrics::out_of_bounds_rate},
      {"timeout_rate", false, &RunMetrics::timeout_rate},
      {"threshold_reached_rate", false, &RunMetrics::threshold_reached_rate},
      {"max_norm_risk", false, &RunMetrics::max_norm_risk},
      {"cei_effort", false, &RunMetrics::cei_effort},
      {"steer_input", false, &RunMetrics::steer_input},
      {"sidestep_input", false, &RunMetrics::sidestep_input},
      {"robot_finish_s", false, &RunMetrics::robot_finish_s},
      {"eval_return", true, &RunMetrics::eval_return},
  };
  return infos;
}

const MetricInfo& find_run_metric(std::string_view name) {
  std::string valid;
  for (const MetricInfo& info : run_metric_infos()) {
    if (info.name == name) return info;
    valid += (valid.empty() ? "" : ", ") + info.name;
  }
  throw std::invalid_argument("metric '" + std::string(name) + "': unknown; valid: " + valid);
}

Spread spread_of(const std::vector<double>& values) {
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  Spread s;
  s.count = static_cast<int>(v.size());
  if (v.empty()) {
    s.median = s.q25 = s.q75 = kNaN;
    return s;
  }
  s.median = median(v);
  s.q25 = quantile(v, 0.25);
  s.q75 = quantile(v, 0.75);
  return s;
}

std::vector<std::size_t> rank_rows(const std::vector<std::vector<double>>& rows,
                                   const std::vector<bool>& higher_is_better) {
  for (const auto& row : rows)
    if (row.size() != higher_is_better.size())
      throw std::invalid_argument("rank_rows: a row has " + std::to_string(row.size()) + " keys but " +
                                  std::to_string(higher_is_better.size()) + " directions were given");
  std::vector<std::size_t> order(rows.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  // a before b when a's first differing key is better; NaN is worse than any number.
  auto better = [&](std::size_t a, std::size_t b) {
    for (std::size_t k = 0; k < higher_is_better.size(); ++k) {
      const double x = rows[a][k], y = rows[b][k];
      const bool xn = std::isnan(x), yn = std::isnan(y);
      if (xn || yn) {
        if (xn != yn) return yn;
        continue;
      }
      if (x == y) continue;
      return higher_is_better[k] ? x > y : x < y;
    }
    return false;
  };
  std::stable_sort(order.begin(), order.end(), better);
  return order;
}

}  // namespace salsa
