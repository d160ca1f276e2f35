#include "salsa/eval/result_files.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <stdexcept>

#include "salsa/core/atomic_file.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/rl/reward_terms.hpp"

namespace salsa {

namespace {

CsvField number_or_empty(double v) { return std::isfinite(v) ? CsvField(v) : CsvField(std::nullopt); }

// Trace values as short text: rounded to 1e-5 (traces are for plots).
CsvField rounded(float v) {
  if (!std::isfinite(v)) return CsvField(std::nullopt);
  return CsvField(std::round(static_cast<double>(v) * 1e5) / 1e5);
}

// The three metrics beside the paper's of one agent (empty when it is no CEI agent or one does not apply).
void append_extra_cei(std::vector<CsvField>& row, const std::optional<CeiMetrics>& m) {
  if (!m) {
    row.insert(row.end(), 3, CsvField(std::nullopt));
    return;
  }
  row.push_back(number_or_empty(m->max_norm_risk_after_1s));
  row.push_back(number_or_empty(m->mean_norm_risk_until_pass()));
  row.emplace_back(m->max_norm_risk_recorded);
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

// The number under `key` of a JSON object; throws std::invalid_argument if it is missing or not a number.
double json_number(const nlohmann::json& j, const std::string& key) {
  if (!j.contains(key) || !j[key].is_number())
    throw std::invalid_argument("reward weights: '" + key + "' must be a number" +
                                (j.contains(key) ? ", got " + j[key].dump() : " and is missing"));
  return j[key].get<double>();
}

const char* algorithm_name(PlannerAlgorithm a) {
  switch (a) {
    case PlannerAlgorithm::slsqp: return "slsqp";
    case PlannerAlgorithm::mma: return "mma";
    case PlannerAlgorithm::ccsaq: return "ccsaq";
    case PlannerAlgorithm::sqp: return "sqp";
    case PlannerAlgorithm::ipopt: return "ipopt";
  }
  return "unknown";
}

// The replan options; IPOPT's only when it is the backend (other configs keep their bytes).
nlohmann::json planner_json(const PlannerOptions& p) {
  nlohmann::json j = {{"algorithm", algorithm_name(p.algorithm)},
                      {"constraint_tolerance", p.constraint_tolerance},
                      {"ftol_rel", p.ftol_rel},
                      {"xtol_rel", p.xtol_rel},
                      {"max_evaluations", p.max_evaluations},
                      {"max_time_ms", p.max_time_ms}};
  if (p.algorithm == PlannerAlgorithm::ipopt)
    j["ipopt"] = {{"max_iterations", p.ipopt.max_iterations},
                  {"mu_strategy", p.ipopt.mu_strategy == IpoptMuStrategy::adaptive ? "adaptive" : "monotone"},
                  {"mumps_mem_percent", p.ipopt.mumps_mem_percent},
                  {"mumps_pivot_order", p.ipopt.mumps_pivot_order},
                  {"mumps_scaling", p.ipopt.mumps_scaling},
                  {"restarts", p.ipopt.restarts}};
  return j;
}

}  // namespace

const std::vector<std::string>& episode_columns() {
  static const std::vector<std::string> columns = [] {
    // clang-format off
    std::vector<std::string> c = {
        "episode", "seed", "robot", "scenario", "end_state", "failed_agent", "duration_s",
        "threshold_0", "max_norm_risk_0", "steer_input_0", "sidestep_input_0", "replans_0",
        "solver_failures_0", "threshold_1", "max_norm_risk_1", "steer_input_1", "sidestep_input_1",
        "replans_1", "solver_failures_1", "switches_0", "switches_1", "min_distance",
        "lateral_distance_at_pass", "lateral_difference_at_pass", "robot_finish_s", "wall_s",
        "return"};
    // clang-format on
    const std::vector<std::string> terms = reward_columns();
    c.insert(c.end(), terms.begin(), terms.end());
    for (const char* agent : {"_0", "_1"})  // beside the paper's metric (docs/statistics.md), at the end
      for (const char* name :
           {"max_norm_risk_after_1s", "mean_norm_risk_until_pass", "max_norm_risk_recorded"})
        c.push_back(name + std::string(agent));
    return c;
  }();
  return columns;
}

std::vector<std::string> reward_columns() {
  std::vector<std::string> columns;
  for (const RewardTerm& t : reward_terms()) columns.push_back("reward_" + std::string(t.name));
  return columns;
}

void append_reward_fields(std::vector<CsvField>& row, const RewardTotals& totals) {
  for (const RewardTerm& t : reward_terms()) row.emplace_back(totals.*t.total);
}

EpisodesCsvWriter::EpisodesCsvWriter(const std::filesystem::path& path, const ResultFileOptions& options)
    : out_(path, episode_columns()), options_(options) {}

void EpisodesCsvWriter::write(const EpisodeRecord& r) {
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
  row.push_back(options_.wall_time ? CsvField(r.wall_s) : CsvField(std::nullopt));
  if (r.rewards) {
    row.emplace_back(r.rewards->total());
    append_reward_fields(row, *r.rewards);
  } else {
    row.insert(row.end(), 1 + kRewardTermCount, CsvField(std::nullopt));  // return, reward_*
  }
  append_extra_cei(row, r.cei[0]);
  append_extra_cei(row, r.cei[1]);
  out_.write_row(row);
}

TracesCsvWriter::TracesCsvWriter(const std::filesystem::path& path)
    : out_(path, {"scenario", "robot", "episode", "step", "t", "agent", "x", "y", "heading", "v_lon", "v_lat",
                  "u0", "u1", "u2", "risk_before", "risk_after", "replanned", "plan_mean_x"}) {}

void TracesCsvWriter::write(const EpisodeRecord& record, const std::vector<TraceRow>& trace) {
  for (const TraceRow& r : trace) {
    out_.write_row({record.scenario, record.robot, r.episode, r.step, rounded(r.t_s), r.agent, rounded(r.x),
                    rounded(r.y), rounded(r.heading), rounded(r.v_lon), rounded(r.v_lat), rounded(r.u0),
                    rounded(r.u1), rounded(r.u2), rounded(r.risk_before), rounded(r.risk_after),
                    r.replanned >= 0 ? CsvField(r.replanned) : CsvField(std::nullopt),
                    rounded(r.plan_mean_x)});
  }
}

void write_episodes_csv(const std::filesystem::path& path, const std::vector<EpisodeRecord>& records,
                        const ResultFileOptions& options) {
  EpisodesCsvWriter out(path, options);
  for (const EpisodeRecord& r : records) out.write(r);
  out.commit();
}

void write_traces_csv(const std::filesystem::path& path, const std::vector<EpisodeRecord>& records,
                      const std::vector<std::vector<TraceRow>>& traces) {
  if (records.size() != traces.size())
    throw std::invalid_argument("write_traces_csv: " + std::to_string(traces.size()) + " traces for " +
                                std::to_string(records.size()) + " episodes");
  TracesCsvWriter out(path);
  for (std::size_t k = 0; k < records.size(); ++k) out.write(records[k], traces[k]);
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
          {"planner", planner_json(p.planner)}};
}

nlohmann::json to_json(const RewardWeights& w) {
  nlohmann::json j = nlohmann::json::object();
  for (const RewardTerm& t : reward_terms()) j[std::string(t.weight_name)] = w.*t.weight;
  j["risk_averse"] = w.risk_averse;
  j["target_speed_mps"] = w.target_speed_mps;
  return j;
}

RewardWeights reward_weights_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("reward weights: expected a JSON object, got " + j.dump());
  std::string valid;  // the keys to_json writes
  for (const RewardTerm& t : reward_terms()) valid += std::string(t.weight_name) + ", ";
  valid += "risk_averse, target_speed_mps";
  for (const auto& item : j.items()) {
    const std::string& key = item.key();  // not a structured binding: clang 14 cannot capture one
    if (key != "risk_averse" && key != "target_speed_mps" &&
        std::none_of(reward_terms().begin(), reward_terms().end(),
                     [&key](const RewardTerm& t) { return t.weight_name == key; }))
      throw std::invalid_argument("reward weights: unknown key '" + key + "'; valid: " + valid);
  }
  RewardWeights w;
  for (const RewardTerm& t : reward_terms()) w.*t.weight = json_number(j, std::string(t.weight_name));
  w.target_speed_mps = json_number(j, "target_speed_mps");
  if (!j.contains("risk_averse") || !j["risk_averse"].is_boolean())
    throw std::invalid_argument("reward weights: 'risk_averse' must be true or false");
  w.risk_averse = j["risk_averse"].get<bool>();
  return w;
}

void write_json(const std::filesystem::path& path, const nlohmann::json& value) {
  write_file_atomically(path, [&](std::ostream& out) { out << value.dump(2) << "\n"; });
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace salsa
