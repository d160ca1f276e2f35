// Scenario episodes: reproducible from (seed, episode), independent of the
// thread count, with sane metrics.
#include "salsa/rl/pedestrian_scenarios.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "salsa/rl/seeding.hpp"
#include "test_util.hpp"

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

TEST_CASE("run_pedestrian_episode_slots: a range of the slots is that part of the whole run") {
  SidewalkParams world;
  CeiParams cei;
  const std::vector<PedestrianScenario> scenarios = {find_pedestrian_scenario("different_sides"),
                                                     find_pedestrian_scenario("symmetric")};
  std::vector<std::vector<TraceRow>> traces, part_traces;
  std::vector<EpisodeDetail> whole_detail, detail;
  const auto whole =
      run_pedestrian_episodes(world, cei, scenarios, 2, 9, 1, &traces, {}, nullptr, {{2}, &whole_detail});
  std::vector<int> progress;
  const auto part = run_pedestrian_episode_slots(
      world, cei, scenarios, 2, 9, 1, 2, 2, &part_traces, [&](int done) { progress.push_back(done); },
      nullptr, DetailRequest{{1}, &detail});
  REQUIRE(part.size() == 2);
  REQUIRE(part_traces.size() == 2);
  CHECK(progress.size() == 2);
  for (int k = 0; k < 2; ++k) {  // slots 1, 2: episode 1 of different_sides, episode 0 of symmetric
    CHECK(part[k].scenario == whole[1 + k].scenario);
    CHECK(part[k].episode == whole[1 + k].episode);
    CHECK(part[k].seed == whole[1 + k].seed);
    CHECK(part[k].duration_s == whole[1 + k].duration_s);
    CHECK(part[k].cei[1]->steer_input == whole[1 + k].cei[1]->steer_input);
    CHECK(part_traces[k].size() == traces[1 + k].size());
  }
  CHECK(part[1].scenario == "symmetric");
  REQUIRE(detail.size() == 1);
  CHECK(detail[0].slot == 1);  // counted from first_slot: run slot 2
  CHECK(detail[0].steps.size() == whole_detail[0].steps.size());
  REQUIRE_FALSE(detail[0].steps.empty());
  CHECK(detail[0].steps.back().agents[0].row.x == whole_detail[0].steps.back().agents[0].row.x);
  CHECK(test::error_of([&] {
          run_pedestrian_episode_slots(world, cei, scenarios, 2, 9, 3, 2, 1, nullptr);
        }) == "run_pedestrian_episode_slots: slots 3 .. 4 are not all in the run's 4 slots");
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
