// A run in chunks: the chunk boundaries, the detail slots translated per chunk,
// the progress count of the whole run, the refusals before the first episode,
// and records, traces and detailed traces equal to one unchunked run's.
#include "salsa/rl/episode_chunks.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <utility>

#include "salsa/rl/pedestrian_scenarios.hpp"
#include "salsa/rl/robot_episodes.hpp"
#include "salsa/rl/robot_registry.hpp"
#include "test_util.hpp"

using namespace salsa;

namespace {

// What a fake runner was asked: (first, count) and the chunk's detail slots.
struct RunnerCall {
  int first = 0, count = 0;
  std::vector<int> detail_slots;
};

// A runner that runs no episode: slot k's record has episode first + k, its trace
// one row naming the slot, and each requested detail one step.
EpisodeRangeRunner fake_runner(std::vector<RunnerCall>* calls) {
  return [calls](int first, int count, std::vector<std::vector<TraceRow>>* traces,
                 const std::function<void(int)>& progress, ParallelSummary* summary,
                 const DetailRequest& detail) {
    calls->push_back({first, count, detail.slots});
    std::vector<EpisodeRecord> records(count);
    const std::vector<int> entry = prepare_detail(detail, count);
    if (traces != nullptr) traces->assign(count, {});
    for (int k = 0; k < count; ++k) {
      records[k].episode = first + k;
      if (traces != nullptr) (*traces)[k].push_back(TraceRow{first + k});
      if (entry[k] >= 0) (*detail.out)[entry[k]].steps.resize(static_cast<std::size_t>(first + k));
      if (progress) progress(k + 1);
    }
    *summary = {2, 2, 0.5};
    return records;
  };
}

bool same_row(const TraceRow& a, const TraceRow& b) { return std::memcmp(&a, &b, sizeof(TraceRow)) == 0; }

// The CSV metrics of two records are equal (wall times excepted).
void check_same_record(const EpisodeRecord& a, const EpisodeRecord& b) {
  CHECK(a.episode == b.episode);
  CHECK(a.seed == b.seed);
  CHECK(a.scenario == b.scenario);
  CHECK(a.end_state == b.end_state);
  CHECK(a.duration_s == b.duration_s);
  CHECK(a.min_distance_m == b.min_distance_m);
  REQUIRE(a.cei[0].has_value() == b.cei[0].has_value());
  if (a.cei[0]) CHECK(a.cei[0]->steer_input == b.cei[0]->steer_input);
}

}  // namespace

TEST_CASE("run_in_chunks: fixed chunks in slot order, detail slots per chunk, progress over the run") {
  std::vector<RunnerCall> calls;
  std::vector<int> firsts, progress;
  std::vector<EpisodeRecord> seen;
  std::vector<EpisodeDetail> details;
  const ParallelSummary s = run_in_chunks(
      10, 3, true, DetailRequest{{7, 1, 9}, &details}, fake_runner(&calls),
      [&](EpisodeChunk& c) {
        firsts.push_back(c.first);
        REQUIRE(c.traces.size() == c.records.size());
        for (std::size_t k = 0; k < c.records.size(); ++k) {
          CHECK(c.traces[k].front().episode == c.first + static_cast<int>(k));
          seen.push_back(c.records[k]);
        }
      },
      [&](int done) { progress.push_back(done); });
  REQUIRE(calls.size() == 4);
  CHECK(firsts == std::vector<int>{0, 3, 6, 9});
  CHECK(calls[3].count == 1);  // 10 = 3 + 3 + 3 + 1
  CHECK(calls[0].detail_slots == std::vector<int>{1});
  CHECK(calls[1].detail_slots.empty());
  CHECK(calls[2].detail_slots == std::vector<int>{1});  // run slot 7
  CHECK(calls[3].detail_slots == std::vector<int>{0});  // run slot 9
  REQUIRE(seen.size() == 10);
  for (int k = 0; k < 10; ++k) CHECK(seen[k].episode == k);
  REQUIRE(details.size() == 3);  // in request order, run slots
  CHECK(details[0].slot == 7);
  CHECK(details[0].steps.size() == 7);
  CHECK(details[1].slot == 1);
  CHECK(details[1].steps.size() == 1);
  CHECK(details[2].slot == 9);
  CHECK(progress.size() == 10);
  CHECK(std::is_sorted(progress.begin(), progress.end()));
  CHECK(progress.back() == 10);
  CHECK(s.threads_used == 2);
  CHECK(s.wall_s == doctest::Approx(2.0));  // four loops of 0.5 s
}

TEST_CASE("run_in_chunks: no traces, a chunk above the total, and no chunk for no episode") {
  std::vector<RunnerCall> calls;
  int chunks = 0;
  run_in_chunks(5, kEpisodeChunk, false, {}, fake_runner(&calls), [&](EpisodeChunk& c) {
    ++chunks;
    CHECK(c.traces.empty());
    CHECK(c.records.size() == 5);
  });
  CHECK(chunks == 1);
  run_in_chunks(0, 3, true, {}, fake_runner(&calls), [&](EpisodeChunk&) { ++chunks; });
  CHECK(chunks == 1);
  CHECK(calls.size() == 1);
}

