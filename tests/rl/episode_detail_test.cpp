// The detailed trace (--trace-detail): it changes nothing in the episode, its
// rows are traces.csv's, its plan is the path the agent then walks, its flags
// count the replans and failures of the record, and the parallel runners fill
// the requested slots the same on 1 and 2 threads.
#include "salsa/rl/episode_detail.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "salsa/rl/pedestrian_scenarios.hpp"
#include "salsa/rl/robot_episodes.hpp"
#include "salsa/rl/robot_registry.hpp"
#include "test_util.hpp"

using namespace salsa;

namespace {

bool same_row(const TraceRow& a, const TraceRow& b) { return std::memcmp(&a, &b, sizeof(TraceRow)) == 0; }

// Field-by-field equality of two records' CSV metrics (wall times excepted).
void check_same_record(const EpisodeRecord& a, const EpisodeRecord& b) {
  CHECK(a.end_state == b.end_state);
  CHECK(a.duration_s == b.duration_s);
  CHECK(a.min_distance_m == b.min_distance_m);
  for (int i = 0; i < 2; ++i) {
    REQUIRE(a.cei[i].has_value() == b.cei[i].has_value());
    if (!a.cei[i]) continue;
    CHECK(a.cei[i]->max_norm_risk == b.cei[i]->max_norm_risk);
    CHECK(a.cei[i]->steer_input == b.cei[i]->steer_input);
    CHECK(a.cei[i]->replans == b.cei[i]->replans);
    CHECK(a.cei[i]->switches == b.cei[i]->switches);
  }
}

// Replans, failed solves and solves flagged over a CEI agent's steps.
struct FlagCounts {
  int replans = 0, failures = 0, solves = 0;
};
FlagCounts count_flags(const std::vector<DetailStep>& steps, int agent) {
  FlagCounts c;
  for (const DetailStep& s : steps) {
    if (!s.agents[agent].cei) continue;
    const std::uint8_t f = s.agents[agent].cei->flags;
    c.replans += (f & kDetailReplanned) != 0;
    c.failures += (f & kDetailSolveFailed) != 0;
    c.solves += (f & kDetailSolved) != 0;
  }
  return c;
}

}  // namespace

TEST_CASE("recording the detailed trace changes no record and no trace row of a scenario episode") {
  SidewalkParams world;
  CeiParams cei;
  const auto& sc = find_pedestrian_scenario("symmetric");
  std::vector<TraceRow> plain, with;
  std::vector<DetailStep> detail;
  const EpisodeRecord a = run_pedestrian_episode(world, cei, sc, 4, 1, &plain);
  const EpisodeRecord b = run_pedestrian_episode(world, cei, sc, 4, 1, &with, &detail);
  check_same_record(a, b);
  REQUIRE(plain.size() == with.size());
  for (std::size_t i = 0; i < plain.size(); ++i) CHECK(same_row(plain[i], with[i]));
  // One detail step per simulated step; its rows are the trace's rows of that step.
  REQUIRE(detail.size() == static_cast<std::size_t>(std::lround(a.duration_s / world.dt_s)));
  std::size_t row = 0;
  for (const DetailStep& s : detail)
    for (const AgentDetail& ag : s.agents)
      if (ag.moved) CHECK(same_row(ag.row, with[row++]));
  CHECK(row == with.size());
}

TEST_CASE(
    "the detailed plan is the path the CEI agent walks next, and risk is its collision plus side part") {
  SidewalkParams world;
  CeiParams cei;
  const auto& sc = find_pedestrian_scenario("different_belief_bias");
  std::vector<DetailStep> detail;
  const EpisodeRecord r = run_pedestrian_episode(world, cei, sc, 2, 0, nullptr, &detail);
  const int p = cei.plan_rows(world.dt_s), n = cei.belief_points();
  REQUIRE(detail.size() > 20);
  for (int agent = 0; agent < 2; ++agent) {
    for (std::size_t k = 0; k + 1 < detail.size(); ++k) {
      const AgentDetail& now = detail[k].agents[agent];
      const AgentDetail& next = detail[k + 1].agents[agent];
      if (!now.moved || !next.moved) continue;
      REQUIRE(now.cei.has_value());
      REQUIRE(now.cei->plan.size() == static_cast<std::size_t>(2 * p));
      REQUIRE(now.cei->belief.size() == static_cast<std::size_t>(kBeliefPointFields * n));
      // Row 0 of the plan is applied: its first rolled-out position is where the agent is next.
      CHECK(now.cei->plan[0] == doctest::Approx(next.row.x).epsilon(1e-5));
      CHECK(now.cei->plan[1] == doctest::Approx(next.row.y).epsilon(1e-5));
      const RiskEvaluation& rb = now.cei->risk_before;
      CHECK(rb.risk == doctest::Approx(rb.collision_part + rb.side_part));
      CHECK(rb.argmax >= 0);
      CHECK(rb.argmax < n);
      CHECK(now.row.risk_before == static_cast<float>(rb.risk));
      // The keep-heading component's sd is 0.5 t_k^2 a_e / 3 at belief point k (MODEL 3.2).
      const double t_last = n / cei.planning_frequency_hz;
      CHECK(now.cei->belief[(n - 1) * kBeliefPointFields + 5] ==
            doctest::Approx(0.5 * t_last * t_last * cei.expected_lateral_acc / 3));
    }
    const FlagCounts c = count_flags(detail, agent);
    CHECK(c.replans == r.cei[agent]->replans);
    CHECK(c.failures == r.cei[agent]->solver_failures);
    CHECK(c.solves == r.cei[agent]->replans + 1);  // + the first plan
    REQUIRE(detail[0].agents[agent].cei.has_value());
    CHECK((detail[0].agents[agent].cei->flags & kDetailSolved) != 0);
  }
}

