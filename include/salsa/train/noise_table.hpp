// The shared noise table of Salimans et al. (2017, sec. 2.1 and their
// evolution-strategies-starter code): one block of N(0, 1) floats drawn once
// from a seed; a perturbation of dimension n is the window [offset, offset + n)
// of the table, so a candidate is its offset (one draw of the generator) and
// never needs its own n normals. Windows at different offsets are shifted
// copies of i.i.d. draws: their inner product has mean 0, so they are
// uncorrelated as vectors. The table is immutable and shared by the copies of
// a strategy (read_state works on a copy).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

namespace salsa {

// The default table size for perturbations of dimension n: max(2^20, 32 n)
// floats (4 MB at small n; 17.6 MB, ~0.2 s to draw, at the policy's n = 137,732).
long default_noise_table_size(long n);

// An immutable table of N(0, 1) floats (draw_standard_normals, each drawn in double and rounded).
class NoiseTable {
 public:
  // Draws `size` floats from std::mt19937_64(seed). Throws std::invalid_argument when size < 1.
  NoiseTable(long size, std::uint64_t seed);

  long size() const { return static_cast<long>(values_.size()); }
  std::uint64_t seed() const { return seed_; }
  // An offset uniform in [0, size - n] (rng() modulo size - n + 1: portable, bias < 2^-40 here).
  // Throws std::invalid_argument when n < 1 or n > size.
  long draw_offset(std::mt19937_64& rng, long n) const;
  // The window [offset, offset + n); throws std::out_of_range when it leaves the table.
  Eigen::Map<const Eigen::VectorXf> window(long offset, long n) const;

 private:
  std::vector<float> values_;
  std::uint64_t seed_ = 0;
};

// A table shared by a strategy and its copies.
using SharedNoiseTable = std::shared_ptr<const NoiseTable>;

// make_shared of a NoiseTable of `size` (0: default_noise_table_size(n)) for dimension n.
SharedNoiseTable make_noise_table(long size, long n, std::uint64_t seed);

}  // namespace salsa
