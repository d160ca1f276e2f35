// Per-episode randomness: every episode draws from generators seeded by
// (run seed, episode index, stream), never from a shared one (DESIGN: determinism).
#pragma once

#include <cstdint>
#include <random>

namespace salsa {

// SplitMix64 finaliser: a well-mixed 64-bit hash.
std::uint64_t mix_seed(std::uint64_t x);

// The seed of episode `index` of a run seeded with `run_seed`.
std::uint64_t episode_seed(std::uint64_t run_seed, std::uint64_t index);

// Independent streams of one episode (one per agent, one for randomisation).
enum class RngStream : std::uint64_t { randomisation = 0, agent0 = 1, agent1 = 2, policy = 3 };

// A generator for one stream of one episode.
std::mt19937_64 make_rng(std::uint64_t episode_seed, RngStream stream);

}  // namespace salsa
