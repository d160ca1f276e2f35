// Scenario episodes: reproducible from (seed, episode), independent of the
// thread count, with sane metrics.
#include "salsa/rl/pedestrian_scenarios.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "salsa/rl/seeding.hpp"

using namespace salsa;

TEST_CASE("the five scenarios of MODEL 4 and a clear error for others") {
  CHECK(pedestrian_scenarios().size() == 5);
  const auto& s = find_pedestrian_scenario("different_belief_bias");
  CHECK(s.cultural_bias[0] == 0.7);
  CHECK(s.cultural_bias[1] == 1.3);
  CHECK(find_pedestrian_scenario("different_sides").offset_x_m[1] == -0.1);
  CHECK(find_pedestrian_scenario("different_risk_thresholds").risk_threshold[1] == 0.7);
  CHECK_THROWS_WITH_AS(find_pedestrian_scenario("x"),
                       doctest::Contains("unknown scenario 'x'; valid: symmetric, different_belief_bias"),
                       std::invalid_argument);
}

TEST_CASE("an episode is a function of (seed, episode index)") {
  SidewalkParams world;
  CeiParams cei;
  const auto& sc = find_pedestrian_scenario("different_sides");
  const EpisodeRecord a = run_pedestrian_episode(world, cei, sc, 3, 1, nullptr);
  const EpisodeRecord b = run_pedestrian_episode(world, cei, sc, 3, 1, nullptr);
  const EpisodeRecord c = run_pedestrian_episode(world, cei, sc, 3, 2, nullptr);
  CHECK(a.seed == episode_seed(3, 1));
  CHECK(a.duration_s == b.duration_s);
  CHECK(a.cei[0]->steer_input == b.cei[0]->steer_input);
  CHECK(a.cei[1]->max_norm_risk == b.cei[1]->max_norm_risk);
  CHECK(a.cei[0]->steer_input != c.cei[0]->steer_input);  // other noise draws
}

TEST_CASE("run_pedestrian_episodes: slot s * episodes + e, the same records on 1 and 2 threads") {
  SidewalkParams world;
  CeiParams cei;
  const std::vector<PedestrianScenario> scenarios = {find_pedestrian_scenario("different_sides"),
                                                     find_pedestrian_scenario("symmetric")};
  auto run = [&](int threads, std::vector<std::vector<TraceRow>>* traces) {
    ParallelSummary s;
    std::vector<int> progress;
    const auto r = run_pedestrian_episodes(
        world, cei, scenarios, 2, 9, threads, traces, [&](int done) { progress.push_back(done); }, &s);
    CHECK(s.threads_used == threads);
    CHECK(progress == std::vector<int>{1, 2, 3, 4});
    return r;
  };
  std::vector<std::vector<TraceRow>> traces;
  const auto one = run(1, &traces), two = run(2, nullptr);
  REQUIRE(one.size() == 4);
  REQUIRE(traces.size() == 4);
  for (int k = 0; k < 4; ++k) {
    CHECK(one[k].scenario == scenarios[k / 2].name);
    CHECK(one[k].episode == k % 2);
    CHECK(one[k].seed == episode_seed(9, k % 2));
    CHECK(traces[k].front().episode == k % 2);
    CHECK(one[k].duration_s == two[k].duration_s);
    CHECK(one[k].cei[0]->sidestep_input == two[k].cei[0]->sidestep_input);
    CHECK(one[k].min_distance_m == two[k].min_distance_m);
  }
  CHECK(one[0].cei[0]->steer_input ==
        run_pedestrian_episode(world, cei, scenarios[0], 9, 0, nullptr).cei[0]->steer_input);
}

TEST_CASE("a scenario episode starts both agents as MODEL 4 says") {
  SidewalkParams world;
  CeiParams cei;
  const EnvState s =
      reset_pedestrian_pair(world, cei, find_pedestrian_scenario("different_risk_thresholds"), 1, 0);
  CHECK(s.cei_params.risk_threshold == 0.6);
  CHECK(s.robot_cei_params.risk_threshold == 0.7);
  CHECK(s.cei_metrics.threshold == 0.6);
  CHECK(s.robot_cei_metrics.threshold == 0.7);
  CHECK(s.pedestrian.y == 0.0);
  CHECK(s.robot_cei.self.y == world.length_m);
  CHECK(s.pedestrian.v_lon == cei.preferred_speed_mps);
  CHECK(s.robot_cei.self.v_lon == cei.preferred_speed_mps);
  CHECK(s.status[0].finish == FinishLine::at_length);
  CHECK(s.status[1].finish == FinishLine::at_zero);
}

TEST_CASE("a different-sides episode passes without collision and records its metrics") {
  SidewalkParams world;
  CeiParams cei;
  std::vector<TraceRow> trace;
  const EpisodeRecord r =
      run_pedestrian_episode(world, cei, find_pedestrian_scenario("different_sides"), 1, 0, &trace);
  CHECK(r.end_state == EndState::finished);
  CHECK(r.failed_agent == -1);
  CHECK(r.duration_s > 10.0);  // 15 m at 1.3 m/s takes 11.5 s
  CHECK(r.duration_s < 14.0);
  CHECK(r.min_distance_m > 0.25);
  CHECK(std::isfinite(r.lateral_distance_at_pass_m));
  CHECK(r.lateral_difference_at_pass_m > 0.0);  // agent 0 started on +x, stays there
  for (int i = 0; i < 2; ++i) {
    CHECK(r.cei[i]->threshold == 0.65);
    CHECK(r.cei[i]->max_norm_risk > 0.0);
    CHECK(r.cei[i]->steer_input >= 0.0);
  }
  REQUIRE(!trace.empty());
  CHECK(trace.front().agent == 0);
  CHECK(trace.front().step == 0);
  CHECK(trace.back().t_s > 10.0f);
}
