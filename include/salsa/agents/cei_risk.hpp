// Side risk, plan roll-out and perceived risk of the CEI pedestrian (MODEL 3.3).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "salsa/agents/cei_belief.hpp"
#include "salsa/agents/cei_params.hpp"
#include "salsa/world/pedestrian_dynamics.hpp"

namespace salsa {

// An action plan: one row of normalised inputs (u_lon, u_lat, u_omega) per
// simulation step (P x 3, MODEL 3.4).
using ActionPlan = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

// The states an action plan leads to; row i is the state after step i+1.
struct PlanRollout {
  Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> position;  // (P x 2) [m] x, y
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> velocity;  // (P x 3) v_lon, v_lat, omega
  Eigen::VectorXd heading;                                             // (P) [rad]
};

// The perceived risk of a plan and its parts at the arg max (MODEL 3.3).
struct RiskEvaluation {
  double risk = 0.0;            // [-] max_k (P_k + S_k)
  int argmax = -1;              // [-] first belief index of the maximum; -1: not evaluated
  double collision_part = 0.0;  // [-] P_k at the arg max
  double side_part = 0.0;       // [-] S_k at the arg max
};

// Side risk of lateral position px at time tau ahead (MODEL 3.3).
double side_risk(const CeiParams& params, double width_m, double px, double tau_s);

// The same with its derivative d/dpx.
double side_risk_grad(const CeiParams& params, double width_m, double px, double tau_s, double* d_px);

// The same with its first and second derivatives d/dpx, d2/dpx2.
double side_risk_hessian(const CeiParams& params, double width_m, double px, double tau_s, double* d_px,
                         double* d2_px);

// Rolls the plan out from `start`, one dynamics step of dt per row (MODEL 3.3).
void roll_out_plan(const PedestrianState& start, const ActionPlan& plan, const PedestrianLimits& limits,
                   double dt_s, PlanRollout& out);

// Perceived risk of a rolled-out plan: belief point k meets plan row R(k+1)-1
// at t_k = (k+1)/f (MODEL 3.3).
RiskEvaluation evaluate_risk(const CeiParams& params, double width_m, double dt_s,
                             const std::vector<BeliefPoint>& belief, const PlanRollout& rollout);

// Drops the first row and repeats the last (MODEL 3.4).
void shift_plan(ActionPlan& plan);

// The braking plan used after a failed replan (MODEL 3.4): zeros except the
// first braking_rows rows, which hold -gain * velocity / max acceleration.
void braking_plan(const CeiParams& params, const PedestrianState& s, ActionPlan& plan);

}  // namespace salsa
