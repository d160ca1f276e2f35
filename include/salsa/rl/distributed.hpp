// The parallel loop over MPI ranks (DESIGN: every command runs unchanged under
// `mpirun -np R`): items are dealt to the ranks round-robin, each rank runs its
// own on its OpenMP threads (parallel_for), and then every rank receives the
// results of the others, so that each holds the slots one process would have
// filled. The items' results depend only on their index (seeding.hpp), so the
// bytes of every output are those of one process, whatever R.
//
// A rank whose item throws while R > 1 ends the whole job (mpi::fail_job) with
// a message naming the rank and the error: the other ranks cannot go on
// without its results, and waiting for them would hang. With one rank the
// exception is rethrown as parallel_for does.
#pragma once

#include <functional>
#include <string>

#include "salsa/core/mpi.hpp"
#include "salsa/rl/parallel.hpp"

namespace salsa {

// The rank that runs item i of a distributed loop over `ranks` ranks.
inline int item_rank(int i, int ranks) { return i % ranks; }

// Runs body(i) for the items i in [0, count) of this rank (item_rank) on
// `threads` threads; then pack(i, writer) serialises each of them and every
// rank calls unpack(i, reader) for each item of the other ranks, in item order.
// With one rank it is parallel_for(count, threads, body, progress) (pack and
// unpack are not called). `progress(done)` counts this rank's items, then the
// whole count once the results are in.
//
// Test-only switch: SALSA_MPI_FAIL_RANK=K makes rank K fail in its N-th
// distributed loop (SALSA_MPI_FAIL_AT=N, default 1): it throws, or with
// SALSA_MPI_FAIL_MODE=exit it dies at once without a word (std::_Exit(3)).
ParallelSummary distributed_for(int count, int threads, const std::function<void(int)>& body,
                                const std::function<void(int, mpi::ByteWriter&)>& pack,
                                const std::function<void(int, mpi::ByteReader&)>& unpack,
                                const std::function<void(int)>& progress = {});

// Throws std::invalid_argument "WHAT is not supported under mpirun with more
// than one rank yet; run it in one process" when `refused` and R > 1.
void refuse_on_ranks(bool refused, const std::string& what);

}  // namespace salsa
