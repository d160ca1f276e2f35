// What a rank sends of its episodes reads back into equal values.
#include "salsa/rl/record_codec.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

using namespace salsa;

namespace {

// A record with every kind of field set (strings, optionals, vectors, NaN).
EpisodeRecord sample_record() {
  EpisodeRecord r;
  r.episode = 41;
  r.seed = 0x1234567890abcdefull;
  r.robot = "policy";
  r.scenario = "evaluation";
  r.end_state = EndState::collision;
  r.failed_agent = 1;
  r.duration_s = 3.25;
  CeiMetrics m;
  m.threshold = 0.65;
  m.replans = 7;
  m.max_norm_risk_after_1s = 0.5;
  r.cei[0] = m;
  r.min_distance_m = 0.31;
  r.robot_finish_s = kNotApplicable;
  r.wall_s = 0.002;
  RewardTotals t;
  t.progress = 1.5;
  t.collision = -10;
  r.rewards = t;
  r.replan_wall_us = {12.5f, 30.0f};
  return r;
}

// True when the two records hold the same values (NaN equal to NaN).
bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

}  // namespace

TEST_CASE("record_codec: an episode record reads back field by field") {
  const EpisodeRecord r = sample_record();
  mpi::ByteWriter w;
  put_record(w, r);
  mpi::ByteReader in(w.bytes());
  const EpisodeRecord g = get_record(in);
  CHECK(in.at_end());
  CHECK(g.episode == 41);
  CHECK(g.seed == r.seed);
  CHECK(g.robot == "policy");
  CHECK(g.scenario == "evaluation");
  CHECK(g.end_state == EndState::collision);
  CHECK(g.failed_agent == 1);
  CHECK(g.duration_s == 3.25);
  REQUIRE(g.cei[0].has_value());
  CHECK_FALSE(g.cei[1].has_value());
  CHECK(g.cei[0]->threshold == 0.65);
  CHECK(g.cei[0]->replans == 7);
  CHECK(g.min_distance_m == 0.31);
  CHECK(same(g.robot_finish_s, kNotApplicable));
  CHECK(same(g.lateral_distance_at_pass_m, r.lateral_distance_at_pass_m));
  CHECK(g.wall_s == 0.002);
  REQUIRE(g.rewards.has_value());
  CHECK(g.rewards->collision == -10);
  CHECK(g.rewards->total() == r.rewards->total());
  CHECK(g.replan_wall_us == r.replan_wall_us);
  CHECK(g.step_wall_us.empty());
}

TEST_CASE("record_codec: the episode slot codec carries records and traces into the same slots") {
  std::vector<EpisodeRecord> records(3);
  std::vector<std::vector<TraceRow>> traces(3);
  for (int k = 0; k < 3; ++k) {
    records[k] = sample_record();
    records[k].episode = 10 + k;
    TraceRow row;
    row.episode = 10 + k;
    row.step = k;
    row.x = 0.25f * static_cast<float>(k);
    traces[k].assign(static_cast<std::size_t>(k + 1), row);
  }
  for (const bool with_traces : {true, false}) {
    INFO("traces " << with_traces);
    const EpisodeSlotCodec send = episode_slot_codec(records, with_traces ? &traces : nullptr);
    mpi::ByteWriter w;
    send.pack(2, w);  // the slots of one rank, in item order, as distributed_for packs them
    send.pack(0, w);
    std::vector<EpisodeRecord> got(3);
    std::vector<std::vector<TraceRow>> got_traces(3);
    const EpisodeSlotCodec receive = episode_slot_codec(got, with_traces ? &got_traces : nullptr);
    mpi::ByteReader in(w.bytes());
    receive.unpack(2, in);
    receive.unpack(0, in);
    CHECK(in.at_end());
    CHECK(got[2].episode == 12);
    CHECK(got[0].episode == 10);
    CHECK(got[1].episode == 0);  // not sent: untouched
    CHECK(got[2].replan_wall_us == records[2].replan_wall_us);
    CHECK(got[0].robot == "policy");
    if (with_traces) {
      REQUIRE(got_traces[2].size() == 3);
      CHECK(got_traces[2][1].episode == 12);
      CHECK(got_traces[2][1].x == 0.5f);
      REQUIRE(got_traces[0].size() == 1);
      CHECK(got_traces[1].empty());
    } else {
      CHECK(got_traces[2].empty());
    }
  }
}

TEST_CASE("record_codec: a rollout result and a trajectory read back") {
  RolloutResult x;
  x.candidate = 3;
  x.episode = 9;
  x.opponent = Opponent::stationary;
  x.ret = -2.5;
  x.steps = 2;
  x.success = true;
  x.mean_cei_risk = 0.125;
  x.record = sample_record();
  Trajectory t;
  t.steps = 2;
  t.observations = Eigen::MatrixXf::Constant(4, 5, 7.0f);
  t.actions = Eigen::MatrixXf::Constant(2, 5, -1.0f);
  t.rewards = Eigen::VectorXd::Constant(5, 0.5);
  mpi::ByteWriter w;
  put_rollout_result(w, x);
  put_trajectory(w, t);
  mpi::ByteReader in(w.bytes());
  const RolloutResult gx = get_rollout_result(in);
  const Trajectory gt = get_trajectory(in);
  CHECK(in.at_end());
  CHECK(gx.candidate == 3);
  CHECK(gx.episode == 9);
  CHECK(gx.opponent == Opponent::stationary);
  CHECK(gx.ret == -2.5);
  CHECK(gx.success);
  CHECK(gx.mean_cei_risk == 0.125);
  CHECK(gx.record.robot == "policy");
  CHECK(gt.steps == 2);
  CHECK(gt.observations.rows() == 4);
  CHECK(gt.observations.cols() == 5);
  CHECK(gt.observations.leftCols(2) == t.observations.leftCols(2));
  CHECK(gt.observations.col(4).isZero());  // only the filled columns travel
  CHECK(gt.actions.leftCols(2) == t.actions.leftCols(2));
  CHECK(gt.rewards.head(2) == t.rewards.head(2));
}

TEST_CASE("record_codec: a truncated message is refused") {
  mpi::ByteWriter w;
  put_record(w, sample_record());
  std::vector<char> cut(w.bytes().begin(), w.bytes().end() - 3);
  mpi::ByteReader in(cut);
  CHECK_THROWS_WITH_AS(get_record(in), doctest::Contains("MPI message truncated"), std::runtime_error);
}
