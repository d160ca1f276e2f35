// Every golden case of the CEI pedestrian's deterministic parts
// (tests/data/cei_golden.json) at the tolerances of tests/data/README.md.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "golden.hpp"
#include "head_on.hpp"
#include "salsa/agents/cei_belief.hpp"
#include "salsa/agents/cei_risk.hpp"

using namespace salsa;
using nlohmann::json;

namespace {

PedestrianState state_from(const json& s) {
  PedestrianState p;
  p.x = s.at("position")[0];
  p.y = s.at("position")[1];
  p.v_lon = s.at("velocity")[0];
  p.v_lat = s.at("velocity")[1];
  p.psi = s.at("heading");
  p.omega = s.at("angular_velocity");
  return p;
}

ActionPlan plan_from(const json& rows) {
  ActionPlan plan(rows.size(), 3);
  for (size_t i = 0; i < rows.size(); ++i)
    for (int j = 0; j < 3; ++j) plan(i, j) = rows[i][j];
  return plan;
}

PedestrianLimits limits_from(const json& in) {
  PedestrianLimits l;
  l.max_lon_acc_mps2 = in.at("max_long_acceleration");
  l.max_lat_acc_mps2 = in.at("max_lat_acceleration");
  l.max_angular_acc_radps2 = in.at("max_angular_acceleration");
  return l;
}

void check_rollout(const PlanRollout& r, const json& ex, double rel, double abs, const std::string& name,
                   bool with_velocity) {
  const auto& pos = ex.at("position_plan");
  REQUIRE(r.position.rows() == static_cast<Eigen::Index>(pos.size()));
  for (size_t i = 0; i < pos.size(); ++i) {
    CHECK_GOLDEN(r.position(i, 0), pos[i][0], rel, abs, name << " x row " << i);
    CHECK_GOLDEN(r.position(i, 1), pos[i][1], rel, abs, name << " y row " << i);
    if (!with_velocity) continue;
    for (int j = 0; j < 3; ++j)
      CHECK_GOLDEN(r.velocity(i, j), ex.at("velocity_plan")[i][j], rel, abs,
                   name << " velocity row " << i << " col " << j);
    CHECK_GOLDEN(r.heading(i), ex.at("heading_plan")[i], rel, abs, name << " heading row " << i);
  }
}

}  // namespace

TEST_CASE("collision_probability matches every golden case") {
  for (const auto& c : test::golden_cases("collision_probability")) {
    const auto& in = c.at("inputs");
    const BeliefPoint b = test::belief_from(in.at("belief_point"));
    const double px = in.at("plan_point")[0], py = in.at("plan_point")[1];
    const double r = in.at("comfortable_range");
    const std::string name = c.at("name");
    const double expected = c.at("expected").at("probability");
    CHECK_GOLDEN(collision_probability(b, px, py, r), expected, 1e-10, 1e-13, name);
    double dx = 0, dy = 0;
    CHECK_GOLDEN(collision_probability_grad(b, px, py, r, &dx, &dy), expected, 1e-10, 1e-13,
                 name << " (gradient variant)");
  }
}

TEST_CASE("side_risk matches every golden case") {
  for (const auto& c : test::golden_cases("side_risk")) {
    const auto& in = c.at("inputs");
    CeiParams p;
    p.time_horizon_s = in.at("planning_horizon_s");
    const double w = in.at("sidewalk_width");
    const double px = in.at("plan_point")[0];
    const double t = in.at("d_t_s");
    const double expected = c.at("expected").at("side_risk");
    const std::string name = c.at("name");
    CHECK_GOLDEN(side_risk(p, w, px, t), expected, 1e-10, 1e-14, name);
    double d = 0;
    CHECK_GOLDEN(side_risk_grad(p, w, px, t, &d), expected, 1e-10, 1e-14, name << " (grad)");
  }
}

