#include "salsa/agents/cei_risk.hpp"

#include <cmath>

namespace salsa {

double side_risk(const CeiParams& params, double width_m, double px, double tau_s) {
  const double k = params.side_risk_steepness;
  const double m = params.side_risk_margin_m;
  const double edge = width_m / 2.0;
  return (1.0 - std::tanh(k * (px + edge - m)) / 2.0 + std::tanh(k * (px - edge + m)) / 2.0) *
         std::exp(-tau_s / params.time_horizon_s);
}

double side_risk_grad(const CeiParams& params, double width_m, double px, double tau_s, double* d_px) {
  double d2_px = 0.0;
  return side_risk_hessian(params, width_m, px, tau_s, d_px, &d2_px);
}

double side_risk_hessian(const CeiParams& params, double width_m, double px, double tau_s, double* d_px,
                         double* d2_px) {
  const double k = params.side_risk_steepness;
  const double m = params.side_risk_margin_m;
  const double edge = width_m / 2.0;
  const double ta = std::tanh(k * (px + edge - m));
  const double tb = std::tanh(k * (px - edge + m));
  const double decay = std::exp(-tau_s / params.time_horizon_s);
  *d_px = 0.5 * k * ((1.0 - tb * tb) - (1.0 - ta * ta)) * decay;
  *d2_px = k * k * (ta * (1.0 - ta * ta) - tb * (1.0 - tb * tb)) * decay;
  return (1.0 - ta / 2.0 + tb / 2.0) * decay;
}

void roll_out_plan(const PedestrianState& start, const ActionPlan& plan, const PedestrianLimits& limits,
                   double dt_s, PlanRollout& out) {
  const Eigen::Index rows = plan.rows();
  out.position.resize(rows, 2);
  out.velocity.resize(rows, 3);
  out.heading.resize(rows);
  PedestrianState s = start;
  for (Eigen::Index i = 0; i < rows; ++i) {
    s = step_pedestrian(s, {plan(i, 0), plan(i, 1), plan(i, 2)}, limits, dt_s);
    out.position(i, 0) = s.x;
    out.position(i, 1) = s.y;
    out.velocity(i, 0) = s.v_lon;
    out.velocity(i, 1) = s.v_lat;
    out.velocity(i, 2) = s.omega;
    out.heading(i) = s.psi;
  }
}

RiskEvaluation evaluate_risk(const CeiParams& params, double width_m, double dt_s,
                             const std::vector<BeliefPoint>& belief, const PlanRollout& rollout) {
  const int ratio = params.steps_per_plan_point(dt_s);
  RiskEvaluation best;
  for (int k = 0; k < static_cast<int>(belief.size()); ++k) {
    const int row = ratio * (k + 1) - 1;
    const double px = rollout.position(row, 0);
    const double py = rollout.position(row, 1);
    const double t = (k + 1) / params.planning_frequency_hz;
    const double p = collision_probability(belief[k], px, py, params.comfortable_range_m);
    const double s = side_risk(params, width_m, px, t);
    if (best.argmax < 0 || p + s > best.risk) best = {p + s, k, p, s};
  }
  return best;
}

void shift_plan(ActionPlan& plan) {
  const Eigen::Index rows = plan.rows();
  if (rows < 2) return;
  for (Eigen::Index i = 0; i + 1 < rows; ++i) plan.row(i) = plan.row(i + 1);
}

void braking_plan(const CeiParams& params, const PedestrianState& s, ActionPlan& plan) {
  plan.setZero();
  const Eigen::Index rows = std::min<Eigen::Index>(params.braking_rows, plan.rows());
  const double g = params.braking_gain;
  for (Eigen::Index i = 0; i < rows; ++i) {
    plan(i, 0) = -g * s.v_lon / params.limits.max_lon_acc_mps2;
    plan(i, 1) = -g * s.v_lat / params.limits.max_lat_acc_mps2;
    plan(i, 2) = -g * s.omega / params.limits.max_angular_acc_radps2;
  }
}

}  // namespace salsa