TEST_CASE("run_in_chunks refuses a bad chunk, total or detail slot before the first episode") {
  std::vector<RunnerCall> calls;
  std::vector<EpisodeDetail> out;
  auto none = [](EpisodeChunk&) {};
  CHECK(test::error_of([&] { run_in_chunks(4, 0, false, {}, fake_runner(&calls), none); }) ==
        "run_in_chunks: a chunk of 0 episodes; give at least 1");
  CHECK(test::error_of([&] { run_in_chunks(-1, 3, false, {}, fake_runner(&calls), none); }) ==
        "run_in_chunks: -1 episodes");
  CHECK(test::error_of([&] {
          run_in_chunks(4, 3, false, {{4}, &out}, fake_runner(&calls), none);
        }) == "detailed trace: slot 4 is not in the run's 4 episodes");
  CHECK(test::error_of([&] {
          run_in_chunks(4, 3, false, {{3, 3}, &out}, fake_runner(&calls), none);
        }) == "detailed trace: slot 3 is listed twice");
  CHECK(calls.empty());
  // A runner that returns other than one record per slot is a programming error, named.
  const EpisodeRangeRunner short_runner =
      [](int, int count, std::vector<std::vector<TraceRow>>*, const std::function<void(int)>&,
         ParallelSummary*, const DetailRequest&) { return std::vector<EpisodeRecord>(count - 1); };
  CHECK(
      test::message_of<std::logic_error>([&] { run_in_chunks(4, 3, false, {}, short_runner, none); }) ==
      "run_in_chunks: the runner of 3 slots from 0 returned 2 records, 0 traces and 0 of 0 detailed traces");
}

TEST_CASE("run_in_chunks over run_robot_episodes: the records, traces and details of one run, any chunk") {
  const EnvParams p = evaluation_env_params();
  const RobotDriver sf = make_robot_driver("social-forces", {});
  std::vector<std::vector<TraceRow>> whole_traces;
  std::vector<EpisodeDetail> whole_details;
  const std::vector<EpisodeRecord> whole = run_robot_episodes(
      p, sf, Opponent::cei, 4, 0, 5, 1, "evaluation", &whole_traces, {}, nullptr, {{4, 1}, &whole_details});
  for (const int chunk : {2, 5}) {
    for (const int threads : {1, 2}) {
      INFO("chunk " << chunk << ", threads " << threads);
      std::vector<EpisodeRecord> records;
      std::vector<std::vector<TraceRow>> traces;
      std::vector<EpisodeDetail> details;
      run_in_chunks(
          5, chunk, true, {{4, 1}, &details},
          [&](int first, int count, std::vector<std::vector<TraceRow>>* t,
              const std::function<void(int)>& done, ParallelSummary* s, const DetailRequest& d) {
            return run_robot_episodes(p, sf, Opponent::cei, 4, first, count, threads, "evaluation", t, done,
                                      s, d);
          },
          [&](EpisodeChunk& c) {
            for (std::size_t k = 0; k < c.records.size(); ++k) {
              records.push_back(std::move(c.records[k]));
              traces.push_back(std::move(c.traces[k]));
            }
          });
      REQUIRE(records.size() == 5);
      for (int k = 0; k < 5; ++k) {
        check_same_record(records[k], whole[k]);
        REQUIRE(traces[k].size() == whole_traces[k].size());
        for (std::size_t i = 0; i < traces[k].size(); ++i) CHECK(same_row(traces[k][i], whole_traces[k][i]));
      }
      REQUIRE(details.size() == 2);
      for (int i = 0; i < 2; ++i) {
        CHECK(details[i].slot == whole_details[i].slot);
        CHECK(details[i].kinds == whole_details[i].kinds);
        REQUIRE(details[i].steps.size() == whole_details[i].steps.size());
        CHECK(same_row(details[i].steps.back().agents[0].row, whole_details[i].steps.back().agents[0].row));
      }
    }
  }
}

TEST_CASE("run_in_chunks over run_pedestrian_episode_slots: the records of run_pedestrian_episodes") {
  SidewalkParams world;
  CeiParams cei;
  const std::vector<PedestrianScenario> scenarios = {find_pedestrian_scenario("symmetric"),
                                                     find_pedestrian_scenario("different_sides")};
  const auto whole = run_pedestrian_episodes(world, cei, scenarios, 2, 7, 1, nullptr);
  std::vector<EpisodeRecord> records;
  run_in_chunks(
      4, 3, false, {},
      [&](int first, int count, std::vector<std::vector<TraceRow>>* t, const std::function<void(int)>& done,
          ParallelSummary* s, const DetailRequest& d) {
        return run_pedestrian_episode_slots(world, cei, scenarios, 2, 7, first, count, 2, t, done, s, d);
      },
      [&](EpisodeChunk& c) {
        for (EpisodeRecord& r : c.records) records.push_back(std::move(r));
      });
  REQUIRE(records.size() == 4);
  for (int k = 0; k < 4; ++k) check_same_record(records[k], whole[k]);
}

TEST_CASE("drop_wall_samples frees the solver timings and keeps every other field") {
  EpisodeRecord r;
  r.episode = 3;
  r.scenario = "different_risk_thresholds";
  r.replan_wall_us.assign(1000, 1.0f);
  r.step_wall_us.assign(500, 2.0f);
  drop_wall_samples(r);
  CHECK(r.replan_wall_us.capacity() == 0);
  CHECK(r.step_wall_us.capacity() == 0);
  CHECK(r.episode == 3);
  CHECK(r.scenario == "different_risk_thresholds");
}