TEST_CASE("belief_update matches every golden case") {
  for (const auto& c : test::golden_cases("belief_update")) {
    const auto& in = c.at("inputs");
    CeiParams p;
    p.preferred_heading_rad = in.at("preferred_heading");
    p.cultural_bias = in.at("cultural_bias");
    p.time_horizon_s = in.at("time_horizon_s");
    p.planning_frequency_hz = in.at("planning_frequency_hz");
    p.comfortable_range_m = in.at("comfortable_range");
    p.expected_lateral_acc = in.at("expected_lateral_acceleration");
    const PedestrianState ego = state_from(in.at("ego_state"));
    Observation o;
    o.x = in.at("observed_position")[0];
    o.y = in.at("observed_position")[1];
    o.v_lon = in.at("observed_long_velocity");
    o.v_lat = in.at("observed_lat_velocity");
    o.heading = in.at("observed_heading");
    std::vector<BeliefPoint> belief;
    update_belief(p, in.at("track_width"), ego.x, ego.y, o, belief);
    const auto& ex = c.at("expected").at("belief");
    const std::string name = c.at("name");
    REQUIRE(belief.size() == ex.size());
    for (size_t k = 0; k < ex.size(); ++k) {
      const BeliefPoint e = test::belief_from(ex[k]);
      for (int j = 0; j < 3; ++j) {
        CHECK_GOLDEN(belief[k].mu[j], e.mu[j], 1e-12, 1e-14, name << " k " << k << " mu " << j);
        CHECK_GOLDEN(belief[k].sigma[j], e.sigma[j], 1e-12, 1e-14, name << " k " << k << " sd " << j);
        CHECK_GOLDEN(belief[k].weight[j], e.weight[j], 1e-12, 1e-14, name << " k " << k << " w " << j);
      }
      CHECK_GOLDEN(belief[k].y, e.y, 1e-12, 1e-14, name << " k " << k << " y");
      CHECK_GOLDEN((k + 1) / p.planning_frequency_hz, c.at("expected").at("belief_time_stamps_s")[k], 1e-12,
                   1e-14, name << " t_k");
    }
  }
}

TEST_CASE("plan_rollout matches every golden case") {
  for (const auto& c : test::golden_cases("plan_rollout")) {
    const auto& in = c.at("inputs");
    PlanRollout r;
    const double dt = in.at("dt_ms").get<double>() / 1000.0;
    roll_out_plan(state_from(in.at("ego_state")), plan_from(in.at("action_plan")), limits_from(in), dt, r);
    check_rollout(r, c.at("expected"), 1e-10, 1e-12, c.at("name"), true);
  }
}

TEST_CASE("risk_evaluation matches every golden case, arg max exactly") {
  for (const auto& c : test::golden_cases("risk_evaluation")) {
    const auto& in = c.at("inputs");
    const auto& ex = c.at("expected");
    CeiParams p;
    p.comfortable_range_m = in.at("comfortable_range");
    p.time_horizon_s = in.at("time_horizon_s");
    const double dt = in.at("dt_ms").get<double>() / 1000.0;
    REQUIRE(p.steps_per_plan_point(dt) == in.at("planning_simulation_ratio").get<int>());
    std::vector<BeliefPoint> belief;
    for (const auto& b : in.at("belief")) belief.push_back(test::belief_from(b));
    PlanRollout r;
    const auto& pos = in.at("position_plan");
    r.position.resize(pos.size(), 2);
    for (size_t i = 0; i < pos.size(); ++i) r.position.row(i) << pos[i][0], pos[i][1];
    const double w = in.at("track_width");
    const RiskEvaluation e = evaluate_risk(p, w, dt, belief, r);
    const std::string name = c.at("name");
    CHECK_GOLDEN(e.risk, ex.at("max_risk"), 1e-9, 1e-12, name << " max risk");
    CHECK(e.argmax == ex.at("argmax_index").get<int>());
    CHECK_GOLDEN(e.collision_part, ex.at("collision_risk_at_argmax"), 1e-9, 1e-12, name);
    CHECK_GOLDEN(e.side_part, ex.at("side_risk_at_argmax"), 1e-9, 1e-12, name);
    for (size_t k = 0; k < belief.size(); ++k) {
      const int row = 5 * (k + 1) - 1;
      CHECK_GOLDEN(
          collision_probability(belief[k], r.position(row, 0), r.position(row, 1), p.comfortable_range_m),
          ex.at("collision_risks")[k], 1e-9, 1e-12, name << " collision k " << k);
    }
    for (size_t i = 0; i < pos.size(); ++i)
      CHECK_GOLDEN(side_risk(p, w, r.position(i, 0), (i + 1) * dt), ex.at("side_risks_all_plan_points")[i],
                   1e-9, 1e-12, name << " side row " << i);
  }
}

