// The training curriculum (MODEL 7): the opponent of each episode by its
// 0-based index in the run, and the validation of the stage lengths.
#include "salsa/train/curriculum.hpp"

#include <doctest/doctest.h>

#include <climits>
#include <stdexcept>
#include <string>

#include "test_util.hpp"

using namespace salsa;

TEST_CASE("curriculum: the defaults are MODEL 7's 1000 none and 1000 stationary episodes") {
  const CurriculumOptions c;
  CHECK(c.none_episodes == 1000);
  CHECK(c.stationary_episodes == 1000);
  CHECK(test::validation_error(c).empty());
}

TEST_CASE("curriculum: episode numbers 1-1000 none, 1001-2000 stationary, then CEI") {
  const CurriculumOptions c;
  // Index i is episode number i + 1: the stages switch at indices 1000 and 2000.
  CHECK(curriculum_opponent(c, 0) == Opponent::none);
  CHECK(curriculum_opponent(c, 999) == Opponent::none);
  CHECK(curriculum_opponent(c, 1000) == Opponent::stationary);
  CHECK(curriculum_opponent(c, 1999) == Opponent::stationary);
  CHECK(curriculum_opponent(c, 2000) == Opponent::cei);
  CHECK(curriculum_opponent(c, 11999) == Opponent::cei);        // the last of 12,000
  CHECK(curriculum_opponent(c, 5000000000L) == Opponent::cei);  // beyond int
}

TEST_CASE("curriculum: over a run the stages come once each, in order, with their lengths") {
  const CurriculumOptions c{300, 200};
  int count[3] = {0, 0, 0};
  int changes = 0;
  Opponent last = curriculum_opponent(c, 0);
  for (long i = 0; i < 1000; ++i) {
    const Opponent o = curriculum_opponent(c, i);
    ++count[static_cast<int>(o)];
    if (o != last) {
      ++changes;
      CHECK(static_cast<int>(o) == static_cast<int>(last) + 1);  // none -> stationary -> cei
      CHECK((i == 300 || i == 500));
    }
    last = o;
  }
  CHECK(count[static_cast<int>(Opponent::none)] == 300);
  CHECK(count[static_cast<int>(Opponent::stationary)] == 200);
  CHECK(count[static_cast<int>(Opponent::cei)] == 500);
  CHECK(changes == 2);
}

TEST_CASE("curriculum: an empty stage is skipped") {
  CHECK(curriculum_opponent({0, 5}, 0) == Opponent::stationary);
  CHECK(curriculum_opponent({0, 5}, 4) == Opponent::stationary);
  CHECK(curriculum_opponent({0, 5}, 5) == Opponent::cei);
  CHECK(curriculum_opponent({5, 0}, 4) == Opponent::none);
  CHECK(curriculum_opponent({5, 0}, 5) == Opponent::cei);
  CHECK(curriculum_opponent({0, 0}, 0) == Opponent::cei);
  // Stages as long as a long can count: no overflow in index - none_episodes.
  CHECK(curriculum_opponent({LONG_MAX, 1}, LONG_MAX - 1) == Opponent::none);
  CHECK(curriculum_opponent({1, LONG_MAX}, LONG_MAX) == Opponent::stationary);
}

TEST_CASE("curriculum: a negative index is refused with a message naming it") {
  const CurriculumOptions c;
  CHECK_THROWS_WITH_AS(curriculum_opponent(c, -1),
                       "curriculum_opponent: episode index -1 is negative; indices start at 0",
                       std::invalid_argument);
  CHECK_THROWS_AS(curriculum_opponent({0, 0}, LONG_MIN), std::invalid_argument);
}

TEST_CASE("CurriculumOptions::is_valid: each stage length must be >= 0, naming the field") {
  CHECK(test::validation_error(CurriculumOptions{0, 0}).empty());
  CHECK(test::validation_error(CurriculumOptions{-1, 0}) ==
        "CurriculumOptions::none_episodes = -1: must be finite and >= 0");
  CHECK(test::validation_error(CurriculumOptions{0, -3}) ==
        "CurriculumOptions::stationary_episodes = -3: must be finite and >= 0");
  CHECK(test::validation_error(CurriculumOptions{-1, -3}).find("CurriculumOptions::none_episodes") ==
        0);  // the first rule first
  CHECK_FALSE(CurriculumOptions{-1, 0}.is_valid(nullptr));
}
