#include "salsa/rl/record_codec.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace salsa {

namespace {

static_assert(std::is_trivially_copyable_v<std::array<std::optional<CeiMetrics>, 2>>);
static_assert(std::is_trivially_copyable_v<std::optional<RewardTotals>>);
static_assert(std::is_trivially_copyable_v<TraceRow>);

// A matrix's sizes and its first `cols` columns.
void put_columns(mpi::ByteWriter& w, const Eigen::MatrixXf& m, Eigen::Index cols) {
  w.put<std::int64_t>(m.rows());
  w.put<std::int64_t>(m.cols());
  w.put_array(m.data(), static_cast<std::size_t>(m.rows() * cols));
}

// The matrix put_columns wrote, zero beyond its first `cols` columns.
void get_columns(mpi::ByteReader& r, Eigen::MatrixXf& m, Eigen::Index cols) {
  const auto rows = r.get<std::int64_t>(), all = r.get<std::int64_t>();
  if (rows < 0 || all < cols)
    throw std::runtime_error("MPI message corrupt: a trajectory of " + std::to_string(rows) + " x " +
                             std::to_string(all) + " with " + std::to_string(cols) + " filled columns");
  m.setZero(rows, all);
  r.get_array(m.data(), static_cast<std::size_t>(rows * cols));
}

// A vector's size and its first `n` entries.
void put_head(mpi::ByteWriter& w, const Eigen::VectorXd& v, Eigen::Index n) {
  w.put<std::int64_t>(v.size());
  w.put_array(v.data(), static_cast<std::size_t>(n));
}

// The vector put_head wrote, zero beyond its first `n` entries.
void get_head(mpi::ByteReader& r, Eigen::VectorXd& v, Eigen::Index n) {
  const auto size = r.get<std::int64_t>();
  if (size < n)
    throw std::runtime_error("MPI message corrupt: a reward vector of " + std::to_string(size) + " with " +
                             std::to_string(n) + " filled entries");
  v.setZero(size);
  r.get_array(v.data(), static_cast<std::size_t>(n));
}

}  // namespace

void put_record(mpi::ByteWriter& w, const EpisodeRecord& r) {
  w.put(r.episode);
  w.put(r.seed);
  w.put_string(r.robot);
  w.put_string(r.scenario);
  w.put(r.end_state);
  w.put(r.failed_agent);
  w.put(r.duration_s);
  w.put(r.cei);
  w.put(r.min_distance_m);
  w.put(r.lateral_distance_at_pass_m);
  w.put(r.lateral_difference_at_pass_m);
  w.put(r.robot_finish_s);
  w.put(r.wall_s);
  w.put(r.rewards);
  w.put_vector(r.replan_wall_us);
  w.put_vector(r.step_wall_us);
}

EpisodeRecord get_record(mpi::ByteReader& r) {
  EpisodeRecord e;
  e.episode = r.get<int>();
  e.seed = r.get<std::uint64_t>();
  e.robot = r.get_string();
  e.scenario = r.get_string();
  e.end_state = r.get<EndState>();
  e.failed_agent = r.get<int>();
  e.duration_s = r.get<double>();
  e.cei = r.get<decltype(e.cei)>();
  e.min_distance_m = r.get<double>();
  e.lateral_distance_at_pass_m = r.get<double>();
  e.lateral_difference_at_pass_m = r.get<double>();
  e.robot_finish_s = r.get<double>();
  e.wall_s = r.get<double>();
  e.rewards = r.get<decltype(e.rewards)>();
  e.replan_wall_us = r.get_vector<float>();
  e.step_wall_us = r.get_vector<float>();
  return e;
}

EpisodeSlotCodec episode_slot_codec(std::vector<EpisodeRecord>& records,
                                    std::vector<std::vector<TraceRow>>* traces) {
  EpisodeSlotCodec c;
  c.pack = [&records, traces](int k, mpi::ByteWriter& w) {
    put_record(w, records[k]);
    if (traces != nullptr) w.put_vector((*traces)[k]);
  };
  c.unpack = [&records, traces](int k, mpi::ByteReader& r) {
    records[k] = get_record(r);
    if (traces != nullptr) (*traces)[k] = r.get_vector<TraceRow>();
  };
  return c;
}

void put_rollout_result(mpi::ByteWriter& w, const RolloutResult& r) {
  w.put(r.candidate);
  w.put(r.episode);
  w.put(r.opponent);
  w.put(r.ret);
  w.put(r.steps);
  w.put(r.success);
  w.put(r.mean_cei_risk);
  put_record(w, r.record);
}

RolloutResult get_rollout_result(mpi::ByteReader& r) {
  RolloutResult x;
  x.candidate = r.get<int>();
  x.episode = r.get<int>();
  x.opponent = r.get<Opponent>();
  x.ret = r.get<double>();
  x.steps = r.get<int>();
  x.success = r.get<bool>();
  x.mean_cei_risk = r.get<double>();
  x.record = get_record(r);
  return x;
}

void put_trajectory(mpi::ByteWriter& w, const Trajectory& t) {
  w.put(t.steps);
  put_columns(w, t.observations, t.steps);
  put_columns(w, t.actions, t.steps);
  put_head(w, t.rewards, t.steps);
}

Trajectory get_trajectory(mpi::ByteReader& r) {
  Trajectory t;
  t.steps = r.get<int>();
  if (t.steps < 0)
    throw std::runtime_error("MPI message corrupt: a trajectory of " + std::to_string(t.steps) + " steps");
  get_columns(r, t.observations, t.steps);
  get_columns(r, t.actions, t.steps);
  get_head(r, t.rewards, t.steps);
  return t;
}

}  // namespace salsa
