// The training curriculum of MODEL 7: which opponent an episode meets, by its
// position in the run. One function for every trainer (REINFORCE and the
// search trainers), so that all of them see the same sequence of stages.
#pragma once

#include <string>

#include "salsa/rl/robot_env.hpp"

namespace salsa {

// Stage lengths, in episodes of the run (MODEL 7: 1000 none, 1000 stationary, then CEI).
struct CurriculumOptions {
  long none_episodes = 1000;        // [-] episodes 1 .. none_episodes: no pedestrian (MODEL 7)
  long stationary_episodes = 1000;  // [-] the next ones: a pedestrian standing still (MODEL 7); then CEI

  // Ceres-style validation: false and a message naming field, value and rule.
  bool is_valid(std::string* error) const;
};

// The opponent of the episode with 0-based index `index` in the run (episode
// number index + 1): none for numbers 1..none_episodes, stationary for the next
// stationary_episodes, CEI after. Throws std::invalid_argument for index < 0.
Opponent curriculum_opponent(const CurriculumOptions& options, long index);

}  // namespace salsa
