# A trainer added to salsa out of tree, against the installed library:
#   cmake -S examples/custom_trainer -B build-example -DCMAKE_PREFIX_PATH=<salsa's install prefix>
#   cmake --build build-example && build-example/custom_trainer [OUT_DIR]
cmake_minimum_required(VERSION 3.20)
project(salsa_custom_trainer LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# No -march here: salsa::salsa_core passes the instruction set salsa was built for (SALSA_ARCH_FLAGS), since
# Eigen's alignment must agree across the library boundary.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

find_package(salsa REQUIRED)

# The trainer: one header, one source; main.cpp adds it to the registry (one line) and trains with it.
add_executable(custom_trainer main.cpp one_plus_one_es.cpp)
target_link_libraries(custom_trainer PRIVATE salsa::salsa_cli)
target_compile_options(custom_trainer PRIVATE -Wall -Wextra -Wpedantic -Werror $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
