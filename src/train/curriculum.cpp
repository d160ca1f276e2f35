#include "salsa/train/curriculum.hpp"

#include <stdexcept>

#include "salsa/core/validate.hpp"

namespace salsa {

bool CurriculumOptions::is_valid(std::string* error) const {
  SALSA_OPTION_GE(CurriculumOptions, none_episodes, 0);
  SALSA_OPTION_GE(CurriculumOptions, stationary_episodes, 0);
  return true;
}

Opponent curriculum_opponent(const CurriculumOptions& options, long index) {
  if (index < 0)
    throw std::invalid_argument("curriculum_opponent: episode index " + std::to_string(index) +
                                " is negative; indices start at 0");
  if (index < options.none_episodes) return Opponent::none;
  if (index - options.none_episodes < options.stationary_episodes) return Opponent::stationary;
  return Opponent::cei;
}

}  // namespace salsa
