#include "salsa/rl/distributed.hpp"
#include "salsa/core/clock.hpp"

#include <chrono>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

namespace salsa {

namespace {

// Throws (or exits) when the test switch SALSA_MPI_FAIL_RANK names this rank
// and this is the loop it names (SALSA_MPI_FAIL_AT, default the first).
void maybe_fail_on_purpose(std::uint64_t loop) {
  const char* who = std::getenv("SALSA_MPI_FAIL_RANK");
  if (who == nullptr || std::atoi(who) != mpi::rank()) return;
  const char* at = std::getenv("SALSA_MPI_FAIL_AT");
  const long long n = at != nullptr ? std::atoll(at) : 1;
  if (static_cast<long long>(loop) != n) return;
  const char* mode = std::getenv("SALSA_MPI_FAIL_MODE");
  if (mode != nullptr && std::string(mode) == "exit") std::_Exit(3);
  throw std::runtime_error("SALSA_MPI_FAIL_RANK=" + std::string(who) + ": rank " +
                           std::to_string(mpi::rank()) + " fails on purpose in distributed loop " +
                           std::to_string(loop) + " (a test switch)");
}

// This rank's items, packed in item order.
std::vector<char> pack_mine(int count, int rank, int ranks,
                            const std::function<void(int, mpi::ByteWriter&)>& pack) {
  mpi::ByteWriter w;
  for (int i = rank; i < count; i += ranks) pack(i, w);
  return std::move(w.bytes());
}

}  // namespace

ParallelSummary distributed_for(int count, int threads, const std::function<void(int)>& body,
                                const std::function<void(int, mpi::ByteWriter&)>& pack,
                                const std::function<void(int, mpi::ByteReader&)>& unpack,
                                const std::function<void(int)>& progress) {
  const std::uint64_t loop = mpi::count_loop();
  const int ranks = mpi::size();
  if (ranks == 1) {
    maybe_fail_on_purpose(loop);
    return parallel_for(count, threads, body, progress);
  }
  const int rank = mpi::rank();
  const int mine = count > rank ? (count - rank + ranks - 1) / ranks : 0;
  ParallelSummary summary;
  try {
    maybe_fail_on_purpose(loop);
    summary = parallel_for(
        mine, threads, [&](int k) { body(rank + k * ranks); }, progress);
  } catch (const std::exception& e) {
    mpi::fail_job("salsa: rank " + std::to_string(rank) + " of " + std::to_string(ranks) +
                      " failed: " + e.what() + "; ending the job",
                  1);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::vector<char>> all = mpi::all_gather(pack_mine(count, rank, ranks, pack));
  for (int r = 0; r < ranks; ++r) {
    if (r == rank) continue;
    mpi::ByteReader reader(all[r]);
    for (int i = r; i < count; i += ranks) unpack(i, reader);
    if (!reader.at_end())
      throw std::runtime_error("MPI: the results of rank " + std::to_string(r) + " have " +
                               "bytes left over after their items; the ranks run different binaries?");
  }
  summary.wall_s += seconds_since(t0);
  if (progress) progress(count);
  return summary;
}

void refuse_on_ranks(bool refused, const std::string& what) {
  if (refused && mpi::size() > 1)
    throw std::invalid_argument(what + " is not supported under mpirun with more than one rank yet (" +
                                std::to_string(mpi::size()) + " ranks); run it in one process");
}

}  // namespace salsa
