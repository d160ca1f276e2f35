// The precompiled header of the test executables, used only by the sanitizer build
// (SALSA_SANITIZE), where it saves about a third of each test's compile time
// (docs/CONVENTIONS.md, "Sanitizers"). The Release build does not use it, so that a test that
// forgets an include still fails to compile there.
#pragma once

#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <random>

#include "precompiled_library.hpp"  // the standard headers, Eigen/Core and nlohmann/json
