// The RL environment (MODEL 6) and robot episodes (MODEL 5, 7).
#include "salsa/rl/robot_env.hpp"

#include <doctest/doctest.h>

#include <cmath>

#include "salsa/rl/robot_episodes.hpp"
#include "salsa/rl/robot_registry.hpp"

using namespace salsa;

namespace {

// Drives an episode with a constant action; returns the final state.
EnvState drive(const EnvParams& p, const EpisodeSpec& spec, BicycleInput u, double* ret) {
  EnvState s = reset_env(p, spec);
  *ret = 0.0;
  for (int i = 0; i < p.world.max_steps(); ++i) {
    const EnvStep r = step_env(p, s, u);
    *ret += r.reward;
    if (r.done) break;
  }
  return s;
}

}  // namespace

TEST_CASE("reset draws theta and offsets from the ranges, reproducibly") {
  const EnvParams p = training_env_params();
  for (int i = 0; i < 20; ++i) {
    const EnvState s = reset_env(p, {7, i, Opponent::cei, RobotKind::bicycle});
    CHECK(s.cei_params.risk_threshold >= 0.6);
    CHECK(s.cei_params.risk_threshold <= 0.9);
    CHECK(std::abs(s.pedestrian.x) <= 0.4);
    CHECK(std::abs(s.pedestrian.y) <= 0.4);
    CHECK(std::abs(s.bicycle.y - 15.0) <= 0.4);
    const EnvState again = reset_env(p, {7, i, Opponent::cei, RobotKind::bicycle});
    CHECK(again.bicycle.x == s.bicycle.x);
    CHECK(again.cei_params.risk_threshold == s.cei_params.risk_threshold);
  }
  const EnvParams e = evaluation_env_params();
  const EnvState s = reset_env(e, {7, 3, Opponent::cei, RobotKind::social_forces});
  CHECK(s.cei_params.risk_threshold <= 0.7);
  CHECK(std::abs(s.social.x) <= 0.1);
}

TEST_CASE("the observation is normalised as documented") {
  EnvParams p = training_env_params();
  p.offset_x_m = p.offset_y_m = {0.0, 0.0};
  EnvState s = reset_env(p, {1, 0, Opponent::cei, RobotKind::bicycle});
  float obs[kObservationSize];
  observe(p, s, obs);
  CHECK(obs[0] == doctest::Approx(0.0));
  CHECK(obs[1] == doctest::Approx(1.0));   // robot at y = L
  CHECK(obs[2] == doctest::Approx(0.0));   // 1.3 m/s
  CHECK(obs[3] == doctest::Approx(0.0));   // heading -pi/2
  CHECK(obs[6] == doctest::Approx(-1.0));  // pedestrian at y = 0
  CHECK(obs[7] == doctest::Approx(0.0));
  const EnvState none = reset_env(p, {1, 0, Opponent::none, RobotKind::bicycle});
  observe(p, none, obs);
  for (int i = 5; i < 11; ++i) CHECK(obs[i] == 0.0f);
}

TEST_CASE("with no pedestrian, driving straight finishes with the finish bonus") {
  EnvParams p = training_env_params();
  p.offset_x_m = p.offset_y_m = {0.0, 0.0};
  double ret = 0.0;
  const EnvState s = drive(p, {1, 0, Opponent::none, RobotKind::bicycle}, {0.0, 0.0}, &ret);
  CHECK(s.check.state == EndState::finished);
  CHECK(s.rewards.finish == 20.0);
  CHECK(s.rewards.progress == doctest::Approx(15.0).epsilon(0.01));
  CHECK(s.rewards.collision == 0.0);
  CHECK(ret == doctest::Approx(s.rewards.total()));
  CHECK(s.step * p.world.dt_s == doctest::Approx(15.0 / 1.3).epsilon(0.01));
}

TEST_CASE("driving into a stationary pedestrian is a collision with its penalty") {
  EnvParams p = training_env_params();
  p.offset_x_m = p.offset_y_m = {0.0, 0.0};
  double ret = 0.0;
  const EnvState s = drive(p, {1, 0, Opponent::stationary, RobotKind::bicycle}, {0.0, 0.0}, &ret);
  CHECK(s.check.state == EndState::collision);
  CHECK(s.rewards.collision == -50.0);
  CHECK(ret == doctest::Approx(s.rewards.total()));
}

TEST_CASE("steering hard leaves the sidewalk, the risk term appears only when risk-averse") {
  EnvParams p = training_env_params();
  double ret = 0.0;
  EnvState s = drive(p, {1, 0, Opponent::cei, RobotKind::bicycle}, {0.0, 0.3}, &ret);  // a 2.1 m turn radius
  CHECK(s.check.state == EndState::out_of_bounds);
  CHECK(s.check.failed_agent == 1);
  CHECK(s.rewards.out_of_bounds == -50.0);
  CHECK(s.rewards.perceived_risk == 0.0);
  p.reward.risk_averse = true;
  s = drive(p, {1, 0, Opponent::cei, RobotKind::bicycle}, {0.0, 0.0}, &ret);
  CHECK(s.rewards.perceived_risk < 0.0);
  CHECK(ret == doctest::Approx(s.rewards.total()));
}

TEST_CASE("social forces passes the CEI pedestrian in evaluation, 1 and 2 threads agree") {
  const EnvParams p = evaluation_env_params();
  const RobotDriver sf = make_robot_driver("social-forces", {});
  auto run = [&](int threads) {
    return run_robot_episodes(p, sf, Opponent::cei, 3, 0, 4, threads, "evaluation", nullptr);
  };
  const auto one = run(1), two = run(2);
  for (int i = 0; i < 4; ++i) {
    CHECK(one[i].end_state == EndState::finished);
    CHECK(one[i].cei[0]->max_norm_risk == two[i].cei[0]->max_norm_risk);
    CHECK(one[i].robot_finish_s == two[i].robot_finish_s);
    CHECK(one[i].min_distance_m > 0.25);
    CHECK(std::isfinite(one[i].robot_finish_s));
  }
}

TEST_CASE("unknown robots and bad ranges are refused with a message") {
  CHECK_THROWS_WITH_AS(make_robot_driver("roomba", {}),
                       doctest::Contains("unknown robot 'roomba'; valid: social-forces, policy"),
                       std::invalid_argument);
  EnvParams p = training_env_params();
  p.offset_x_m = {0.4, -0.4};
  std::string err;
  CHECK_FALSE(p.is_valid(&err));
  CHECK(err.find("EnvParams::offset_x_m") != std::string::npos);
  CHECK(err.find("min <= max") != std::string::npos);
  p = training_env_params();
  p.reward.collision = std::nan("");
  CHECK_FALSE(p.is_valid(&err));
  CHECK(err.find("RewardWeights::collision") != std::string::npos);
}
