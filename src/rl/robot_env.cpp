#include "salsa/rl/robot_env.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "salsa/rl/reward_terms.hpp"
#include "salsa/rl/seeding.hpp"
#include "salsa/core/validate.hpp"

namespace salsa {

namespace {

constexpr double kPi = 3.14159265358979323846;

double draw(const UniformRange& r, std::mt19937_64& rng) {
  if (r.min == r.max) return r.min;
  return std::uniform_real_distribution<double>(r.min, r.max)(rng);
}

bool range_fails(std::string* error, const char* name, const UniformRange& r) {
  if (std::isfinite(r.min) && std::isfinite(r.max) && r.min <= r.max) return false;
  if (error != nullptr)
    *error = std::string(name) + " = [" + std::to_string(r.min) + ", " + std::to_string(r.max) +
             "]: must be finite with min <= max";
  return true;
}

// Agent 0's observable body, or nothing when there is no pedestrian.
std::optional<Body> pedestrian_body(const EnvState& s) {
  if (s.spec.opponent == Opponent::none) return std::nullopt;
  return body_of(s.pedestrian);
}

// Adds the per-step terms of MODEL 6 for the robot's move and action.
double add_step_terms(const RewardWeights& w, const Body& before, const Body& after, const BicycleInput& u,
                      const BicycleInput& u_prev, RewardTotals& t) {
  const double progress = w.progress_per_m * (before.y - after.y);
  const double speed = std::hypot(after.v_lon, after.v_lat);
  const double dv = speed - w.target_speed_mps;
  const double dpsi = after.heading + kPi / 2;
  const double du_a = u.u_a - u_prev.u_a, du_d = u.u_delta - u_prev.u_delta;
  const double terms[5] = {progress, w.speed_deviation * dv * dv, w.heading_deviation * dpsi * dpsi,
                           w.input_magnitude * (u.u_a * u.u_a + u.u_delta * u.u_delta),
                           w.input_change * (du_a * du_a + du_d * du_d)};
  t.progress += terms[0];
  t.speed += terms[1];
  t.heading += terms[2];
  t.input += terms[3];
  t.input_change += terms[4];
  return terms[0] + terms[1] + terms[2] + terms[3] + terms[4];
}

// Adds the terminal terms of the step's end checks.
double add_terminal_terms(const RewardWeights& w, const EnvState& s, bool robot_finished_now,
                          RewardTotals& t) {
  double r = 0.0;
  if (s.check.state == EndState::collision) {
    t.collision += w.collision;
    r += w.collision;
  } else if (s.check.state == EndState::out_of_bounds) {
    t.out_of_bounds += w.out_of_bounds;
    r += w.out_of_bounds;
  } else if (s.check.state == EndState::timeout) {
    t.timeout += w.timeout;
    r += w.timeout;
  }
  if (robot_finished_now) {
    t.finish += w.finish;
    r += w.finish;
  }
  return r;
}

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

TraceRow trace_row(const EnvState& s, double dt_s, int agent, const Body& b) {
  TraceRow r;
  r.episode = s.spec.index;
  r.step = s.step;
  r.t_s = static_cast<float>(s.step * dt_s);
  r.agent = agent;
  r.x = static_cast<float>(b.x);
  r.y = static_cast<float>(b.y);
  r.heading = static_cast<float>(b.heading);
  r.v_lon = static_cast<float>(b.v_lon);
  r.v_lat = static_cast<float>(b.v_lat);
  return r;
}

// The row of a CEI agent about to move with input `u`.
TraceRow cei_trace_row(const EnvState& s, double dt_s, int agent, const CeiState& cei,
                       const PedestrianInput& u) {
  TraceRow r = trace_row(s, dt_s, agent, body_of(cei.self));
  r.u0 = static_cast<float>(u.u_lon);
  r.u1 = static_cast<float>(u.u_lat);
  r.u2 = static_cast<float>(u.u_omega);
  r.risk_before = static_cast<float>(cei.risk_before.risk);
  r.risk_after = static_cast<float>(cei.risk_after.risk);
  r.replanned = cei.replanned ? 1 : 0;
  r.plan_mean_x = static_cast<float>(plan_mean_x(cei));
  return r;
}

// The inputs of one step's agents (MODEL 1: all from the states before anyone moves).
struct StepInputs {
  bool ped_walking = false;     // agent 0 is a CEI pedestrian that still walks
  bool robot_cei = false;       // agent 1 is a CEI pedestrian that still walks
  PedestrianInput u_ped;        // agent 0's input when ped_walking
  PedestrianInput u_robot_cei;  // agent 1's input when robot_cei
  BicycleInput u;               // the robot's clipped action
};

// Rows of the agents about to move (called before the move).
void append_trace(const EnvParams& params, const EnvState& s, const StepInputs& in, const Body& robot,
                  std::vector<TraceRow>& trace) {
  const double dt = params.world.dt_s;
  if (in.ped_walking) trace.push_back(cei_trace_row(s, dt, 0, s.cei, in.u_ped));
  else if (s.status[0].present && !s.status[0].finished)
    trace.push_back(trace_row(s, dt, 0, body_of(s.pedestrian)));  // standing pedestrian
  if (in.robot_cei) {
    trace.push_back(cei_trace_row(s, dt, 1, s.robot_cei, in.u_robot_cei));
  } else if (!s.status[1].finished) {
    TraceRow r = trace_row(s, dt, 1, robot);
    const bool driven = s.spec.robot == RobotKind::bicycle;
    r.u0 = driven ? static_cast<float>(in.u.u_a) : kNaN;
    r.u1 = driven ? static_cast<float>(in.u.u_delta) : kNaN;
    r.u2 = kNaN;
    trace.push_back(r);
  }
}

// One CEI agent of the episode: its parameters and what changes.
struct CeiAgent {
  const CeiParams& params;
  CeiState& state;
  std::mt19937_64& rng;
  CeiMetrics& metrics;
};

// A CEI agent's decision of this step against `other` (MODEL 3.1-3.4), its side
// update until the agents pass (MODEL 4) and its metrics; times every decision
// that ran no solve into s.step_wall_us.
PedestrianInput decide_cei_agent(const SidewalkParams& world, EnvState& s, const CeiAgent& a,
                                 const Body& other) {
  const auto t0 = std::chrono::steady_clock::now();
  const PedestrianInput u = decide_cei(a.params, world, a.state, other, a.rng);
  if (!a.state.replanned && a.state.initialised && s.step > 0)
    s.step_wall_us.push_back(static_cast<float>(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count()));
  if (!s.tracker.passed) update_plan_side(a.params, a.state);
  accumulate_cei_step(a.state, u, world.dt_s, s.step * world.dt_s, s.tracker.passed, a.metrics);
  return u;
}

// Every agent's input of this step, from the current states (MODEL 1).
StepInputs decide_inputs(const EnvParams& params, EnvState& s, const BicycleInput& action,
                         const Body& robot_before, const std::optional<Body>& ped_before) {
  StepInputs in;
  in.ped_walking = s.spec.opponent == Opponent::cei && !s.status[0].finished;
  in.robot_cei = s.spec.robot == RobotKind::cei_pedestrian && !s.status[1].finished;
  if (in.ped_walking)
    in.u_ped =
        decide_cei_agent(params.world, s, {s.cei_params, s.cei, s.cei_rng, s.cei_metrics}, robot_before);
  if (in.robot_cei)
    in.u_robot_cei = decide_cei_agent(params.world, s,
                                      {s.robot_cei_params, s.robot_cei, s.robot_cei_rng, s.robot_cei_metrics},
                                      *ped_before);
  in.u = {std::clamp(action.u_a, -1.0, 1.0), std::clamp(action.u_delta, -1.0, 1.0)};
  return in;
}

// Advances every agent that still walks by one step.
void advance_agents(const EnvParams& params, EnvState& s, const StepInputs& in,
                    const std::optional<Body>& ped_before) {
  const SidewalkParams& world = params.world;
  if (in.ped_walking) {
    s.cei.self = step_pedestrian(s.cei.self, in.u_ped, s.cei_params.limits, world.dt_s);
    s.pedestrian = s.cei.self;
  }
  if (s.status[1].finished) return;
  if (s.spec.robot == RobotKind::bicycle) {
    s.bicycle = step_bicycle(params.bicycle, s.bicycle, in.u, world.dt_s);
    s.last_input = in.u;
  } else if (s.spec.robot == RobotKind::social_forces) {
    const std::optional<Body> seen =
        s.status[0].finished ? std::nullopt : ped_before;  // a finished pedestrian repels no more
    s.social = step_social_forces(params.social_forces, s.social, seen, world.width_m / 2, world.dt_s);
  } else {
    s.robot_cei.self =
        step_pedestrian(s.robot_cei.self, in.u_robot_cei, s.robot_cei_params.limits, world.dt_s);
  }
}

}  // namespace

std::string_view to_string(Opponent o) {
  switch (o) {
    case Opponent::none: return "none";
    case Opponent::stationary: return "stationary";
    case Opponent::cei: return "cei";
  }
  return "unknown";
}

bool RewardWeights::is_valid(std::string* error) const {
  for (const RewardTerm& term : reward_terms())
    if (!std::isfinite(this->*term.weight))
      return detail::option_fails(error, ("RewardWeights::" + std::string(term.weight_name)).c_str(),
                                  this->*term.weight, "finite");
  SALSA_OPTION_GE(RewardWeights, target_speed_mps, 0.0);
  return true;
}

bool EnvParams::is_valid(std::string* error) const {
  if (!world.is_valid(error) || !cei.is_valid(error) || !bicycle.is_valid(error) ||
      !social_forces.is_valid(error) || !reward.is_valid(error))
    return false;
  if (range_fails(error, "EnvParams::threshold", threshold) ||
      range_fails(error, "EnvParams::offset_x_m", offset_x_m) ||
      range_fails(error, "EnvParams::offset_y_m", offset_y_m))
    return false;
  if (threshold.min <= 0.0) {
    if (error != nullptr)
      *error = "EnvParams::threshold.min = " + std::to_string(threshold.min) + ": must be > 0";
    return false;
  }
  return true;
}

EnvParams training_env_params() { return EnvParams{}; }

EnvParams evaluation_env_params() {
  EnvParams p;
  p.threshold = {0.6, 0.7};
  p.offset_x_m = {-0.1, 0.1};
  p.offset_y_m = {-0.1, 0.1};
  p.end_when_robot_finishes = false;
  return p;
}

EnvState reset_env(const EnvParams& params, const EpisodeSpec& spec) {
  if (spec.robot == RobotKind::cei_pedestrian)
    throw std::invalid_argument(
        "reset_env: a CEI pedestrian as agent 1 starts from reset_pedestrian_pair "
        "(the scenarios of MODEL 4), not from a randomised robot episode");
  EnvState s;
  s.spec = spec;
  s.seed = episode_seed(spec.run_seed, static_cast<std::uint64_t>(spec.index));
  std::mt19937_64 rng = make_rng(s.seed, RngStream::randomisation);
  // Draw order is fixed: theta, then (x, y) offsets of agent 0, then of agent 1.
  s.cei_params = params.cei;
  s.cei_params.risk_threshold = draw(params.threshold, rng);
  s.cei_params.preferred_heading_rad = kPi / 2;
  const double x0 = draw(params.offset_x_m, rng), y0 = draw(params.offset_y_m, rng);
  const double x1 = draw(params.offset_x_m, rng), y1 = draw(params.offset_y_m, rng);
  s.pedestrian.x = x0;
  s.pedestrian.y = y0;
  s.pedestrian.psi = kPi / 2;
  s.pedestrian.v_lon = spec.opponent == Opponent::cei ? params.cei.preferred_speed_mps : 0.0;
  if (spec.opponent == Opponent::cei) s.cei = make_cei_state(s.cei_params, params.world, s.pedestrian);
  s.cei_rng = make_rng(s.seed, RngStream::agent0);
  s.bicycle = start_bicycle(params.bicycle, params.world);
  s.bicycle.x = x1;
  s.bicycle.y = params.world.length_m + y1;
  s.social = start_social_forces(params.social_forces, params.world);
  s.social.x = x1;
  s.social.y = params.world.length_m + y1;
  s.status[0].present = spec.opponent != Opponent::none;
  s.status[0].finish = spec.opponent == Opponent::cei ? FinishLine::at_length : FinishLine::none;
  s.status[1].finish = FinishLine::at_zero;
  s.cei_metrics.threshold = s.cei_params.risk_threshold;
  return s;
}

Body robot_body(const EnvParams& params, const EnvState& s) {
  switch (s.spec.robot) {
    case RobotKind::bicycle: return body_of(s.bicycle, s.last_input, params.bicycle);
    case RobotKind::social_forces: return body_of(s.social, params.social_forces);
    case RobotKind::cei_pedestrian: return body_of(s.robot_cei.self);
  }
  return body_of(s.robot_cei.self);
}

void observe(const EnvParams& params, const EnvState& s, float* obs) {
  const double half_w = params.world.width_m / 2, half_l = params.world.length_m / 2;
  const Body r = robot_body(params, s);
  const double v = std::hypot(r.v_lon, r.v_lat);
  obs[0] = static_cast<float>(r.x / half_w);
  obs[1] = static_cast<float>((r.y - half_l) / half_l);
  obs[2] = static_cast<float>(v / 1.3 - 1.0);
  obs[3] = static_cast<float>((r.heading + kPi / 2) / kPi);
  obs[4] = static_cast<float>(r.omega);
  const std::optional<Body> p = pedestrian_body(s);
  if (p) {
    obs[5] = static_cast<float>(p->x / half_w);
    obs[6] = static_cast<float>((p->y - half_l) / half_l);
    obs[7] = static_cast<float>(p->v_lon / 1.3 - 1.0);
    obs[8] = static_cast<float>(p->v_lat);
    obs[9] = static_cast<float>((p->heading - kPi / 2) / kPi);
    obs[10] = static_cast<float>(p->omega);
  } else {
    std::fill(obs + 5, obs + 11, 0.0f);
  }
  obs[11] = static_cast<float>(s.last_input.u_a);
  obs[12] = static_cast<float>(s.last_input.u_delta);
}

EnvStep step_env(const EnvParams& params, EnvState& s, const BicycleInput& action,
                 std::vector<TraceRow>* trace) {
  const SidewalkParams& world = params.world;
  const bool cei = s.spec.opponent == Opponent::cei;
  // Every agent decides from the states before anyone moves (MODEL 1).
  const Body robot_before = robot_body(params, s);
  const std::optional<Body> ped_before = pedestrian_body(s);
  const StepInputs in = decide_inputs(params, s, action, robot_before, ped_before);
  const BicycleInput& u = in.u;
  const BicycleInput u_prev = s.last_input;
  if (trace != nullptr) append_trace(params, s, in, robot_before, *trace);
  // Advance every agent that still walks, then the checks.
  advance_agents(params, s, in, ped_before);
  ++s.step;
  const Body robot_after = robot_body(params, s);
  const std::array<Body, 2> moved = {body_of(s.pedestrian), robot_after};
  const bool robot_was_finished = s.status[1].finished;
  const bool both_walking = s.status[0].present && !s.status[0].finished && !s.status[1].finished;
  const bool ped_counts = cei && !params.end_when_robot_finishes;
  s.check = check_step(world, moved, s.status, {ped_counts, true}, s.step * world.dt_s);
  if (s.status[0].present) s.tracker.observe(moved[0], moved[1], both_walking);

  EnvStep out;
  if (!robot_was_finished)
    out.reward += add_step_terms(params.reward, robot_before, robot_after, u, u_prev, s.rewards);
  if (params.reward.risk_averse && in.ped_walking) {
    const double r = params.reward.perceived_risk * s.cei.risk_before.risk;
    s.rewards.perceived_risk += r;
    out.reward += r;
  }
  out.reward += add_terminal_terms(params.reward, s, !robot_was_finished && s.status[1].finished, s.rewards);
  out.done = s.check.state != EndState::running;
  return out;
}

EpisodeRecord episode_record(const EnvParams& params, const EnvState& s, const std::string& robot,
                             const std::string& scenario) {
  EpisodeRecord rec;
  rec.episode = s.spec.index;
  rec.seed = s.seed;
  rec.robot = robot;
  rec.scenario = scenario;
  rec.end_state = s.check.state == EndState::running ? EndState::timeout : s.check.state;
  rec.failed_agent = s.check.failed_agent;
  rec.duration_s = std::round(s.step * params.world.dt_s * 1e9) / 1e9;
  if (s.spec.opponent == Opponent::cei) {
    rec.cei[0] = s.cei_metrics;
    rec.replan_wall_us = s.cei.replan_wall_us;
  }
  if (s.spec.robot == RobotKind::cei_pedestrian) {
    rec.cei[1] = s.robot_cei_metrics;
    rec.replan_wall_us.insert(rec.replan_wall_us.end(), s.robot_cei.replan_wall_us.begin(),
                              s.robot_cei.replan_wall_us.end());
  }
  rec.step_wall_us = s.step_wall_us;
  if (s.status[0].present) {
    rec.min_distance_m = s.tracker.min_distance_m;
    rec.lateral_distance_at_pass_m = s.tracker.lateral_distance_at_pass_m;
    rec.lateral_difference_at_pass_m = s.tracker.lateral_difference_at_pass_m;
  }
  rec.robot_finish_s = s.status[1].finished ? s.status[1].finish_time_s : kNotApplicable;
  rec.wall_s = s.wall_s;
  if (s.spec.robot != RobotKind::cei_pedestrian) rec.rewards = s.rewards;
  return rec;
}

}  // namespace salsa
