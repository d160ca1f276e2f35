#include "salsa/nn/binary_io.hpp"

#include <doctest/doctest.h>

#include <sstream>
#include <stdexcept>
#include <string>

using namespace salsa;

TEST_CASE("FNV-1a 64 has its published test values") {
  const std::uint64_t basis = 14695981039346656037ull;
  CHECK(fnv1a64("", 0, basis) == 0xcbf29ce484222325ull);
  CHECK(fnv1a64("a", 1, basis) == 0xaf63dc4c8601ec8cull);
  CHECK(fnv1a64("foobar", 6, basis) == 0x85944171f73967e8ull);
  // Hashing in pieces equals hashing at once.
  CHECK(fnv1a64("bar", 3, fnv1a64("foo", 3, basis)) == fnv1a64("foobar", 6, basis));
}

TEST_CASE("writer and reader round-trip fields and agree on the checksum") {
  std::stringstream s;
  BinaryWriter w(s);
  w.write_u32(7);
  w.write_u64(1ull << 40);
  w.write_f64(-0.125);
  w.write_checksum();
  BinaryReader r(s, "mem");
  CHECK(r.read_u32("a") == 7);
  CHECK(r.read_u64("b") == (1ull << 40));
  CHECK(r.read_f64("c") == -0.125);
  r.verify_checksum();
  r.expect_end();
  CHECK(s.str().size() == 4 + 8 + 8 + 8);
}

TEST_CASE("the reader names the source and the section that ended early") {
  std::stringstream s("abc");
  BinaryReader r(s, "x.bin");
  CHECK_THROWS_WITH_AS(r.read_u64("counts"),
                       "'x.bin' is truncated: it ends inside the counts (read 3 of 8 bytes)",
                       std::runtime_error);
  CHECK_THROWS_WITH_AS(r.fail_corrupt("bad"), "'x.bin' is corrupt: bad", std::runtime_error);
}
