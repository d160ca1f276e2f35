// The one wall clock of salsa's timings (wall_s, overhead_wall_s, ...): steady, so
// that a change of the system time never gives a negative or jumping interval.
// Timings are reported, never used in a result (docs/CONVENTIONS.md).
#pragma once

#include <chrono>

namespace salsa {

using SteadyClock = std::chrono::steady_clock;

// Seconds since t0.
inline double seconds_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

}  // namespace salsa
