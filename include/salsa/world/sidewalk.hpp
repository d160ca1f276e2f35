// The sidewalk world: geometry, clock and end-condition thresholds (MODEL 1).
#pragma once

#include <string>

namespace salsa {

// Immutable description of the sidewalk and the episode clock (MODEL 1).
struct SidewalkParams {
  double width_m = 2.5;                // [m] sidewalk width W; x spans [-W/2, W/2] (MODEL 1)
  double length_m = 15.0;              // [m] sidewalk length L; y spans [0, L] (MODEL 1)
  double dt_s = 0.05;                  // [s] simulation step (MODEL 1)
  double max_time_s = 30.0;            // [s] episode time limit, then `timeout` (MODEL 1)
  double collision_distance_m = 0.25;  // [m] centre distance below which two agents collide (MODEL 1)

  // Ceres-style validation: false and a message naming field, value and rule.
  bool is_valid(std::string* error) const;
  // Number of simulation steps before the time limit [-].
  int max_steps() const;
};

}  // namespace salsa
