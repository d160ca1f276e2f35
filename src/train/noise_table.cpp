#include "salsa/train/noise_table.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "salsa/core/normal.hpp"

namespace salsa {

long default_noise_table_size(long n) { return std::max(1L << 20, 32 * n); }

NoiseTable::NoiseTable(long size, std::uint64_t seed) : seed_(seed) {
  if (size < 1)
    throw std::invalid_argument("NoiseTable: size " + std::to_string(size) +
                                " is not positive; pass at least the perturbation dimension");
  values_.resize(static_cast<std::size_t>(size));
  std::mt19937_64 rng(seed);
  draw_standard_normals(values_.data(), values_.size(), rng);
}

long NoiseTable::draw_offset(std::mt19937_64& rng, long n) const {
  if (n < 1 || n > size())
    throw std::invalid_argument("NoiseTable::draw_offset: dimension " + std::to_string(n) +
                                " does not fit a table of " + std::to_string(size()) +
                                " values; use a table of at least n values");
  const auto choices = static_cast<std::uint64_t>(size() - n + 1);
  return static_cast<long>(rng() % choices);
}

Eigen::Map<const Eigen::VectorXf> NoiseTable::window(long offset, long n) const {
  if (offset < 0 || n < 0 || offset > size() - n)
    throw std::out_of_range("NoiseTable::window: [" + std::to_string(offset) + ", " +
                            std::to_string(offset + n) + ") leaves a table of " + std::to_string(size()) +
                            " values");
  return Eigen::Map<const Eigen::VectorXf>(values_.data() + offset, n);
}

SharedNoiseTable make_noise_table(long size, long n, std::uint64_t seed) {
  return std::make_shared<const NoiseTable>(size > 0 ? size : default_noise_table_size(n), seed);
}

}  // namespace salsa
