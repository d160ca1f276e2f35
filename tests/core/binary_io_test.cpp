#include "salsa/core/binary_io.hpp"

#include <doctest/doctest.h>

#include <sstream>
#include <stdexcept>
#include <string>

using namespace salsa;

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

TEST_CASE("the bytes are little-endian fields followed by FNV-1a 64 of them") {
  std::stringstream s;
  BinaryWriter w(s);
  w.write_u32(0x01020304u);
  w.write_checksum();
  const std::string bytes = s.str();
  REQUIRE(bytes.size() == 12);
  CHECK(bytes.substr(0, 4) == std::string("\x04\x03\x02\x01", 4));
  std::uint64_t stored = 0;
  bytes.copy(reinterpret_cast<char*>(&stored), 8, 4);
  CHECK(stored == fnv1a64(bytes.data(), 4));
}

TEST_CASE("the reader names the source and the section that ended early") {
  std::stringstream s("abc");
  BinaryReader r(s, "x.bin");
  CHECK(r.source() == "x.bin");
  CHECK_THROWS_WITH_AS(r.read_u64("counts"),
                       "'x.bin' is truncated: it ends inside the counts (read 3 of 8 bytes)",
                       std::runtime_error);
  CHECK_THROWS_WITH_AS(r.fail_corrupt("bad"), "'x.bin' is corrupt: bad", std::runtime_error);
}

TEST_CASE("a flipped byte fails the checksum and trailing bytes are refused") {
  std::stringstream s;
  BinaryWriter w(s);
  w.write_f64(3.5);
  w.write_checksum();
  std::string bytes = s.str();
  bytes[2] = static_cast<char>(bytes[2] ^ 0x10);
  std::stringstream damaged(bytes);
  BinaryReader r(damaged, "d.bin");
  r.read_f64("value");
  CHECK_THROWS_WITH_AS(r.verify_checksum(), doctest::Contains("'d.bin' is corrupt: checksum mismatch"),
                       std::runtime_error);
  std::stringstream longer(s.str() + "xy");
  BinaryReader r2(longer, "l.bin");
  r2.read_f64("value");
  r2.verify_checksum();
  CHECK_THROWS_WITH_AS(r2.expect_end(), "'l.bin' is corrupt: 2 unexpected bytes after the checksum",
                       std::runtime_error);
}
