#include "salsa/world/sidewalk.hpp"

#include <cmath>

#include "salsa/core/validate.hpp"

namespace salsa {

bool SidewalkParams::is_valid(std::string* error) const {
  SALSA_OPTION_GT(SidewalkParams, width_m, 0.0);
  SALSA_OPTION_GT(SidewalkParams, length_m, 0.0);
  SALSA_OPTION_GT(SidewalkParams, dt_s, 0.0);
  SALSA_OPTION_GT(SidewalkParams, max_time_s, 0.0);
  SALSA_OPTION_GE(SidewalkParams, collision_distance_m, 0.0);
  return true;
}

int SidewalkParams::max_steps() const {
  // Rounded so that 30 s / 0.05 s is exactly 600 steps despite binary fractions.
  return static_cast<int>(std::lround(max_time_s / dt_s));
}

}  // namespace salsa
