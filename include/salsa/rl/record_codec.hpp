// What a rank sends of the episodes it ran (rl/distributed.hpp): episode
// records, traces, rollout results and trajectories as bytes, read back into
// equal values on the other ranks (every rank runs the same binary).
#pragma once

#include <vector>

#include "salsa/core/mpi.hpp"
#include "salsa/rl/episode_record.hpp"
#include "salsa/rl/rollout.hpp"

namespace salsa {

// One episode record, every field (the wall times included).
void put_record(mpi::ByteWriter& w, const EpisodeRecord& r);
// The record put_record wrote.
EpisodeRecord get_record(mpi::ByteReader& r);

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
