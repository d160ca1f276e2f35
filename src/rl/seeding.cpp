#include "salsa/rl/seeding.hpp"

namespace salsa {

std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

std::uint64_t episode_seed(std::uint64_t run_seed, std::uint64_t index) {
  return mix_seed(mix_seed(run_seed) ^ (index * 0xD1B54A32D192ED03ULL));
}

std::mt19937_64 make_rng(std::uint64_t seed, RngStream stream) {
  return std::mt19937_64(mix_seed(seed + 0x632BE59BD9B4E019ULL * static_cast<std::uint64_t>(stream)));
}

}  // namespace salsa
