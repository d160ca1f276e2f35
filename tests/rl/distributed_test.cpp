// The distributed loop with one rank (the test executables are not started by
// mpirun): it is parallel_for, and the test switch fails where it says. The
// runs on 2 and 3 ranks are the mpirun entries of ctest (tests/mpi/).
#include "salsa/rl/distributed.hpp"

#include <doctest/doctest.h>

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

using namespace salsa;

TEST_CASE("distributed_for: with one rank every item runs once and nothing is packed") {
  std::vector<int> out(37, 0);
  int packed = 0, unpacked = 0, last_progress = 0;
  const ParallelSummary s = distributed_for(
      37, 2, [&](int i) { out[i] += i * i; }, [&](int, mpi::ByteWriter&) { ++packed; },
      [&](int, mpi::ByteReader&) { ++unpacked; }, [&](int done) { last_progress = done; });
  for (int i = 0; i < 37; ++i) CHECK(out[i] == i * i);
  CHECK(packed == 0);
  CHECK(unpacked == 0);
  CHECK(last_progress == 37);
  CHECK(s.threads_given == 2);
}

TEST_CASE("distributed_for: items are dealt to the ranks round-robin") {
  CHECK(item_rank(0, 3) == 0);
  CHECK(item_rank(4, 3) == 1);
  CHECK(item_rank(8, 3) == 2);
  CHECK(item_rank(5, 1) == 0);
}

TEST_CASE("distributed_for: an item's exception is rethrown with one rank") {
  CHECK_THROWS_WITH_AS(distributed_for(
                           5, 1,
                           [](int i) {
                             if (i == 3) throw std::runtime_error("item 3 broke");
                           },
                           [](int, mpi::ByteWriter&) {}, [](int, mpi::ByteReader&) {}),
                       "item 3 broke", std::runtime_error);
}

TEST_CASE("distributed_for: SALSA_MPI_FAIL_RANK fails the loop it names on the rank it names") {
  const std::uint64_t now = mpi::count_loop();  // the loops below are now + 1 and now + 2
  setenv("SALSA_MPI_FAIL_RANK", "0", 1);
  setenv("SALSA_MPI_FAIL_AT", std::to_string(now + 2).c_str(), 1);
  const auto run = [] {
    distributed_for(
        3, 1, [](int) {}, [](int, mpi::ByteWriter&) {}, [](int, mpi::ByteReader&) {});
  };
  CHECK_NOTHROW(run());  // loop now + 1: not the one named
  CHECK_THROWS_WITH_AS(run(), doctest::Contains("SALSA_MPI_FAIL_RANK=0: rank 0 fails on purpose"),
                       std::runtime_error);
  setenv("SALSA_MPI_FAIL_RANK", "1", 1);  // another rank: never this process
  setenv("SALSA_MPI_FAIL_AT", std::to_string(mpi::count_loop() + 1).c_str(), 1);
  CHECK_NOTHROW(run());
  unsetenv("SALSA_MPI_FAIL_RANK");
  unsetenv("SALSA_MPI_FAIL_AT");
}

TEST_CASE("refuse_on_ranks: nothing is refused with one rank") {
  CHECK_NOTHROW(refuse_on_ranks(true, "detailed traces (--trace-detail)"));
  CHECK_NOTHROW(refuse_on_ranks(false, "anything"));
}
