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
