cmake_minimum_required(VERSION 3.20)
project(salsa VERSION 0.1.0 LANGUAGES CXX)

# ---- build type: optimised by default (speed is a feature) ----------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The instruction set is fixed, not -march=native: Eigen sums in the order its vector width
# gives and GCC's tuning decides where it fuses multiply-adds, so an AVX-512 machine and an AVX2
# one would write different bytes. AVX2 + FMA (x86-64-v3) tuned for Zen 3, the machine that made
# the committed results, runs on any x86-64-v3 CPU and writes those results' bytes on each
# (docs/CONVENTIONS.md, "Reproducibility"); -DSALSA_ARCH_FLAGS=-march=native trades that for
# the machine's widest vectors.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(SALSA_ARCH_FLAGS "-march=x86-64-v3 -mtune=znver3" CACHE STRING "instruction set and tuning of every target")
else()
  set(SALSA_ARCH_FLAGS "-march=native" CACHE STRING "instruction set and tuning of every target")
endif()
separate_arguments(SALSA_ARCH_FLAG_LIST UNIX_COMMAND "${SALSA_ARCH_FLAGS}")
set(CMAKE_CXX_FLAGS_RELEASE "-O3 ${SALSA_ARCH_FLAGS} -DNDEBUG")
# The sanitizer build (SALSA_SANITIZE, built as RelWithDebInfo by scripts/test.sh) compiles at -O1
# without -g: about half the compile time of -O2 -g (docs/CONVENTIONS.md, "Sanitizers").
if(SALSA_SANITIZE OR SALSA_TSAN)
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 ${SALSA_ARCH_FLAGS} -DNDEBUG")
else()
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g ${SALSA_ARCH_FLAGS} -DNDEBUG")
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ---- habits the build enforces: every target, tests and benchmarks included -
option(SALSA_WERROR "Treat compiler warnings as errors" ON)
add_compile_options(-Wall -Wextra -Wpedantic $<$<BOOL:${SALSA_WERROR}>:-Werror>)
# GCC 12 reports false maybe-uninitialized warnings inside Eigen's AVX-512 kernels.
add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
# GCC 12 at -O3 also reports false -Wrestrict on `"literal" + std::string` (GCC
# bug 105651, fixed in 13) and false -Warray-bounds where Eigen copies a fixed
# 2- or 3-vector with a guarded 256-bit load; both come from inlined library code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict -Wno-array-bounds)
endif()
# The sanitizer configuration (scripts/test.sh builds it into build-sanitize and runs
# the unit tests there, or every entry with SALSA_SANITIZE_SUITE=full): ASan + UBSan,
# and any report ends the test.
option(SALSA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# UBSan's alignment and null checks are left out: they cost about a quarter of the sanitizer
# build's compile time (docs/CONVENTIONS.md, "Sanitizers"), and on x86-64 what they would
# report still fails the test: a null dereference is a SEGV that ASan reports, and a
# misaligned Eigen object faults on its aligned vector load.
if(SALSA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=alignment,null -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
  add_compile_definitions(SALSA_SANITIZE)
endif()
# ThreadSanitizer (scripts/tsan.sh builds it into build-tsan for the rollout and
# trainer tests). GCC's libgomp is not instrumented, so TSan cannot see its barriers
# and reports races that are none; the script builds with clang and LLVM's libomp,
# whose Archer tool tells TSan what OpenMP orders (docs/CONVENTIONS.md, "Sanitizers").
option(SALSA_TSAN "Build with ThreadSanitizer" OFF)
if(SALSA_TSAN AND SALSA_SANITIZE)
  message(FATAL_ERROR "SALSA_TSAN and SALSA_SANITIZE cannot be combined: TSan excludes ASan")
endif()
if(SALSA_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  add_compile_definitions(SALSA_SANITIZE SALSA_TSAN)
endif()

# ---- dependencies: Debian packages only, nothing vendored -----------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(OpenMP REQUIRED)
find_package(cxxopts REQUIRED)
find_package(doctest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)   # header-only Boost.Math (statistics)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)         # tests only: the replay page's browser test decodes its screenshot
# IPOPT (coinor-libipopt-dev, installed by scripts/setup.sh): the reference
# replan backend `--planner ipopt`, built whenever pkg-config finds it.
find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(IPOPT IMPORTED_TARGET ipopt)
endif()

# ---- the library: one archive for the layers core .. eval -----------------
file(GLOB_RECURSE SALSA_LIB_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/src/core/*.cpp
     ${CMAKE_SOURCE_DIR}/src/world/*.cpp
     ${CMAKE_SOURCE_DIR}/src/agents/*.cpp
     ${CMAKE_SOURCE_DIR}/src/nn/*.cpp
     ${CMAKE_SOURCE_DIR}/src/rl/*.cpp
     ${CMAKE_SOURCE_DIR}/src/train/*.cpp
     ${CMAKE_SOURCE_DIR}/src/eval/*.cpp)
add_library(salsa_core STATIC ${SALSA_LIB_SOURCES})
target_include_directories(salsa_core PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:include>)
target_link_libraries(salsa_core PUBLIC Eigen3::Eigen NLopt::nlopt OpenMP::OpenMP_CXX
                      nlohmann_json::nlohmann_json Boost::boost Threads::Threads)
# A program that links the installed library compiles for the same instruction set: Eigen's
# alignment must agree across the library boundary (examples/).
target_compile_options(salsa_core INTERFACE "$<INSTALL_INTERFACE:${SALSA_ARCH_FLAG_LIST}>")
target_compile_definitions(salsa_core PUBLIC SALSA_VERSION="${PROJECT_VERSION}"
                           SALSA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The build that made a binary, recorded in every config.json (docs/CONVENTIONS.md, Reproducibility).
string(TOUPPER "${CMAKE_BUILD_TYPE}" SALSA_BUILD_TYPE_UPPER)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${SALSA_BUILD_TYPE_UPPER}}" SALSA_CXX_FLAGS)
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/core/build_info.cpp PROPERTIES COMPILE_DEFINITIONS
  "SALSA_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";SALSA_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\";SALSA_CXX_FLAGS=\"${SALSA_CXX_FLAGS}\"")
# The leaky ReLU's backward pass vectorises only when the compiler may compute slope * d in
# every lane (src/nn/layers.cpp); the values do not change, only exception flags nothing reads.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/nn/layers.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
endif()
if(SALSA_SANITIZE)
  # a program that links the instrumented library needs the runtimes (examples/)
  target_link_options(salsa_core INTERFACE -fsanitize=address,undefined)
  target_precompile_headers(salsa_core PRIVATE ${CMAKE_SOURCE_DIR}/cmake/precompiled_library.hpp)
endif()
if(SALSA_TSAN)
  target_link_options(salsa_core INTERFACE -fsanitize=thread)
endif()
if(IPOPT_FOUND)
  target_link_libraries(salsa_core PRIVATE PkgConfig::IPOPT)
  target_compile_definitions(salsa_core PUBLIC SALSA_HAVE_IPOPT)
  message(STATUS "IPOPT ${IPOPT_VERSION}: --planner ipopt is built")
else()
  message(STATUS "IPOPT not found (coinor-libipopt-dev): --planner ipopt is refused")
endif()

# Open MPI (libopenmpi-dev, installed by scripts/setup.sh): `mpirun -np R` runs
# share one job (docs/scale-out.md). Only src/core/mpi.cpp sees mpi.h, so the
# option changes no other object file; OFF builds the single-rank shim.
find_package(MPI COMPONENTS CXX QUIET)
option(SALSA_MPI "Build with MPI: mpirun -np R splits the work over R ranks" ${MPI_CXX_FOUND})
if(SALSA_MPI)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "SALSA_MPI=ON but no MPI was found: install libopenmpi-dev or pass -DSALSA_MPI=OFF")
  endif()
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/core/mpi.cpp PROPERTIES
    COMPILE_DEFINITIONS SALSA_HAVE_MPI INCLUDE_DIRECTORIES "${MPI_CXX_INCLUDE_DIRS}")
  target_link_libraries(salsa_core PUBLIC ${MPI_CXX_LIBRARIES})
  message(STATUS "MPI ${MPI_CXX_VERSION}: mpirun -np R runs are built (SALSA_MPI=ON)")
else()
  message(STATUS "SALSA_MPI=OFF: single-process build (the MPI shim is a no-op)")
endif()

# ---- the command line --------------------------------------------------------
# The commands live in salsa_cli (everything but main.cpp) so that salsa-bench
# can call them in-process.
file(GLOB SALSA_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
list(FILTER SALSA_CLI_SOURCES EXCLUDE REGEX "/main\\.cpp$")
add_library(salsa_cli STATIC ${SALSA_CLI_SOURCES})
target_include_directories(salsa_cli PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src/cli>)
target_link_libraries(salsa_cli PUBLIC salsa_core cxxopts::cxxopts)
add_executable(salsa ${CMAKE_SOURCE_DIR}/src/cli/main.cpp)
target_link_libraries(salsa PRIVATE salsa_cli)
if(SALSA_SANITIZE)  # see cmake/precompiled_library.hpp
  target_precompile_headers(salsa_cli PRIVATE ${CMAKE_SOURCE_DIR}/cmake/precompiled_library.hpp)
endif()

# ---- benchmarks: every benchmarks/micro/NAME.cpp is its own binary bench-NAME;
# benchmarks/bench/*.cpp together make salsa-bench (the trainer comparison).
file(GLOB SALSA_MICROBENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/benchmarks/micro/*.cpp)
foreach(src ${SALSA_MICROBENCH_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(bench-${stem} ${src})
  target_link_libraries(bench-${stem} PRIVATE salsa_core cxxopts::cxxopts)
endforeach()
file(GLOB SALSA_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/benchmarks/bench/*.cpp)
if(SALSA_BENCH_SOURCES)
  add_executable(salsa-bench ${SALSA_BENCH_SOURCES})
  target_link_libraries(salsa-bench PRIVATE salsa_cli)
  if(SALSA_SANITIZE)  # see cmake/precompiled_library.hpp
    target_precompile_headers(salsa-bench PRIVATE ${CMAKE_SOURCE_DIR}/cmake/precompiled_library.hpp)
  endif()
endif()

# ---- install: the headers, the libraries and a CMake package, so that
# find_package(salsa) works for projects outside the tree (examples/).
# salsa_cli is installed too: its public entry is salsa/cli/train_command.hpp.
include(CMakePackageConfigHelpers)
install(TARGETS salsa_core salsa_cli EXPORT salsaTargets ARCHIVE DESTINATION lib)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/include/ DESTINATION include)
install(EXPORT salsaTargets NAMESPACE salsa:: DESTINATION lib/cmake/salsa)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/salsaConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/salsaConfig.cmake INSTALL_DESTINATION lib/cmake/salsa)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/salsaConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/salsaConfig.cmake ${CMAKE_BINARY_DIR}/salsaConfigVersion.cmake
        DESTINATION lib/cmake/salsa)

# ---- tests: one doctest executable per layer, each case its own ctest -------
enable_testing()
include(${doctest_DIR}/doctest.cmake)
add_library(salsa_test_main OBJECT ${CMAKE_SOURCE_DIR}/tests/test_main.cpp)
target_link_libraries(salsa_test_main PUBLIC doctest::doctest)
foreach(layer core world agents nn rl train eval cli)
  file(GLOB_RECURSE layer_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${layer}/*_test.cpp)
  if(layer_tests)
    add_executable(salsa_${layer}_tests ${layer_tests} $<TARGET_OBJECTS:salsa_test_main>)
    target_include_directories(salsa_${layer}_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
    target_link_libraries(salsa_${layer}_tests PRIVATE salsa_core doctest::doctest)
    if(layer STREQUAL "core")  # tests/core/mpi_test.cpp checks the shim against the option
      target_compile_definitions(salsa_core_tests PRIVATE SALSA_TEST_BUILT_WITH_MPI=$<BOOL:${SALSA_MPI}>)
    endif()
    if(layer STREQUAL "cli")  # unit tests of src/cli/ sources (cli_common, experiment_config)
      target_link_libraries(salsa_cli_tests PRIVATE salsa_cli ZLIB::ZLIB)
    endif()
    target_compile_definitions(salsa_${layer}_tests PRIVATE
      SALSA_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
      SALSA_BINARY="$<TARGET_FILE:salsa>"
      SALSA_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp")
    if(layer STREQUAL "cli")  # only the cli tests run the binary; the sanitizer's unit stage skips it
      add_dependencies(salsa_${layer}_tests salsa)
    endif()
    if(SALSA_SANITIZE)  # see cmake/precompiled_tests.hpp
      target_precompile_headers(salsa_${layer}_tests PRIVATE ${CMAKE_SOURCE_DIR}/cmake/precompiled_tests.hpp)
    endif()
    doctest_discover_tests(salsa_${layer}_tests TEST_PREFIX "${layer}: "
                           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  endif()
endforeach()
# The end-to-end test of salsa-bench runs the binary.
if(TARGET salsa_cli_tests AND TARGET salsa-bench)
  target_compile_definitions(salsa_cli_tests PRIVATE SALSA_BENCH_BINARY="$<TARGET_FILE:salsa-bench>")
  add_dependencies(salsa_cli_tests salsa-bench)
endif()

# The MPI runs (tests/mpi/mpi_runs.sh): each under `mpirun -np 2` and `-np 3`, byte for byte
# against one process, and the fault switch. Skipped (exit 77) only when SALSA_MPI is OFF.
foreach(mpi_case shim simulate evaluate reinforce openai-es search-all sweep ablate bench resume fault refusals)
  add_test(NAME "mpi: ${mpi_case}, one process against mpirun -np 2 and 3"
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/mpi/mpi_runs.sh ${CMAKE_BINARY_DIR} $<TARGET_FILE:salsa> ${mpi_case})
  set_tests_properties("mpi: ${mpi_case}, one process against mpirun -np 2 and 3" PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
                       RESOURCE_LOCK salsa_mpi)
  # Open MPI leaks at exit (ompi_op_base_op_select and its unloaded MCA plugins): under
  # the sanitizers these runs check memory errors and undefined behaviour, not leaks.
  if(SALSA_SANITIZE)
    set_tests_properties("mpi: ${mpi_case}, one process against mpirun -np 2 and 3" PROPERTIES
                         ENVIRONMENT "ASAN_OPTIONS=halt_on_error=1:detect_leaks=0:abort_on_error=0")
  endif()
endforeach()

# The format check: the tree must match .clang-format (Debian's clang-format,
# installed by scripts/setup.sh); scripts/format.sh rewrites it.
add_test(NAME "format: the tree matches .clang-format"
         COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/format.sh --check)
# Function length: no function over 60 lines without a "Long because" comment (CONVENTIONS).
add_test(NAME "conventions: no function over 60 lines without a comment saying why"
         COMMAND python3 ${CMAKE_SOURCE_DIR}/scripts/long_functions.py ${CMAKE_SOURCE_DIR})
# The seed study's arithmetic (scripts/seed_study.py draw), against hand-worked values.
add_test(NAME "scripts: seed_study.py draw against hand-worked values"
         COMMAND python3 ${CMAKE_SOURCE_DIR}/tests/scripts/test_seed_study.py)
# The installed library: install into a temporary prefix, then configure, build
# and run every examples/*/ project against it through find_package(salsa).
file(GLOB SALSA_EXAMPLES LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/examples/*)
foreach(example ${SALSA_EXAMPLES})
  if(EXISTS ${example}/CMakeLists.txt)
    get_filename_component(name ${example} NAME)
    add_test(NAME "install: examples/${name} builds and runs against the installed salsa"
             COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/test_example.sh ${CMAKE_BINARY_DIR} ${example})
    set_tests_properties("install: examples/${name} builds and runs against the installed salsa"
                         PROPERTIES RESOURCE_LOCK salsa_install TIMEOUT 900)
  endif()
endforeach()
