// How simulate and evaluate hold a long run (src/cli/episode_stream.cpp): the
// chunk size and its test switch, the memory estimate of a run in chunks (a
// count that holding every episode refused now fits), and the stream that writes
// each chunk's rows and keeps the records without their solver timings.
#include "episode_stream.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "salsa/rl/robot_env.hpp"
#include "test_util.hpp"

using namespace salsa;
using namespace salsa::cli;
namespace fs = std::filesystem;

namespace {

// Sets SALSA_EPISODE_CHUNK for its lifetime (unset: nullptr), then unsets it.
struct ChunkSwitch {
  explicit ChunkSwitch(const char* value) {
    if (value != nullptr) setenv("SALSA_EPISODE_CHUNK", value, 1);
  }
  ~ChunkSwitch() { unsetenv("SALSA_EPISODE_CHUNK"); }
};

// A chunk of `n` records from slot `first`, each with solver timings and a two-row trace.
EpisodeChunk sample_chunk(int first, int n) {
  EpisodeChunk c;
  c.first = first;
  for (int k = 0; k < n; ++k) {
    EpisodeRecord r;
    r.episode = first + k;
    r.robot = "social-forces";
    r.scenario = "evaluation";
    r.end_state = EndState::finished;
    r.duration_s = 1.5 + k;
    r.wall_s = 0.25;
    r.replan_wall_us.assign(100, 3.0f);
    r.step_wall_us.assign(50, 1.0f);
    c.records.push_back(r);
    TraceRow row;
    row.episode = first + k;
    c.traces.push_back({row, row});
  }
  return c;
}

}  // namespace

TEST_CASE("episode_chunk: kEpisodeChunk, or the test switch SALSA_EPISODE_CHUNK, which must be positive") {
  {
    const ChunkSwitch unset(nullptr);
    CHECK(episode_chunk() == kEpisodeChunk);
  }
  {
    const ChunkSwitch three("3");
    CHECK(episode_chunk() == 3);
  }
  for (const char* bad : {"0", "-2", "3x", "", "many"}) {
    const ChunkSwitch set(bad);
    CHECK(test::message_of<UsageError>([] { episode_chunk(); }) ==
          "SALSA_EPISODE_CHUNK '" + std::string(bad) +
              "': must be a positive number of episodes (a test switch; unset it for the default 1024)");
  }
}

TEST_CASE("chunked_run_memory_bytes: one chunk at the full cost, every episode at the kept cost") {
  const int steps = evaluation_env_params().world.max_steps();
  const double full = episode_memory_bytes(steps, true), kept = kept_record_bytes();
  CHECK(kept >= static_cast<double>(sizeof(EpisodeRecord)));
  CHECK(kept < full / 10);  // what a kept record costs is small beside an episode with traces
  CHECK(chunked_run_memory_bytes(10, 3, steps, true) == doctest::Approx(3 * full + 10 * kept));
  CHECK(chunked_run_memory_bytes(2, 3, steps, true) ==
        doctest::Approx(2 * full + 2 * kept));  // chunk > total
  CHECK(chunked_run_memory_bytes(10, 3, steps, false) ==
        doctest::Approx(3 * episode_memory_bytes(steps, false) + 10 * kept));
}

TEST_CASE("check_episode_memory: a count that holding every episode refused is accepted in chunks") {
  const int steps = evaluation_env_params().world.max_steps();
  const double limit = memory_limit_bytes(), full = episode_memory_bytes(steps, true);
  const long count = static_cast<long>(limit / full) + 1;
  REQUIRE(static_cast<double>(count) * full > limit);  // the estimate before chunks refused it
  CHECK(chunked_run_memory_bytes(count, kEpisodeChunk, steps, true) < limit);
  CHECK_NOTHROW(
      check_episode_memory("--episodes " + std::to_string(count), count, kEpisodeChunk, steps, true));
}

TEST_CASE("check_episode_memory: a count out of reach names both parts of the estimate") {
  const int steps = evaluation_env_params().world.max_steps();
  const long count = static_cast<long>(memory_limit_bytes() / kept_record_bytes()) + 1;
  const std::string msg = test::message_of<UsageError>(
      [&] { check_episode_memory("--episodes " + std::to_string(count), count, 1024, steps, true); });
  INFO(msg);
  CHECK(msg.find("--episodes " + std::to_string(count) + ": needs about ") == 0);
  REQUIRE(kept_record_bytes() < 1e3);                 // written in B
  REQUIRE(episode_memory_bytes(steps, true) >= 1e3);  // in kB
  REQUIRE(episode_memory_bytes(steps, true) < 1e6);
  const auto kept = static_cast<long>(std::lround(kept_record_bytes()));
  const auto full = static_cast<long>(std::lround(episode_memory_bytes(steps, true) / 1e3));
  CHECK(msg.find("of memory (" + std::to_string(count) + " episode records kept for summary.md at " +
                 std::to_string(kept) + " B each, and a chunk of 1024 episodes in flight at up to " +
                 std::to_string(full) + " kB each with traces), more than the ") != std::string::npos);
  CHECK(msg.find(" of this machine; lower --episodes") != std::string::npos);
}

TEST_CASE("EpisodeFileStream: the rows of every chunk in order, the records kept without solver timings") {
  const fs::path dir = test::fresh_dir("cli_episode_stream");
  ResultFileOptions options;
  options.wall_time = false;
  std::vector<EpisodeRecord> all;
  std::vector<std::vector<TraceRow>> all_traces;
  {
    EpisodeFileStream stream(dir, 5, true, options);
    for (const auto& [first, n] : {std::pair{0, 3}, std::pair{3, 2}}) {
      EpisodeChunk c = sample_chunk(first, n);
      all.insert(all.end(), c.records.begin(), c.records.end());
      all_traces.insert(all_traces.end(), c.traces.begin(), c.traces.end());
      stream.consume(c);
      CHECK(c.traces.empty());  // freed once written
    }
    CHECK_FALSE(fs::exists(dir / "episodes.csv"));
    const std::vector<EpisodeRecord>& kept = stream.commit();
    REQUIRE(kept.size() == 5);
    for (int k = 0; k < 5; ++k) {
      CHECK(kept[k].episode == k);
      CHECK(kept[k].duration_s == all[k].duration_s);
      CHECK(kept[k].replan_wall_us.capacity() == 0);
      CHECK(kept[k].step_wall_us.capacity() == 0);
    }
  }
  write_episodes_csv(dir / "whole_episodes.csv", all, options);
  write_traces_csv(dir / "whole_traces.csv", all, all_traces);
  CHECK(test::read_text(dir / "episodes.csv") == test::read_text(dir / "whole_episodes.csv"));
  CHECK(test::read_text(dir / "traces.csv") == test::read_text(dir / "whole_traces.csv"));
  fs::create_directories(dir / "no_traces");
  {
    EpisodeFileStream stream(dir / "no_traces", 2, false, options);
    EpisodeChunk c = sample_chunk(0, 2);
    c.traces.clear();  // a run without traces hands over none
    stream.consume(c);
  }  // without commit(): nothing in place
  CHECK(fs::is_empty(dir / "no_traces"));
  {
    EpisodeFileStream stream(dir / "no_traces", 2, false, options);
    EpisodeChunk c = sample_chunk(0, 2);
    c.traces.clear();
    stream.consume(c);
    CHECK(stream.commit().size() == 2);
  }
  CHECK(fs::exists(dir / "no_traces" / "episodes.csv"));
  CHECK_FALSE(fs::exists(dir / "no_traces" / "traces.csv"));
}