TEST_CASE("perception_filter matches every golden sequence (noise off)") {
  for (const auto& c : test::golden_cases("perception_filter")) {
    const auto& in = c.at("inputs");
    REQUIRE(in.at("noise").get<std::string>().find("disabled") == 0);
    CeiParams p;
    p.perception_gain = in.at("perception_update_rate");
    p.perception_noise = false;
    const auto& init = in.at("initial_observed");
    Observation o;
    o.v_lon = init.at("observed_long_velocity");
    o.v_lat = init.at("observed_lat_velocity");
    o.heading = init.at("observed_heading");
    const PedestrianState ego = state_from(in.at("ego_state"));
    const std::string name = c.at("name");
    if (name.find("initial") != std::string::npos || name.find("ped1_observing") != std::string::npos) {
      // These sequences start from the agent-construction observation (MODEL 3.1).
      const Observation from_ego = initial_observation(ego.v_lon, ego.v_lat, ego.psi);
      CHECK(from_ego.v_lon == o.v_lon);
      CHECK(from_ego.v_lat == o.v_lat);
      CHECK(from_ego.heading == o.heading);
    }
    std::mt19937_64 rng(1);
    const auto& truth = in.at("true_other_state_per_step");
    const auto& ex = c.at("expected").at("after_each_step");
    const double dt = in.at("dt_ms").get<double>() / 1000.0;
    for (size_t i = 0; i < truth.size(); ++i) {
      Body other;
      other.x = truth[i].at("position")[0];
      other.y = truth[i].at("position")[1];
      other.v_lon = truth[i].at("velocity")[0];
      other.v_lat = truth[i].at("velocity")[1];
      other.heading = truth[i].at("heading");
      update_perception(p, dt, other, o, rng);
      CHECK_GOLDEN(o.x, ex[i].at("observed_position")[0], 1e-12, 1e-14, name << " step " << i);
      CHECK_GOLDEN(o.y, ex[i].at("observed_position")[1], 1e-12, 1e-14, name << " step " << i);
      CHECK_GOLDEN(o.v_lon, ex[i].at("observed_long_velocity"), 1e-12, 1e-14, name << " step " << i);
      CHECK_GOLDEN(o.v_lat, ex[i].at("observed_lat_velocity"), 1e-12, 1e-14, name << " step " << i);
      CHECK_GOLDEN(o.heading, ex[i].at("observed_heading"), 1e-12, 1e-14, name << " step " << i);
    }
  }
}

TEST_CASE("fallback_plan matches every golden case") {
  for (const auto& c : test::golden_cases("fallback_plan")) {
    const auto& in = c.at("inputs");
    const auto& ex = c.at("expected");
    REQUIRE(ex.at("optimization_failed").get<bool>());
    CeiParams p;
    p.limits = limits_from(in);
    const double dt = in.at("dt_ms").get<double>() / 1000.0;
    const PedestrianState s = state_from(in.at("ego_state"));
    ActionPlan plan = ActionPlan::Constant(p.plan_rows(dt), 3, 0.7);
    braking_plan(p, s, plan);
    const std::string name = c.at("name");
    const auto& first = ex.at("action_plan_first_rows");
    for (size_t i = 0; i < first.size(); ++i)
      for (int j = 0; j < 3; ++j)
        CHECK_GOLDEN(plan(i, j), first[i][j], 1e-12, 1e-12, name << " row " << i << " col " << j);
    CHECK(ex.at("action_plan_rows_from_10_all_zero").get<bool>() ==
          plan.bottomRows(plan.rows() - 10).isZero(0.0));
    PlanRollout r;
    roll_out_plan(s, plan, p.limits, dt, r);
    check_rollout(r, ex, 1e-12, 1e-12, name, false);
  }
}

TEST_CASE("plan_shift matches the golden case exactly") {
  for (const auto& c : test::golden_cases("plan_shift")) {
    ActionPlan plan = plan_from(c.at("inputs").at("action_plan"));
    shift_plan(plan);
    const ActionPlan expected = plan_from(c.at("expected").at("action_plan"));
    CHECK(plan == expected);
  }
}
