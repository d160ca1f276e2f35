// Robot episodes for evaluation: one episode's record and trace, the parallel
// runner's slots, offsets, traces, progress and thread independence.
#include "salsa/rl/robot_episodes.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <cmath>

#include "salsa/rl/robot_registry.hpp"
#include "salsa/rl/seeding.hpp"

using namespace salsa;

namespace {

// A bicycle driven by a constant action; counts the decision rules it makes.
RobotDriver constant_driver(BicycleInput u, std::atomic<int>* made) {
  RobotDriver d;
  d.name = "constant";
  d.kind = RobotKind::bicycle;
  d.make_policy = [u, made]() -> RobotPolicy {
    if (made != nullptr) made->fetch_add(1);
    return [u](const float*) { return u; };
  };
  return d;
}

}  // namespace

TEST_CASE("one social-forces episode: its record names the robot and the scenario, its trace both agents") {
  const EnvParams p = evaluation_env_params();
  const RobotDriver sf = make_robot_driver("social-forces", {});
  EpisodeSpec spec{3, 2, Opponent::cei, RobotKind::social_forces};
  std::vector<TraceRow> trace;
  const EpisodeRecord r = run_robot_episode(p, spec, sf, "evaluation", &trace);
  CHECK(r.robot == "social-forces");
  CHECK(r.scenario == "evaluation");
  CHECK(r.episode == 2);
  CHECK(r.seed == episode_seed(3, 2));
  CHECK(r.end_state == EndState::finished);
  REQUIRE(r.cei[0]);
  CHECK_FALSE(r.cei[1]);
  REQUIRE(r.rewards);
  CHECK(r.wall_s > 0.0);
  REQUIRE(trace.size() > 2);
  CHECK(trace[0].episode == 2);
  CHECK(trace[0].agent == 0);
  CHECK(trace[1].agent == 1);
  CHECK(trace.back().t_s > 5.0f);
  CHECK(r.duration_s == doctest::Approx(trace.back().t_s + p.world.dt_s).epsilon(1e-6));
}

TEST_CASE("a policy-driven robot gets a fresh decision rule per episode and follows it") {
  const EnvParams p = evaluation_env_params();
  std::atomic<int> made{0};
  const RobotDriver straight = constant_driver({0.0, 0.0}, &made);
  const RobotDriver left = constant_driver({0.0, 1.0}, nullptr);
  const auto a = run_robot_episodes(p, straight, Opponent::cei, 2, 0, 3, 2, "evaluation", nullptr);
  CHECK(made.load() == 3);
  const auto b = run_robot_episodes(p, left, Opponent::cei, 2, 0, 3, 2, "evaluation", nullptr);
  for (int k = 0; k < 3; ++k) {
    CHECK(a[k].robot == "constant");
    CHECK(a[k].rewards->total() != b[k].rewards->total());  // another action, another episode
  }
}

TEST_CASE("run_robot_episodes: slot k is episode first_index + k, the same as a single run") {
  const EnvParams p = evaluation_env_params();
  const RobotDriver sf = make_robot_driver("social-forces", {});
  std::vector<std::vector<TraceRow>> traces;
  std::vector<int> progress;
  ParallelSummary summary;
  const auto recs = run_robot_episodes(
      p, sf, Opponent::stationary, 7, 10, 3, 2, "eval", &traces, [&](int done) { progress.push_back(done); },
      &summary);
  REQUIRE(recs.size() == 3);
  REQUIRE(traces.size() == 3);
  CHECK(progress == std::vector<int>{1, 2, 3});
  CHECK(summary.threads_given == 2);
  CHECK(summary.threads_used == 2);
  for (int k = 0; k < 3; ++k) {
    CHECK(recs[k].episode == 10 + k);
    CHECK(traces[k].front().episode == 10 + k);
    std::vector<TraceRow> single_trace;
    const EpisodeRecord single = run_robot_episode(
        p, {7, 10 + k, Opponent::stationary, RobotKind::social_forces}, sf, "eval", &single_trace);
    CHECK(single.duration_s == recs[k].duration_s);
    CHECK(single.rewards->total() == recs[k].rewards->total());
    CHECK(single_trace.size() == traces[k].size());
    CHECK_FALSE(recs[k].cei[0]);  // a stationary pedestrian is no CEI agent
  }
}

TEST_CASE("run_robot_episodes gives identical records and traces on 1 and 2 threads") {
  const EnvParams p = evaluation_env_params();
  const RobotDriver d = constant_driver({0.2, -0.1}, nullptr);
  std::vector<std::vector<TraceRow>> t1, t2;
  const auto one = run_robot_episodes(p, d, Opponent::cei, 5, 0, 4, 1, "evaluation", &t1);
  const auto two = run_robot_episodes(p, d, Opponent::cei, 5, 0, 4, 2, "evaluation", &t2);
  for (int k = 0; k < 4; ++k) {
    CHECK(one[k].end_state == two[k].end_state);
    CHECK(one[k].duration_s == two[k].duration_s);
    CHECK(one[k].rewards->total() == two[k].rewards->total());
    CHECK(one[k].cei[0]->max_norm_risk == two[k].cei[0]->max_norm_risk);
    REQUIRE(t1[k].size() == t2[k].size());
    CHECK(t1[k].back().x == t2[k].back().x);
  }
}
