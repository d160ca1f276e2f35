// The one standard-normal draw of salsa: Marsaglia's polar method on 53-bit
// uniforms of std::mt19937_64. Portable (std::normal_distribution is
// implementation-defined), and no state is cached between calls: a stream of
// draws depends only on the generator's state and the number asked for.
#pragma once

#include <cstdint>
#include <random>
#include <cstddef>

namespace salsa {

// Two independent N(0, 1) numbers from one accepted point of the polar method.
struct NormalPair {
  double first = 0.0;   // [-] u * sqrt(-2 ln s / s)
  double second = 0.0;  // [-] v * sqrt(-2 ln s / s)
};

// Draws one pair: u, v uniform in [-1, 1) from (rng() >> 11) * 2^-52 - 1,
// rejected until 0 < s = u^2 + v^2 < 1.
NormalPair draw_normal_pair(std::mt19937_64& rng);

// Fills out[0, count) in order with N(0, 1) draws, two per pair (an odd count
// drops the last pair's second number). An Eigen matrix is filled in storage order.
void draw_standard_normals(double* out, std::size_t count, std::mt19937_64& rng);

// The same draws rounded to float (each computed in double, then cast).
void draw_standard_normals(float* out, std::size_t count, std::mt19937_64& rng);

}  // namespace salsa
