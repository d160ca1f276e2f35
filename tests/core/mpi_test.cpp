#include "salsa/core/mpi.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

using namespace salsa;

// The test executable is not started by mpirun: the shim is rank 0 of 1
// whether or not the build has MPI (the mpirun entries of ctest test R > 1).
TEST_CASE("mpi: a process not started by an MPI launcher is rank 0 of 1") {
  CHECK(mpi::rank() == 0);
  CHECK(mpi::size() == 1);
  CHECK(mpi::is_root());
}

TEST_CASE("mpi: all_gather with one rank returns its own bytes and counts no traffic") {
  mpi::reset_traffic();
  const std::vector<char> mine = {'a', 'b', '\0', 'c'};
  const auto all = mpi::all_gather(mine);
  REQUIRE(all.size() == 1);
  CHECK(all[0] == mine);
  std::vector<char> b = {'x', 'y'};
  mpi::broadcast(b);
  CHECK(b == std::vector<char>{'x', 'y'});
  CHECK(mpi::traffic().sent_bytes == 0);
  CHECK(mpi::traffic().received_bytes == 0);
  CHECK(mpi::traffic().collectives == 0);
}

TEST_CASE("mpi: ByteWriter and ByteReader round-trip values, strings and vectors") {
  mpi::ByteWriter w;
  w.put<int>(-7);
  w.put<double>(0.1);
  w.put_string(std::string("se\0p", 4));
  w.put_vector(std::vector<float>{1.5f, -2.0f});
  w.put_vector(std::vector<float>{});
  w.put<std::uint64_t>(0xfedcba9876543210ull);
  mpi::ByteReader r(w.bytes());
  CHECK(r.get<int>() == -7);
  CHECK(r.get<double>() == 0.1);
  CHECK(r.get_string() == std::string("se\0p", 4));
  CHECK(r.get_vector<float>() == std::vector<float>{1.5f, -2.0f});
  CHECK(r.get_vector<float>().empty());
  CHECK_FALSE(r.at_end());
  CHECK(r.get<std::uint64_t>() == 0xfedcba9876543210ull);
  CHECK(r.at_end());
}

TEST_CASE("mpi: ByteReader refuses to read past the end with the offset in the message") {
  mpi::ByteWriter w;
  w.put<std::uint32_t>(3);
  mpi::ByteReader r(w.bytes());
  CHECK_THROWS_WITH_AS(r.get<std::uint64_t>(), "MPI message truncated: 8 bytes wanted at offset 0 of 4",
                       std::runtime_error);
  // A length prefix larger than the rest is refused before any allocation.
  mpi::ByteWriter big;
  big.put<std::uint64_t>(1ull << 40);
  mpi::ByteReader rb(big.bytes());
  CHECK_THROWS_WITH_AS(rb.get_string(), doctest::Contains("MPI message truncated"), std::runtime_error);
}

TEST_CASE("mpi: any_rank, finish and rank_tag with one rank") {
  CHECK(mpi::any_rank(true));
  CHECK_FALSE(mpi::any_rank(false));
  CHECK(mpi::finish(0) == 0);
  CHECK(mpi::finish(3) == 3);  // one rank: the code is returned, nothing is ended
  CHECK(mpi::rank_tag().empty());
  CHECK(mpi::error_stream() == stderr);
}

TEST_CASE("mpi: for_each_dynamic with one rank runs every index once, in order") {
  std::vector<int> seen;
  mpi::for_each_dynamic(5, [&](int i) { seen.push_back(i); });
  CHECK(seen == std::vector<int>{0, 1, 2, 3, 4});
  mpi::for_each_dynamic(0, [&](int) { seen.push_back(-1); });
  CHECK(seen.size() == 5);
}

TEST_CASE("mpi: a SoloScope makes the process rank 0 of 1, and nests") {
  {
    const mpi::SoloScope outer;
    const mpi::SoloScope inner;
    CHECK(mpi::rank() == 0);
    CHECK(mpi::size() == 1);
  }
  CHECK(mpi::size() == 1);
}

TEST_CASE("mpi: the library has MPI exactly when the build was configured with SALSA_MPI") {
  CHECK(mpi::built_with_mpi() == (SALSA_TEST_BUILT_WITH_MPI == 1));
}

// Run by the ctest entry "mpi: shim" under mpirun -np 3 (tests/mpi/mpi_runs.sh); in a
// plain test run it checks the same with one rank.
TEST_CASE("mpi ranks: all_gather, broadcast, any_rank and for_each_dynamic agree on every rank") {
  int argc = 1;
  char name[] = "salsa_core_tests";
  char* args[] = {name, nullptr};
  char** argv = args;
  const mpi::Session session(&argc, &argv);
  const int r = mpi::rank(), n = mpi::size();
  mpi::reset_traffic();
  // Rank r sends r + 1 bytes of value r: every rank gets them all, in rank order.
  const std::vector<char> mine(static_cast<std::size_t>(r + 1), static_cast<char>(r));
  const auto all = mpi::all_gather(mine);
  REQUIRE(static_cast<int>(all.size()) == n);
  for (int k = 0; k < n; ++k)
    CHECK(all[k] == std::vector<char>(static_cast<std::size_t>(k + 1), static_cast<char>(k)));
  std::vector<char> b = r == 0 ? std::vector<char>{'r', 'o', 'o', 't'} : std::vector<char>{};
  mpi::broadcast(b);
  CHECK(b == std::vector<char>{'r', 'o', 'o', 't'});
  CHECK(mpi::any_rank(r == n - 1));
  CHECK_FALSE(mpi::any_rank(false));
  // Every index runs once, on some rank; the ranks' shares are disjoint and cover 0 .. 16.
  std::vector<char> ran(17, 0);
  mpi::for_each_dynamic(17, [&](int i) {
    CHECK(mpi::size() == 1);  // a handed-out run is one rank of one
    ran[i] = 1;
  });
  std::vector<int> count(17, 0);
  for (const std::vector<char>& share : mpi::all_gather(ran))
    for (int i = 0; i < 17; ++i) count[i] += share[i];
  for (int i = 0; i < 17; ++i) CHECK(count[i] == 1);
  const mpi::Traffic t = mpi::traffic();
  CHECK((t.collectives > 0) == (n > 1));
  if (n > 1) {
    CHECK(t.received_bytes > 0);
    CHECK(t.sent_bytes > 0);
  }
}
