// What a rank sends of the episodes it ran (rl/distributed.hpp): episode
// records, traces, rollout results and trajectories as bytes, read back into
// equal values on the other ranks (every rank runs the same binary).
#pragma once

#include <functional>
#include <vector>

#include "salsa/core/mpi.hpp"
#include "salsa/rl/episode_record.hpp"
#include "salsa/rl/rollout.hpp"

namespace salsa {

// One episode record, every field (the wall times included).
void put_record(mpi::ByteWriter& w, const EpisodeRecord& r);
// The record put_record wrote.
EpisodeRecord get_record(mpi::ByteReader& r);

// What distributed_for (rl/distributed.hpp) sends of an episode slot: pack(k, w)
// writes records[k] and, when traces are given, (*traces)[k]; unpack(k, r)
// reads them back into the same slots. The two vectors must outlive it and
// hold the slots already; both sides pass traces or neither (one binary).
struct EpisodeSlotCodec {
  std::function<void(int, mpi::ByteWriter&)> pack;
  std::function<void(int, mpi::ByteReader&)> unpack;
};

// The codec of the episode slots `records` and (optional) `traces`.
EpisodeSlotCodec episode_slot_codec(std::vector<EpisodeRecord>& records,
                                    std::vector<std::vector<TraceRow>>* traces);

// One rollout result, its record included.
void put_rollout_result(mpi::ByteWriter& w, const RolloutResult& r);
// The result put_rollout_result wrote.
RolloutResult get_rollout_result(mpi::ByteReader& r);

// One trajectory: its `steps` filled columns (the rest are zero on reading,
// with the same matrix sizes).
void put_trajectory(mpi::ByteWriter& w, const Trajectory& t);
// The trajectory put_trajectory wrote.
Trajectory get_trajectory(mpi::ByteReader& r);

}  // namespace salsa
