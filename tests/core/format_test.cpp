#include "salsa/core/format.hpp"

#include <doctest/doctest.h>

using namespace salsa;

TEST_CASE("format_bytes: decimal units, one decimal below 10 from GB up") {
  CHECK(format_bytes(3e6) == "3 MB");
  CHECK(format_bytes(999e6) == "999 MB");
  CHECK(format_bytes(2.5e9) == "2.5 GB");
  CHECK(format_bytes(303.5e9) == "304 GB");  // %.0f rounds half to even on the binary value
  CHECK(format_bytes(1.23e12) == "1.2 TB");
  CHECK(format_bytes(15e12) == "15 TB");
  CHECK(format_bytes(1e18) == "1e+06 TB");
}
