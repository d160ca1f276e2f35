// The RL environment (MODEL 6) and the robot-pedestrian episode it runs:
// agent 0 is the pedestrian (CEI, stationary, or none), agent 1 the robot
// (a bicycle driven by actions, the social-forces baseline, or, in the
// pedestrian-pedestrian scenarios of MODEL 4, a second CEI pedestrian).
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "salsa/agents/cei_pedestrian.hpp"
#include "salsa/agents/social_forces.hpp"
#include "salsa/rl/episode_record.hpp"
#include "salsa/world/bicycle_dynamics.hpp"
#include "salsa/world/episode.hpp"

namespace salsa {

// Who agent 0 is: the curriculum stages of MODEL 5.3 and 7.
enum class Opponent { none, stationary, cei };
std::string_view to_string(Opponent o);

// How agent 1 moves.
enum class RobotKind {
  bicycle,         // the RL robot: actions (u_a, u_delta) drive the bicycle (MODEL 5.1)
  social_forces,   // the baseline: moves by itself, actions are ignored (MODEL 5.2)
  cei_pedestrian,  // a second CEI pedestrian (MODEL 4): moves by itself; reset_pedestrian_pair starts it
};

// Reward weights of MODEL 6; the reward of a step is the sum of the terms. Each
// term's weight is named by an entry of reward_terms() (rl/reward_terms.hpp).
struct RewardWeights {
  double progress_per_m = 1.0;       // [1/m] times the metres gained towards y = 0 this step
  double speed_deviation = -0.05;    // [s^2/m^2] times (v - target_speed)^2
  double heading_deviation = -0.05;  // [1/rad^2] times (psi - (-pi/2))^2
  double input_magnitude = -0.01;    // [-] times |u|^2 of the clipped action
  double input_change = -0.05;       // [-] times |u - u_prev|^2
  double collision = -50.0;          // [-] terminal
  double out_of_bounds = -50.0;      // [-] terminal (either agent)
  double finish = 20.0;              // [-] terminal: the robot reaches y <= 0
  double timeout = -10.0;            // [-] terminal
  double perceived_risk = -0.1;      // [-] times the CEI risk_before per step (risk-averse only)
  bool risk_averse = false;          // [-] true adds the perceived-risk term
  double target_speed_mps = 1.3;     // [m/s] speed of the speed-deviation term

  bool is_valid(std::string* error) const;
};

// A closed interval for a uniform draw.
struct UniformRange {
  double min = 0.0;  // [unit of the quantity] lower end
  double max = 0.0;  // [unit of the quantity] upper end; min == max: fixed
};

// Everything the environment needs, immutable during a run.
struct EnvParams {
  SidewalkParams world;
  CeiParams cei;  // theta is drawn from `threshold` per episode
  BicycleParams bicycle;
  SocialForcesParams social_forces;
  RewardWeights reward;
  UniformRange threshold{0.6, 0.9};     // [-] CEI theta ~ U (training, MODEL 7)
  UniformRange offset_x_m{-0.4, 0.4};   // [m] start offset in x of both agents, drawn per agent
  UniformRange offset_y_m{-0.4, 0.4};   // [m] start offset in y of both agents, drawn per agent
  bool end_when_robot_finishes = true;  // [-] training: the robot's finish ends the episode

  bool is_valid(std::string* error) const;
};

// MODEL 7's training set-up (the defaults above).
EnvParams training_env_params();
// MODEL 7's evaluation set-up: theta ~ U[0.6, 0.7], offsets U[-0.1, 0.1] m,
// episodes run until both agents finish or fail.
EnvParams evaluation_env_params();

// Which episode to run.
struct EpisodeSpec {
  std::uint64_t run_seed = 1;  // [-] run seed
  int index = 0;               // [-] episode index; randomness from (run_seed, index)
  Opponent opponent = Opponent::cei;
  RobotKind robot = RobotKind::bicycle;
};

// Everything that changes during one episode.
struct EnvState {
  EpisodeSpec spec;
  std::uint64_t seed = 0;      // the episode's seed
  CeiParams cei_params;        // with this episode's theta and heading
  CeiState cei;                // agent 0 when it is a CEI pedestrian
  PedestrianState pedestrian;  // agent 0's state (all kinds)
  BicycleState bicycle;        // agent 1 when it is the bicycle
  BicycleInput last_input;     // last clipped action (zero before the first)
  SocialForcesState social;    // agent 1 when it is social forces
  std::array<AgentStatus, 2> status;
  InteractionTracker tracker;
  CeiMetrics cei_metrics;
  std::mt19937_64 cei_rng;
  int step = 0;
  StepCheck check;
  RewardTotals rewards;
  CeiParams robot_cei_params;       // agent 1 when it is a CEI pedestrian (MODEL 4)
  CeiState robot_cei;               // agent 1 when it is a CEI pedestrian
  CeiMetrics robot_cei_metrics;     // agent 1 when it is a CEI pedestrian
  std::mt19937_64 robot_cei_rng;    // agent 1's stream (RngStream::agent1) when it is a CEI pedestrian
  std::vector<float> step_wall_us;  // [us] every CEI decision without a solve (benchmarks)
  double wall_s = 0.0;              // [s] accumulated by the episode loop
};

// One step's outcome.
struct EnvStep {
  double reward = 0.0;
  bool done = false;
};

// Size of the observation vector (MODEL 6).
constexpr int kObservationSize = 13;

// A fresh episode: start offsets, theta, generators from (run seed, index).
// Throws std::invalid_argument for RobotKind::cei_pedestrian (reset_pedestrian_pair starts those).
EnvState reset_env(const EnvParams& params, const EpisodeSpec& spec);

// The observation (MODEL 6), normalised so that every entry is O(1):
//  0 robot x / (W/2)          1 (robot y - L/2) / (L/2)   2 robot v / 1.3 - 1
//  3 (robot psi + pi/2) / pi  4 robot omega / 1 rad/s
//  5 ped x / (W/2)            6 (ped y - L/2) / (L/2)     7 ped v_lon / 1.3 - 1
//  8 ped v_lat / 1 m/s        9 (ped psi - pi/2) / pi    10 ped omega / 1 rad/s
// 11, 12 previous clipped action (u_a, u_delta).
// With no pedestrian (curriculum `none`) entries 5-10 are 0.
void observe(const EnvParams& params, const EnvState& state, float* obs);

// The world step of MODEL 1: every agent's input from the current states
// (the CEI pedestrians decide, the robot's action is clipped to [-1, 1]; it is
// ignored by social forces and a CEI agent 1), then every agent that still walks
// advances, then the checks; returns the reward. With `trace`, appends one row
// per agent that moved: its state before the move and the input it applied.
EnvStep step_env(const EnvParams& params, EnvState& state, const BicycleInput& action,
                 std::vector<TraceRow>* trace = nullptr);

// The episode's row of episodes.csv (`robot` names agent 1; no reward totals
// when agent 1 is a CEI pedestrian).
EpisodeRecord episode_record(const EnvParams& params, const EnvState& state, const std::string& robot,
                             const std::string& scenario);

// Agent 1's observable body.
Body robot_body(const EnvParams& params, const EnvState& state);

}  // namespace salsa
