#include "salsa/core/normal.hpp"

#include <cmath>

namespace salsa {

namespace {

// Fills out[0, count) pair by pair, casting each double draw to S.
template <typename S>
void fill_normals(S* out, std::size_t count, std::mt19937_64& rng) {
  for (std::size_t i = 0; i < count; i += 2) {
    const NormalPair p = draw_normal_pair(rng);
    out[i] = static_cast<S>(p.first);
    if (i + 1 < count) out[i + 1] = static_cast<S>(p.second);
  }
}

}  // namespace

NormalPair draw_normal_pair(std::mt19937_64& rng) {
  constexpr double kScale = 1.0 / 4503599627370496.0;  // 2^-52: (rng() >> 11) * 2^-52 in [0, 2)
  double u = 0.0, v = 0.0, s = 0.0;
  do {
    u = static_cast<double>(rng() >> 11) * kScale - 1.0;  // [-1, 1)
    v = static_cast<double>(rng() >> 11) * kScale - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double factor = std::sqrt(-2.0 * std::log(s) / s);
  return {u * factor, v * factor};
}

void draw_standard_normals(double* out, std::size_t count, std::mt19937_64& rng) {
  fill_normals(out, count, rng);
}

void draw_standard_normals(float* out, std::size_t count, std::mt19937_64& rng) {
  fill_normals(out, count, rng);
}

}  // namespace salsa
