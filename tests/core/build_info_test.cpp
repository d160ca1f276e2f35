// The build record of config.json (src/core/build_info.cpp).
#include "salsa/core/build_info.hpp"

#include <doctest/doctest.h>

using namespace salsa;

TEST_CASE("this_build: the build type, compiler and flags CMake passed, and the compiled-for ISA") {
  const BuildInfo b = this_build();
  CHECK_FALSE(b.build_type.empty());
  CHECK(b.build_type != "unknown");                  // CMake passes SALSA_BUILD_TYPE
  CHECK(b.compiler.find(' ') != std::string::npos);  // "GNU 12.2.0": id and version
  CHECK(b.flags != "unknown");
#if defined(__x86_64__)
  CHECK(b.cpu_isa.rfind("x86_64", 0) == 0);
#endif
#ifdef __AVX2__
  CHECK(b.cpu_isa.find(" avx2") != std::string::npos);
#else
  CHECK(b.cpu_isa.find(" avx2") == std::string::npos);
#endif
  const BuildInfo again = this_build();
  CHECK(again.cpu_isa == b.cpu_isa);
}
