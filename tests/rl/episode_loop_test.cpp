// The one episode loop: its hooks see every step in order, its totals match
// the state, and it runs robot episodes and the two-pedestrian scenarios alike.
#include "salsa/rl/episode_loop.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "salsa/rl/pedestrian_scenarios.hpp"
#include "salsa/rl/seeding.hpp"

using namespace salsa;

TEST_CASE("act and after_step see every step once, in order, and the return is the sum of the rewards") {
  const EnvParams p = training_env_params();
  EnvState s = reset_env(p, {4, 2, Opponent::cei, RobotKind::bicycle});
  std::vector<int> acted, seen;
  double sum = 0.0;
  EpisodeHooks hooks;
  hooks.act = [&](int k, const float* obs) {
    acted.push_back(k);
    CHECK(obs[11] == (k == 0 ? 0.0f : 0.5f));  // the previous clipped action is observed
    return BicycleInput{0.5, 0.0};
  };
  hooks.after_step = [&](int k, const EnvStep& r) {
    seen.push_back(k);
    sum += r.reward;
  };
  const EpisodeTotals t = run_episode(p, s, hooks);
  REQUIRE(s.step > 0);
  REQUIRE(acted.size() == static_cast<std::size_t>(s.step));
  CHECK(seen == acted);
  for (int k = 0; k < s.step; ++k) CHECK(acted[k] == k);
  CHECK(t.ret == sum);
  CHECK(t.ret == doctest::Approx(s.rewards.total()));
  CHECK(s.check.state != EndState::running);
  CHECK(std::isfinite(t.mean_cei_risk));
  CHECK(t.mean_cei_risk > 0.0);
  CHECK(s.wall_s > 0.0);
}

TEST_CASE("without a pedestrian the mean CEI risk is not applicable, and the step limit ends an episode") {
  EnvParams p = training_env_params();
  p.world.max_time_s = 0.5;  // 10 steps, too short to finish
  EnvState s = reset_env(p, {1, 0, Opponent::none, RobotKind::bicycle});
  EpisodeHooks hooks;
  hooks.act = [](int, const float*) { return BicycleInput{}; };
  const EpisodeTotals t = run_episode(p, s, hooks);
  CHECK(s.step == 10);
  CHECK(std::isnan(t.mean_cei_risk));
}

TEST_CASE("a robot without a decision rule moves by itself and is never observed") {
  const EnvParams p = evaluation_env_params();
  EnvState a = reset_env(p, {3, 1, Opponent::cei, RobotKind::social_forces});
  EnvState b = a;
  std::vector<TraceRow> trace;
  EpisodeHooks hooks;
  hooks.trace = &trace;
  run_episode(p, a, hooks);
  hooks.act = [](int, const float*) { return BicycleInput{1.0, 1.0}; };  // social forces ignores it
  hooks.trace = nullptr;
  run_episode(p, b, hooks);
  CHECK(a.step == b.step);
  CHECK(a.social.x == b.social.x);
  CHECK(a.cei_metrics.max_norm_risk == b.cei_metrics.max_norm_risk);
  REQUIRE(trace.size() >= 2);
  CHECK(trace[0].agent == 0);
  CHECK(trace[1].agent == 1);
  CHECK(std::isnan(trace[1].u0));  // social forces takes no action
}

TEST_CASE("the two-pedestrian scenario runs on the same loop: two CEI agents, no reward totals") {
  const SidewalkParams world;
  const CeiParams cei;
  const PedestrianScenario& sc = find_pedestrian_scenario("different_sides");
  EnvState s = reset_pedestrian_pair(world, cei, sc, 1, 0);
  CHECK(s.spec.robot == RobotKind::cei_pedestrian);
  CHECK(s.seed == episode_seed(1, 0));
  CHECK(s.pedestrian.x == 0.1);
  CHECK(s.robot_cei.self.x == -0.1);
  CHECK(s.robot_cei.self.y == world.length_m);
  CHECK(s.robot_cei_params.preferred_heading_rad < 0.0);
  EnvParams env;
  env.world = world;
  env.end_when_robot_finishes = false;
  run_episode(env, s, {});
  const EpisodeRecord rec = episode_record(env, s, "cei", sc.name);
  CHECK(rec.end_state == EndState::finished);
  REQUIRE(rec.cei[0]);
  REQUIRE(rec.cei[1]);
  CHECK(rec.cei[1]->threshold == 0.65);
  CHECK_FALSE(rec.rewards);
  CHECK(std::isfinite(rec.robot_finish_s));
  CHECK_FALSE(rec.step_wall_us.empty());  // decisions without a solve are timed
  const EpisodeRecord direct = run_pedestrian_episode(world, cei, sc, 1, 0, nullptr);
  CHECK(direct.duration_s == rec.duration_s);
  CHECK(direct.cei[1]->steer_input == rec.cei[1]->steer_input);
}

TEST_CASE("reset_env refuses a CEI pedestrian as agent 1") {
  CHECK_THROWS_WITH_AS(reset_env(training_env_params(), {1, 0, Opponent::cei, RobotKind::cei_pedestrian}),
                       doctest::Contains("reset_pedestrian_pair"), std::invalid_argument);
}
