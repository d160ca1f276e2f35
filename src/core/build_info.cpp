#include "salsa/core/build_info.hpp"

#ifndef SALSA_BUILD_TYPE
#define SALSA_BUILD_TYPE "unknown"
#endif
#ifndef SALSA_COMPILER
#define SALSA_COMPILER "unknown"
#endif
#ifndef SALSA_CXX_FLAGS
#define SALSA_CXX_FLAGS "unknown"
#endif

namespace salsa {

namespace {

// The architecture and the vector extensions the compiler targeted (its predefined macros).
std::string compiled_isa() {
  std::string isa;
#if defined(__x86_64__)
  isa = "x86_64";
#elif defined(__aarch64__)
  isa = "aarch64";
#else
  isa = "other";
#endif
  const auto add = [&isa](const char* name) { isa += std::string(" ") + name; };
#ifdef __SSE4_2__
  add("sse4.2");
#endif
#ifdef __AVX__
  add("avx");
#endif
#ifdef __AVX2__
  add("avx2");
#endif
#ifdef __FMA__
  add("fma");
#endif
#ifdef __AVX512F__
  add("avx512f");
#endif
#ifdef __AVX512VL__
  add("avx512vl");
#endif
#ifdef __ARM_NEON
  add("neon");
#endif
#ifdef __ARM_FEATURE_SVE
  add("sve");
#endif
  static_cast<void>(add);
  return isa;
}

}  // namespace

BuildInfo this_build() {
  BuildInfo b;
  b.build_type = SALSA_BUILD_TYPE;
  b.compiler = SALSA_COMPILER;
  b.flags = SALSA_CXX_FLAGS;
#if defined(SALSA_TSAN)
  b.flags += " -fsanitize=thread";
#elif defined(SALSA_SANITIZE)
  b.flags += " -fsanitize=address,undefined";
#endif
  b.cpu_isa = compiled_isa();
  return b;
}

}  // namespace salsa
