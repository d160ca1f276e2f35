#include "salsa/rl/pedestrian_scenarios.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "salsa/rl/seeding.hpp"

namespace salsa {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Agent i's parameters and start state in this scenario.
CeiParams agent_params(const CeiParams& base, const PedestrianScenario& sc, int i) {
  CeiParams p = base;
  p.cultural_bias = sc.cultural_bias[i];
  p.risk_threshold = sc.risk_threshold[i];
  p.preferred_heading_rad = i == 0 ? kPi / 2 : -kPi / 2;
  return p;
}

PedestrianState agent_start(const SidewalkParams& world, const CeiParams& p,
                            const PedestrianScenario& sc, int i) {
  PedestrianState s;
  s.x = sc.offset_x_m[i];
  s.y = i == 0 ? 0.0 : world.length_m;
  s.psi = p.preferred_heading_rad;
  s.v_lon = p.preferred_speed_mps;
  return s;
}

void append_trace(std::vector<TraceRow>& trace, int episode, int step, double t, int agent,
                  const CeiState& st, const PedestrianInput& u) {
  TraceRow r;
  r.episode = episode;
  r.step = step;
  r.t_s = static_cast<float>(t);
  r.agent = agent;
  r.x = static_cast<float>(st.self.x);
  r.y = static_cast<float>(st.self.y);
  r.heading = static_cast<float>(st.self.psi);
  r.v_lon = static_cast<float>(st.self.v_lon);
  r.v_lat = static_cast<float>(st.self.v_lat);
  r.u0 = static_cast<float>(u.u_lon);
  r.u1 = static_cast<float>(u.u_lat);
  r.u2 = static_cast<float>(u.u_omega);
  r.risk_before = static_cast<float>(st.risk_before.risk);
  r.risk_after = static_cast<float>(st.risk_after.risk);
  r.replanned = st.replanned ? 1 : 0;
  r.plan_mean_x = static_cast<float>(plan_mean_x(st));
  trace.push_back(r);
}

}  // namespace

const std::vector<PedestrianScenario>& pedestrian_scenarios() {
  static const std::vector<PedestrianScenario> table = {
      {"symmetric", {1.0, 1.0}, {0.65, 0.65}, {0.0, 0.0}},
      {"different_belief_bias", {0.7, 1.3}, {0.65, 0.65}, {0.0, 0.0}},
      {"same_belief_bias", {0.7, 0.7}, {0.65, 0.65}, {0.0, 0.0}},
      {"different_sides", {1.0, 1.0}, {0.65, 0.65}, {0.1, -0.1}},
      {"different_risk_thresholds", {1.0, 1.0}, {0.6, 0.7}, {0.0, 0.0}},
  };
  return table;
}

const PedestrianScenario& find_pedestrian_scenario(const std::string& name) {
  std::string valid;
  for (const auto& s : pedestrian_scenarios()) {
    if (s.name == name) return s;
    valid += (valid.empty() ? "" : ", ") + s.name;
  }
  throw std::invalid_argument("unknown scenario '" + name + "'; valid: " + valid + ", all");
}

EpisodeRecord run_pedestrian_episode(const SidewalkParams& world, const CeiParams& base,
                                     const PedestrianScenario& sc, std::uint64_t run_seed,
                                     int episode, std::vector<TraceRow>* trace) {
  const auto t0 = std::chrono::steady_clock::now();
  EpisodeRecord rec;
  rec.episode = episode;
  rec.seed = episode_seed(run_seed, static_cast<std::uint64_t>(episode));
  rec.robot = "cei";
  rec.scenario = sc.name;
  const std::array<CeiParams, 2> params = {agent_params(base, sc, 0), agent_params(base, sc, 1)};
  std::array<CeiState, 2> st = {
      make_cei_state(params[0], world, agent_start(world, params[0], sc, 0)),
      make_cei_state(params[1], world, agent_start(world, params[1], sc, 1))};
  std::array<std::mt19937_64, 2> rng = {make_rng(rec.seed, RngStream::agent0),
                                        make_rng(rec.seed, RngStream::agent1)};
  std::array<AgentStatus, 2> status;
  status[0].finish = FinishLine::at_length;
  status[1].finish = FinishLine::at_zero;
  std::array<CeiMetrics, 2> metrics;
  for (int i = 0; i < 2; ++i) metrics[i].threshold = params[i].risk_threshold;
  InteractionTracker tracker;
  StepCheck check;
  const int max_steps = world.max_steps();
  int step = 0;
  while (check.state == EndState::running && step < max_steps) {
    // Every agent decides from the states before anyone moves (MODEL 1).
    const std::array<Body, 2> bodies = {body_of(st[0].self), body_of(st[1].self)};
    std::array<PedestrianInput, 2> u{};
    for (int i = 0; i < 2; ++i) {
      if (status[i].finished) continue;
      const auto d0 = std::chrono::steady_clock::now();
      u[i] = decide_cei(params[i], world, st[i], bodies[1 - i], rng[i]);
      if (!st[i].replanned && st[i].initialised && step > 0)
        rec.step_wall_us.push_back(static_cast<float>(
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - d0).count()));
      if (!tracker.passed) update_plan_side(params[i], st[i]);
      accumulate_cei_step(st[i], u[i], world.dt_s, metrics[i]);
      if (trace != nullptr) append_trace(*trace, episode, step, step * world.dt_s, i, st[i], u[i]);
    }
    for (int i = 0; i < 2; ++i)
      if (!status[i].finished) st[i].self = step_pedestrian(st[i].self, u[i], params[i].limits, world.dt_s);
    ++step;
    const std::array<Body, 2> moved = {body_of(st[0].self), body_of(st[1].self)};
    const bool both_walking = !status[0].finished && !status[1].finished;
    check = check_step(world, moved, status, {true, true}, step * world.dt_s);
    tracker.observe(moved[0], moved[1], both_walking);
  }
  rec.end_state = check.state == EndState::running ? EndState::timeout : check.state;
  rec.failed_agent = check.failed_agent;
  rec.duration_s = std::round(step * world.dt_s * 1e9) / 1e9;  // no binary-fraction noise in the CSV
  for (int i = 0; i < 2; ++i) {
    rec.cei[i] = metrics[i];
    rec.replan_wall_us.insert(rec.replan_wall_us.end(), st[i].replan_wall_us.begin(),
                              st[i].replan_wall_us.end());
  }
  rec.min_distance_m = tracker.min_distance_m;
  rec.lateral_distance_at_pass_m = tracker.lateral_distance_at_pass_m;
  rec.lateral_difference_at_pass_m = tracker.lateral_difference_at_pass_m;
  rec.robot_finish_s = status[1].finished ? status[1].finish_time_s : kNotApplicable;
  rec.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rec;
}

}  // namespace salsa
