#include "salsa/rl/robot_env.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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
double add_step_terms(const RewardWeights& w, const Body& before, const Body& after,
                      const BicycleInput& u, const BicycleInput& u_prev, RewardTotals& t) {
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

// Rows of the agents about to move (called before the move).
void append_trace(const EnvParams& params, const EnvState& s, bool ped_walking,
                  const PedestrianInput& u_ped, const Body& robot, const BicycleInput& u,
                  std::vector<TraceRow>& trace) {
  const double dt = params.world.dt_s;
  if (ped_walking) {
    TraceRow r = trace_row(s, dt, 0, body_of(s.pedestrian));
    r.u0 = static_cast<float>(u_ped.u_lon);
    r.u1 = static_cast<float>(u_ped.u_lat);
    r.u2 = static_cast<float>(u_ped.u_omega);
    r.risk_before = static_cast<float>(s.cei.risk_before.risk);
    r.risk_after = static_cast<float>(s.cei.risk_after.risk);
    r.replanned = s.cei.replanned ? 1 : 0;
    r.plan_mean_x = static_cast<float>(plan_mean_x(s.cei));
    trace.push_back(r);
  } else if (s.status[0].present && !s.status[0].finished) {
    trace.push_back(trace_row(s, dt, 0, body_of(s.pedestrian)));  // standing pedestrian
  }
  if (!s.status[1].finished) {
    TraceRow r = trace_row(s, dt, 1, robot);
    const bool driven = s.spec.robot == RobotKind::bicycle;
    r.u0 = driven ? static_cast<float>(u.u_a) : kNaN;
    r.u1 = driven ? static_cast<float>(u.u_delta) : kNaN;
    r.u2 = kNaN;
    trace.push_back(r);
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
  SALSA_OPTION_FINITE(RewardWeights, progress_per_m);
  SALSA_OPTION_FINITE(RewardWeights, speed_deviation);
  SALSA_OPTION_FINITE(RewardWeights, heading_deviation);
  SALSA_OPTION_FINITE(RewardWeights, input_magnitude);
  SALSA_OPTION_FINITE(RewardWeights, input_change);
  SALSA_OPTION_FINITE(RewardWeights, collision);
  SALSA_OPTION_FINITE(RewardWeights, out_of_bounds);
  SALSA_OPTION_FINITE(RewardWeights, finish);
  SALSA_OPTION_FINITE(RewardWeights, timeout);
  SALSA_OPTION_FINITE(RewardWeights, perceived_risk);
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
  return s.spec.robot == RobotKind::bicycle ? body_of(s.bicycle, s.last_input, params.bicycle)
                                            : body_of(s.social, params.social_forces);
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
  const bool ped_walking = cei && !s.status[0].finished;
  PedestrianInput u_ped{};
  if (ped_walking) {
    u_ped = decide_cei(s.cei_params, world, s.cei, robot_before, s.cei_rng);
    if (!s.tracker.passed) update_plan_side(s.cei_params, s.cei);
    accumulate_cei_step(s.cei, u_ped, world.dt_s, s.cei_metrics);
  }
  const BicycleInput u{std::clamp(action.u_a, -1.0, 1.0), std::clamp(action.u_delta, -1.0, 1.0)};
  const BicycleInput u_prev = s.last_input;
  if (trace != nullptr) append_trace(params, s, ped_walking, u_ped, robot_before, u, *trace);
  // Advance every agent that still walks.
  if (ped_walking) {
    s.cei.self = step_pedestrian(s.cei.self, u_ped, s.cei_params.limits, world.dt_s);
    s.pedestrian = s.cei.self;
  }
  if (!s.status[1].finished) {
    if (s.spec.robot == RobotKind::bicycle) {
      s.bicycle = step_bicycle(params.bicycle, s.bicycle, u, world.dt_s);
      s.last_input = u;
    } else {
      const std::optional<Body> seen =
          s.status[0].finished ? std::nullopt : ped_before;  // a finished pedestrian repels no more
      s.social = step_social_forces(params.social_forces, s.social, seen, world.width_m / 2, world.dt_s);
    }
  }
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
  if (params.reward.risk_averse && ped_walking) {
    const double r = params.reward.perceived_risk * s.cei.risk_before.risk;
    s.rewards.perceived_risk += r;
    out.reward += r;
  }
  out.reward += add_terminal_terms(params.reward, s, !robot_was_finished && s.status[1].finished,
                                   s.rewards);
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
  if (s.status[0].present) {
    rec.min_distance_m = s.tracker.min_distance_m;
    rec.lateral_distance_at_pass_m = s.tracker.lateral_distance_at_pass_m;
    rec.lateral_difference_at_pass_m = s.tracker.lateral_difference_at_pass_m;
  }
  rec.robot_finish_s = s.status[1].finished ? s.status[1].finish_time_s : kNotApplicable;
  rec.wall_s = s.wall_s;
  rec.rewards = s.rewards;
  return rec;
}

}  // namespace salsa
