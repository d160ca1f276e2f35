#include "salsa/eval/result_files.hpp"

#include <cmath>
#include <ostream>
#include <stdexcept>

#include "salsa/core/atomic_file.hpp"
#include "salsa/eval/csv.hpp"

namespace salsa {

namespace {

CsvField number_or_empty(double v) {
  return std::isfinite(v) ? CsvField(v) : CsvField(std::nullopt);
}

// Trace values as short text: rounded to 1e-5 (traces are for plots).
CsvField rounded(float v) {
  if (!std::isfinite(v)) return CsvField(std::nullopt);
  return CsvField(std::round(static_cast<double>(v) * 1e5) / 1e5);
}

void append_cei(std::vector<CsvField>& row, const std::optional<CeiMetrics>& m) {
  if (!m) {
    row.insert(row.end(), 6, CsvField(std::nullopt));
    return;
  }
  row.emplace_back(m->threshold);
  row.emplace_back(m->max_norm_risk);
  row.emplace_back(m->steer_input);
  row.emplace_back(m->sidestep_input);
  row.emplace_back(m->replans);
  row.emplace_back(m->solver_failures);
}

const char* algorithm_name(PlannerAlgorithm a) {
  switch (a) {
    case PlannerAlgorithm::slsqp: return "slsqp";
    case PlannerAlgorithm::mma: return "mma";
    case PlannerAlgorithm::ccsaq: return "ccsaq";
    case PlannerAlgorithm::sqp: return "sqp";
  }
  return "unknown";
}

}  // namespace

const std::vector<std::string>& episode_columns() {
  // clang-format off
  static const std::vector<std::string> columns = {
      "episode", "seed", "robot", "scenario", "end_state", "failed_agent", "duration_s",
      "threshold_0", "max_norm_risk_0", "steer_input_0", "sidestep_input_0", "replans_0",
      "solver_failures_0", "threshold_1", "max_norm_risk_1", "steer_input_1", "sidestep_input_1",
      "replans_1", "solver_failures_1", "switches_0", "switches_1", "min_distance",
      "lateral_distance_at_pass", "lateral_difference_at_pass", "robot_finish_s", "wall_s",
      "return", "reward_progress", "reward_speed", "reward_heading", "reward_input",
      "reward_input_change", "reward_collision", "reward_out_of_bounds", "reward_finish",
      "reward_timeout", "reward_perceived_risk"};
  // clang-format on
  return columns;
}

void write_episodes_csv(const std::filesystem::path& path,
                        const std::vector<EpisodeRecord>& records,
                        const ResultFileOptions& options) {
  CsvWriter out(path, episode_columns());
  for (const EpisodeRecord& r : records) {
    std::vector<CsvField> row;
    row.reserve(episode_columns().size());
    row.emplace_back(r.episode);
    row.emplace_back(std::to_string(r.seed));
    row.emplace_back(r.robot);
    row.emplace_back(r.scenario);
    row.emplace_back(std::string(to_string(r.end_state)));
    row.push_back(r.failed_agent >= 0 ? CsvField(r.failed_agent) : CsvField(std::nullopt));
    row.emplace_back(r.duration_s);
    append_cei(row, r.cei[0]);
    append_cei(row, r.cei[1]);
    row.push_back(r.cei[0] ? CsvField(r.cei[0]->switches) : CsvField(std::nullopt));
    row.push_back(r.cei[1] ? CsvField(r.cei[1]->switches) : CsvField(std::nullopt));
    row.push_back(number_or_empty(r.min_distance_m));
    row.push_back(number_or_empty(r.lateral_distance_at_pass_m));
    row.push_back(number_or_empty(r.lateral_difference_at_pass_m));
    row.push_back(number_or_empty(r.robot_finish_s));
    row.push_back(options.wall_time ? CsvField(r.wall_s) : CsvField(std::nullopt));
    if (r.rewards) {
      const RewardTotals& t = *r.rewards;
      for (double v : {t.total(), t.progress, t.speed, t.heading, t.input, t.input_change,
                       t.collision, t.out_of_bounds, t.finish, t.timeout, t.perceived_risk})
        row.emplace_back(v);
    } else {
      row.insert(row.end(), 11, CsvField(std::nullopt));
    }
    out.write_row(row);
  }
  out.commit();
}

void write_traces_csv(const std::filesystem::path& path, const std::vector<EpisodeRecord>& records,
                      const std::vector<std::vector<TraceRow>>& traces) {
  if (records.size() != traces.size())
    throw std::invalid_argument("write_traces_csv: " + std::to_string(traces.size()) +
                                " traces for " + std::to_string(records.size()) + " episodes");
  CsvWriter out(
      path, {"scenario", "robot", "episode", "step", "t", "agent", "x", "y", "heading", "v_lon",
             "v_lat", "u0", "u1", "u2", "risk_before", "risk_after", "replanned", "plan_mean_x"});
  for (size_t k = 0; k < records.size(); ++k) {
    for (const TraceRow& r : traces[k]) {
      out.write_row({records[k].scenario, records[k].robot, r.episode, r.step, rounded(r.t_s),
                     r.agent, rounded(r.x), rounded(r.y), rounded(r.heading), rounded(r.v_lon),
                     rounded(r.v_lat), rounded(r.u0), rounded(r.u1), rounded(r.u2),
                     rounded(r.risk_before), rounded(r.risk_after),
                     r.replanned >= 0 ? CsvField(r.replanned) : CsvField(std::nullopt),
                     rounded(r.plan_mean_x)});
    }
  }
  out.commit();
}

nlohmann::json to_json(const SidewalkParams& p) {
  return {{"width_m", p.width_m},
          {"length_m", p.length_m},
          {"dt_s", p.dt_s},
          {"max_time_s", p.max_time_s},
          {"collision_distance_m", p.collision_distance_m}};
}

nlohmann::json to_json(const CeiParams& p) {
  return {{"risk_threshold", p.risk_threshold},
          {"time_horizon_s", p.time_horizon_s},
          {"planning_frequency_hz", p.planning_frequency_hz},
          {"preferred_speed_mps", p.preferred_speed_mps},
          {"comfortable_range_m", p.comfortable_range_m},
          {"expected_lateral_acc", p.expected_lateral_acc},
          {"cultural_bias", p.cultural_bias},
          {"ego_effect_weight", p.ego_effect_weight},
          {"heading_weight", p.heading_weight},
          {"side_risk_steepness", p.side_risk_steepness},
          {"side_risk_margin_m", p.side_risk_margin_m},
          {"perception_gain", p.perception_gain},
          {"perception_noise_scale", p.perception_noise_scale},
          {"perception_noise", p.perception_noise},
          {"initial_replan_bound", p.initial_replan_bound},
          {"replan_bound_factor", p.replan_bound_factor},
          {"failed_replan_bound_factor", p.failed_replan_bound_factor},
          {"braking_rows", p.braking_rows},
          {"braking_gain", p.braking_gain},
          {"strategy_threshold_m", p.strategy_threshold_m},
          {"limits",
           {{"max_lon_acc_mps2", p.limits.max_lon_acc_mps2},
            {"max_lat_acc_mps2", p.limits.max_lat_acc_mps2},
            {"max_angular_acc_radps2", p.limits.max_angular_acc_radps2}}},
          {"planner",
           {{"algorithm", algorithm_name(p.planner.algorithm)},
            {"constraint_tolerance", p.planner.constraint_tolerance},
            {"ftol_rel", p.planner.ftol_rel},
            {"xtol_rel", p.planner.xtol_rel},
            {"max_evaluations", p.planner.max_evaluations},
            {"max_time_ms", p.planner.max_time_ms}}}};
}

void write_json(const std::filesystem::path& path, const nlohmann::json& value) {
  write_file_atomically(path, [&](std::ostream& out) { out << value.dump(2) << "\n"; });
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace salsa
