// What build made this binary: build type, compiler, flags and the CPU
// instruction sets the compiler was allowed to use. Results keep their bytes
// across threads, MPI ranks and resumes, but not across builds (floating-point
// contraction, vector width): docs/CONVENTIONS.md, "Reproducibility".
#pragma once

#include <string>

namespace salsa {

struct BuildInfo {
  std::string build_type;  // CMAKE_BUILD_TYPE: "Release", "RelWithDebInfo", ...
  std::string compiler;    // compiler id and version: "GNU 12.2.0"
  std::string flags;       // the C++ flags of the build type: "-O3 -march=native -DNDEBUG"
  std::string cpu_isa;     // architecture and vector extensions compiled for: "x86_64 sse4.2 avx avx2 fma"
};

// This binary's build (CMake passes the first three as compile definitions).
BuildInfo this_build();

}  // namespace salsa
