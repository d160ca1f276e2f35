#include "salsa/core/hash.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace salsa;

TEST_CASE("FNV-1a 64 has its published test values") {
  CHECK(kFnv1a64OffsetBasis == 14695981039346656037ull);
  CHECK(fnv1a64("", 0) == 0xcbf29ce484222325ull);
  CHECK(fnv1a64("a", 1) == 0xaf63dc4c8601ec8cull);
  CHECK(fnv1a64("foobar", 6) == 0x85944171f73967e8ull);
  // The hash of no bytes is the offset basis.
  CHECK(fnv1a64("", 0) == kFnv1a64OffsetBasis);
}

TEST_CASE("FNV-1a 64 in pieces equals FNV-1a 64 at once") {
  CHECK(fnv1a64("bar", 3, fnv1a64("foo", 3)) == fnv1a64("foobar", 6));
  const std::string text = "the quick brown fox";
  std::uint64_t h = kFnv1a64OffsetBasis;
  for (char c : text) h = fnv1a64(&c, 1, h);
  CHECK(h == fnv1a64(text.data(), text.size()));
}

TEST_CASE("FNV-1a 64 depends on byte order and on every byte") {
  CHECK(fnv1a64("ab", 2) != fnv1a64("ba", 2));
  CHECK(fnv1a64("a\0", 2) != fnv1a64("a", 1));
}
