// What one episode leaves behind: the per-episode metrics of MODEL 4 and 7
// (one row of episodes.csv) and, when asked, its per-step trace.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "salsa/agents/cei_pedestrian.hpp"
#include "salsa/world/body.hpp"
#include "salsa/world/episode.hpp"

namespace salsa {

constexpr double kNotApplicable = std::numeric_limits<double>::quiet_NaN();

// Metrics of one CEI agent over an episode (MODEL 4, 7).
struct CeiMetrics {
  double threshold = 0.0;       // [-] its risk threshold theta
  double max_norm_risk = 0.0;   // [-] max_t risk_before / theta (1: it reached its threshold)
  double steer_input = 0.0;     // [s] sum |u_omega| dt of the normalised input
  double sidestep_input = 0.0;  // [s] sum |u_lat| dt of the normalised input
  int replans = 0;              // [-] replans after the first plan
  int solver_failures = 0;      // [-] failed solves
  int switches = 0;             // [-] strategy switches until the agents pass
  // Beside the paper's metric (docs/statistics.md, "Metrics beside the paper's"):
  double max_norm_risk_after_1s =
      kNotApplicable;  // [-] max of risk_before / theta over the steps at t >= 1 s; NaN: a shorter episode
  double norm_risk_sum_until_pass = 0.0;  // [-] sum of risk_before / theta over the steps before the pass
  int steps_until_pass = 0;               // [-] steps decided before the agents pass (all, if they never do)
  double max_norm_risk_recorded =
      0.0;  // [-] max of the reference code's recording / theta: risk_after on replan steps, else risk_before

  // Mean of risk_before / theta over the steps before the agents pass; NaN: no step.
  double mean_norm_risk_until_pass() const;
};

// MODEL 7: an episode's CEI agent reached its risk threshold when its max risk / theta is >= 1.
inline bool reached_threshold(double max_norm_risk) { return max_norm_risk >= 1.0; }

inline constexpr double kRiskFloorWindow_s = 1.0;  // [s] the first second, left out of max_norm_risk_after_1s

// Per-term reward totals of an episode (MODEL 6; an ablation reads these): one
// slot per entry of reward_terms() (rl/reward_terms.hpp), which drives the operators.
struct RewardTotals {
  double progress = 0, speed = 0, heading = 0, input = 0, input_change = 0;
  double collision = 0, out_of_bounds = 0, finish = 0, timeout = 0, perceived_risk = 0;
  double total() const;
  RewardTotals& operator+=(const RewardTotals& o);  // term by term
  RewardTotals& operator/=(double n);               // every term
};

// One row of episodes.csv (DESIGN: the file contract).
struct EpisodeRecord {
  int episode = 0;         // [-] episode index in the run
  std::uint64_t seed = 0;  // [-] the episode's seed
  std::string robot;       // agent 1: "cei", "social-forces", "policy", ...
  std::string scenario;    // scenario name
  EndState end_state = EndState::running;
  int failed_agent = -1;                                 // [-] agent that left the sidewalk; -1: none
  double duration_s = 0.0;                               // [s] simulated time
  std::array<std::optional<CeiMetrics>, 2> cei;          // per agent, when it is a CEI pedestrian
  double min_distance_m = kNotApplicable;                // [m] min centre distance while both walk
  double lateral_distance_at_pass_m = kNotApplicable;    // [m] |x0 - x1| when y0 > y1 first holds
  double lateral_difference_at_pass_m = kNotApplicable;  // [m] x0 - x1 at that moment
  double robot_finish_s = kNotApplicable;                // [s] agent 1's finish time
  double wall_s = 0.0;                                   // [s] wall time of the episode
  std::optional<RewardTotals> rewards;                   // robot episodes: the return by term
  std::vector<float> replan_wall_us;  // [us] every solve of every CEI agent (not in the CSV)
  std::vector<float> step_wall_us;    // [us] every CEI decision without a solve (not in the CSV)
};

// One row of traces.csv: one agent at one step, before it moves.
struct TraceRow {
  int episode = 0;
  int step = 0;
  float t_s = 0.0f;
  int agent = 0;
  float x = 0, y = 0, heading = 0, v_lon = 0, v_lat = 0;
  float u0 = 0, u1 = 0, u2 = 0;  // normalised inputs (CEI: lon, lat, omega; bicycle: a, delta)
  float risk_before = std::numeric_limits<float>::quiet_NaN();  // CEI agents only
  float risk_after = std::numeric_limits<float>::quiet_NaN();
  int replanned = -1;  // 1/0 for CEI agents, -1: not applicable
  float plan_mean_x = std::numeric_limits<float>::quiet_NaN();
};

// Accumulates the two-agent metrics step by step (distance, passing).
struct InteractionTracker {
  double min_distance_m = std::numeric_limits<double>::infinity();
  bool passed = false;  // y0 > y1 has happened
  double lateral_distance_at_pass_m = kNotApplicable;
  double lateral_difference_at_pass_m = kNotApplicable;

  // Called after every step with the current bodies; `both_walking` is false
  // once either agent finished or is absent.
  void observe(const Body& agent0, const Body& agent1, bool both_walking);
};

// Adds one CEI step to its metrics: the step decided at time t_s (step index
// times dt_s), `passed` whether the agents had passed before it (MODEL 4).
void accumulate_cei_step(const CeiState& state, const PedestrianInput& u, double dt_s, double t_s,
                         bool passed, CeiMetrics& m);

}  // namespace salsa