TEST_CASE(
    "robot episodes: the detail of the requested slots, the same on 1 and 2 threads and as a single run") {
  const EnvParams p = evaluation_env_params();
  const RobotDriver sf = make_robot_driver("social-forces", {});
  auto run = [&](int threads) {
    std::vector<EpisodeDetail> out;
    run_robot_episodes(p, sf, Opponent::cei, 6, 0, 4, threads, "evaluation", nullptr, {}, nullptr,
                       DetailRequest{{3, 1}, &out});
    return out;
  };
  const auto one = run(1), two = run(2);
  REQUIRE(one.size() == 2);
  CHECK(one[0].slot == 3);
  CHECK(one[1].slot == 1);
  CHECK(one[0].kinds == std::array<std::string, 2>{"cei", "social-forces"});
  std::vector<DetailStep> single;
  run_robot_episode(p, {6, 3, Opponent::cei, RobotKind::social_forces}, sf, "evaluation", nullptr, &single);
  REQUIRE(one[0].steps.size() == single.size());
  REQUIRE(two[0].steps.size() == single.size());
  for (std::size_t k = 0; k < single.size(); ++k)
    for (int a = 0; a < 2; ++a) {
      CHECK(same_row(one[0].steps[k].agents[a].row, single[k].agents[a].row));
      CHECK(same_row(two[0].steps[k].agents[a].row, single[k].agents[a].row));
      CHECK(one[0].steps[k].agents[a].cei.has_value() == (a == 0 && single[k].agents[0].moved));
      if (a == 0 && single[k].agents[0].moved) {
        CHECK(two[0].steps[k].agents[0].cei->plan == single[k].agents[0].cei->plan);
        CHECK(two[0].steps[k].agents[0].cei->belief == single[k].agents[0].cei->belief);
      }
    }
  CHECK(one[1].steps.size() != single.size());  // another episode (the check above can fail)
}

TEST_CASE("prepare_detail maps slots to entries and refuses a slot out of range or listed twice") {
  std::vector<EpisodeDetail> out;
  const std::vector<int> entry = prepare_detail({{2, 0}, &out}, 3);
  CHECK(entry == std::vector<int>{1, -1, 0});
  REQUIRE(out.size() == 2);
  CHECK(out[0].slot == 2);
  CHECK(prepare_detail({{5}, nullptr}, 2) == std::vector<int>{-1, -1});  // no output: nothing recorded
  CHECK(test::error_of([&] {
          prepare_detail({{3}, &out}, 3);
        }) == "detailed trace: slot 3 is not in the run's 3 episodes");
  CHECK(test::error_of([&] {
          prepare_detail({{1, 1}, &out}, 3);
        }) == "detailed trace: slot 1 is listed twice");
}

TEST_CASE("check_detail_slots names the first slot out of range or listed twice, in request order") {
  CHECK_NOTHROW(check_detail_slots({4, 0, 2}, 5));
  CHECK_NOTHROW(check_detail_slots({}, 0));
  CHECK(test::error_of([] {
          check_detail_slots({2, -1}, 5);
        }) == "detailed trace: slot -1 is not in the run's 5 episodes");
  CHECK(test::error_of([] { check_detail_slots({2, 2, 9}, 5); }) == "detailed trace: slot 2 is listed twice");
  CHECK(test::error_of([] {
          check_detail_slots({9, 2, 2}, 5);
        }) == "detailed trace: slot 9 is not in the run's 5 episodes");
}

TEST_CASE("detail_kinds names both agents of a spec") {
  CHECK(detail_kinds({1, 0, Opponent::cei, RobotKind::bicycle}) ==
        std::array<std::string, 2>{"cei", "bicycle"});
  CHECK(detail_kinds({1, 0, Opponent::stationary, RobotKind::social_forces}) ==
        std::array<std::string, 2>{"stationary", "social-forces"});
  CHECK(detail_kinds({1, 0, Opponent::none, RobotKind::cei_pedestrian}) ==
        std::array<std::string, 2>{"none", "cei"});
}
