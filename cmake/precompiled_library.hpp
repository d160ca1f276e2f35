// The precompiled header of the library, salsa_cli and salsa-bench, used only by the
// sanitizer build (SALSA_SANITIZE) to save compile time (docs/CONVENTIONS.md, "Sanitizers").
// The Release build does not use it, so that a source that forgets an include still fails to
// compile there.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
