// Per-episode randomness (DESIGN: determinism): SplitMix64 against its published
// test vector, episode seeds from (run seed, index) and the per-stream generators.
#include "salsa/rl/seeding.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

using namespace salsa;

TEST_CASE("mix_seed is the SplitMix64 output for that state (published test vector)") {
  // SplitMix64 seeded 1234567 gives 6457827717110365317, 3203168211198807973, ...
  // (Vigna's splitmix64.c); output n uses state seed + n * 0x9E3779B97F4A7C15.
  CHECK(mix_seed(1234567) == 6457827717110365317ULL);
  CHECK(mix_seed(1234567 + 0x9E3779B97F4A7C15ULL) == 3203168211198807973ULL);
  CHECK(mix_seed(0) == 0xE220A8397B1DCDAFULL);  // the first output of seed 0
}

TEST_CASE("episode_seed: pinned values (a change here changes every committed result)") {
  CHECK(episode_seed(1, 0) == 0x5e41ab087439611eULL);
  CHECK(episode_seed(1, 1) == 0x23a7f6b5d2d552d8ULL);
  CHECK(episode_seed(2, 0) == 0x64684c4f0fd784b4ULL);
  CHECK(episode_seed(42, 7) == 0x0d4471d7a7c7c61cULL);
  CHECK(episode_seed(0, 0) == 0xa706dd2f4d197e6fULL);
  CHECK(episode_seed(~0ULL, ~0ULL) == 0xd36246362806b052ULL);
}

TEST_CASE("episode_seed: distinct over runs and indices, not a function of run + index") {
  std::set<std::uint64_t> seen;
  for (std::uint64_t run : {0ULL, 1ULL, 2ULL, 3ULL, 1000ULL})
    for (std::uint64_t i = 0; i < 4000; ++i) seen.insert(episode_seed(run, i));
  CHECK(seen.size() == 5 * 4000);
  // (run, index + 1) and (run + 1, index) are different episodes.
  for (std::uint64_t i = 0; i < 100; ++i) CHECK(episode_seed(1, i + 1) != episode_seed(2, i));
  // Swapping run and index gives another seed.
  CHECK(episode_seed(3, 5) != episode_seed(5, 3));
}

TEST_CASE("episode_seed: neighbouring indices differ in about half their bits") {
  // A weak mixer (run ^ index, or one multiply) would flip few bits between
  // consecutive indices; SplitMix64 flips 32 on average.
  double flipped = 0.0;
  const int n = 2000;
  for (std::uint64_t i = 0; i < n; ++i) flipped += std::popcount(episode_seed(7, i) ^ episode_seed(7, i + 1));
  CHECK(flipped / n == doctest::Approx(32.0).epsilon(0.03));
}

TEST_CASE("episode_seed is a pure function: any order of calls gives the same seeds") {
  std::vector<std::uint64_t> forward, backward(500);
  for (std::uint64_t i = 0; i < 500; ++i) forward.push_back(episode_seed(9, i));
  for (std::uint64_t i = 500; i-- > 0;) backward[i] = episode_seed(9, i);
  CHECK(forward == backward);
  std::vector<std::uint64_t> order(500);
  for (std::uint64_t i = 0; i < 500; ++i) order[i] = (i * 173) % 500;  // a permutation
  for (std::uint64_t i : order) CHECK(episode_seed(9, i) == forward[i]);
}

TEST_CASE("make_rng: pinned first draws of every stream of episode (1, 0)") {
  const std::uint64_t seed = episode_seed(1, 0);
  const std::pair<RngStream, std::uint64_t> first[] = {
      {RngStream::randomisation, 0xbb7c2391bdee75b3ULL},
      {RngStream::agent0, 0xf0a1dc78c2489f27ULL},
      {RngStream::agent1, 0x50ad0907ea319ea8ULL},
      {RngStream::policy, 0x74eabe25ee03cfb4ULL},
  };
  for (const auto& [stream, value] : first) {
    std::mt19937_64 g = make_rng(seed, stream);
    CHECK(g() == value);
  }
  std::mt19937_64 g = make_rng(seed, RngStream::agent0);
  g();
  CHECK(g() == 0xf98a1d48c58b12adULL);
}

TEST_CASE("make_rng: streams of one episode are independent, and each is reproducible") {
  const std::uint64_t seed = episode_seed(5, 11);
  std::set<std::uint64_t> firsts;
  for (RngStream s : {RngStream::randomisation, RngStream::agent0, RngStream::agent1, RngStream::policy}) {
    std::mt19937_64 a = make_rng(seed, s), b = make_rng(seed, s);
    for (int i = 0; i < 10; ++i) CHECK(a() == b());
    firsts.insert(make_rng(seed, s)());
  }
  CHECK(firsts.size() == 4);
  // Stream k of one episode is not stream k' of a neighbouring episode.
  CHECK(make_rng(episode_seed(5, 12), RngStream::randomisation)() != make_rng(seed, RngStream::agent0)());
  // Drawing from one stream does not move another.
  std::mt19937_64 agent0 = make_rng(seed, RngStream::agent0);
  std::mt19937_64 agent1 = make_rng(seed, RngStream::agent1);
  for (int i = 0; i < 1000; ++i) agent0();
  CHECK(agent1() == make_rng(seed, RngStream::agent1)());
}
