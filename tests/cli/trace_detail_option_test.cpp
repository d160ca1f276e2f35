// --trace-detail and replay --episodes: a count or a list of indices and
// ranges, resolved against the run's episodes, and messages for bad input.
#include "trace_detail_option.hpp"

#include <doctest/doctest.h>

#include "cli_common.hpp"
#include "test_util.hpp"

using namespace salsa;
using namespace salsa::cli;

namespace {

std::string usage_error(const std::string& text, int episodes = 10) {
  return test::message_of<UsageError>([&] {
    resolve_episode_selection(parse_episode_selection(text, "--trace-detail"), episodes, "--trace-detail");
  });
}

std::vector<int> resolved(const std::string& text, int episodes = 10) {
  return resolve_episode_selection(parse_episode_selection(text, "--trace-detail"), episodes,
                                   "--trace-detail");
}

}  // namespace

TEST_CASE("a number alone is a count, a list holds indices and ranges") {
  CHECK(parse_episode_selection("3", "--x").first == 3);
  CHECK(parse_episode_selection("3", "--x").indices.empty());
  CHECK(resolved("3") == std::vector<int>{0, 1, 2});
  CHECK(resolved("10") == std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
  CHECK(resolved("7,2") == std::vector<int>{2, 7});
  CHECK(resolved("7-7") == std::vector<int>{7});
  CHECK(resolved("0-2,5,1") == std::vector<int>{0, 1, 2, 5});
  CHECK(parse_episode_selection("4-6", "--x").first == 0);
}

TEST_CASE("malformed selections and selections past the run's end are refused by name") {
  const std::string help =
      "': give a count N (the first N episodes) or a list of episode indices and ranges such as 3,7,10-12 "
      "(one "
      "episode: 7-7)";
  for (const char* bad : {"", "0", "x", "-1", "3,", ",3", "5-2", "1-", "2.5", "1,,2", "3-x"})
    CHECK(usage_error(bad) == std::string("--trace-detail '") + bad + help);
  CHECK(usage_error("11") == "--trace-detail 11: the run has only 10 episodes");
  CHECK(usage_error("3,10") == "--trace-detail: episode 10 is not in the run (episodes 0..9)");
  CHECK(usage_error("8-12", 10) == "--trace-detail: episode 12 is not in the run (episodes 0..9)");
}
