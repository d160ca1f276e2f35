// What the CEI planner tests share: the head-on replan problems (pedestrian 0
// at the origin walking +y at 1.3 m/s, the other at (other_x, other_y) walking
// towards it), and the reader of a golden belief point.
#pragma once

#include <cmath>
#include <vector>

#include <nlohmann/json.hpp>

#include "salsa/agents/cei_belief.hpp"
#include "salsa/agents/cei_planner.hpp"
#include "salsa/world/sidewalk.hpp"

namespace salsa::test {

// A belief point of the golden data: [mu, sigma, weight] per component, then y.
inline BeliefPoint belief_from(const nlohmann::json& v) {
  BeliefPoint b;
  for (int j = 0; j < 3; ++j) {
    b.mu[j] = v[3 * j];
    b.sigma[j] = v[3 * j + 1];
    b.weight[j] = v[3 * j + 2];
  }
  b.y = v[9];
  return b;
}

// A belief of pedestrian 0 about a pedestrian at (other_x, other_y) walking
// towards it at 1.3 m/s.
inline std::vector<BeliefPoint> head_on_belief(const CeiParams& p, double other_x, double other_y) {
  Observation o;
  o.x = other_x;
  o.y = other_y;
  o.v_lon = 1.3;
  o.heading = -M_PI / 2;
  std::vector<BeliefPoint> belief;
  update_belief(p, 2.5, 0.0, 0.0, o, belief);
  return belief;
}

// The replan problem of pedestrian 0 with that belief and `bound`.
inline PlannerProblem head_on_problem(const CeiParams& p, const std::vector<BeliefPoint>& belief,
                                      double bound) {
  PlannerProblem pb;
  pb.params = &p;
  pb.start.v_lon = 1.3;
  pb.start.psi = M_PI / 2;
  pb.belief = &belief;
  pb.bound = bound;
  return pb;
}

// Replans pb from a zero plan with `algorithm` (set in p) into `plan`.
inline ReplanSummary replan_with(CeiParams& p, const PlannerProblem& pb, PlannerAlgorithm algorithm,
                                 ActionPlan& plan) {
  const SidewalkParams world;
  p.planner.algorithm = algorithm;
  const ActionPlan warm = ActionPlan::Zero(p.plan_rows(world.dt_s), 3);
  plan = warm;
  return replan(pb, world.dt_s, warm, plan);
}

}  // namespace salsa::test
