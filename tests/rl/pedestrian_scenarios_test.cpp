// Scenario episodes: reproducible from (seed, episode), independent of the
// thread count, with sane metrics.
#include "salsa/rl/pedestrian_scenarios.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "salsa/rl/parallel.hpp"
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

TEST_CASE("parallel_for over episodes gives the same records on 1 and 2 threads") {
  SidewalkParams world;
  CeiParams cei;
  const auto& sc = find_pedestrian_scenario("different_sides");
  auto run = [&](int threads) {
    std::vector<EpisodeRecord> r(4);
    const ParallelSummary s = parallel_for(4, threads, [&](int i) {
      r[i] = run_pedestrian_episode(world, cei, sc, 9, i, nullptr);
    });
    CHECK(s.threads_used == threads);
    return r;
  };
  const auto one = run(1), two = run(2);
  for (int i = 0; i < 4; ++i) {
    CHECK(one[i].duration_s == two[i].duration_s);
    CHECK(one[i].cei[0]->sidestep_input == two[i].cei[0]->sidestep_input);
    CHECK(one[i].min_distance_m == two[i].min_distance_m);
  }
}

TEST_CASE("parallel_for rethrows the first error after the loop") {
  CHECK_THROWS_WITH(parallel_for(8, 2, [](int i) {
                      if (i == 3) throw std::runtime_error("episode 3 broke");
                    }),
                    "episode 3 broke");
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
