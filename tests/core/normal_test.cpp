#include "salsa/core/normal.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

using namespace salsa;

TEST_CASE("the normal stream of a seed is pinned (portable across standard libraries)") {
  std::mt19937_64 rng(42);
  double d[5];
  draw_standard_normals(d, 5, rng);
  // Values of this implementation on glibc/libstdc++; a change here changes every
  // trained result. Tolerance: the last bits may differ with FMA contraction.
  const double expected[5] = {1.2938204232729367, 0.70498826642085988, 0.39797739618378869,
                              -0.57409480672026136, 1.1185550524574781};
  for (int i = 0; i < 5; ++i) CHECK(d[i] == doctest::Approx(expected[i]).epsilon(1e-12));
  // Three pairs were drawn (the fifth number's partner dropped, not cached).
  CHECK(rng() == 5052085463162682550ull);
}

TEST_CASE("draws come in pairs and no state is carried between calls") {
  std::mt19937_64 a(7), b(7);
  double one[4];
  draw_standard_normals(one, 4, a);
  const NormalPair p = draw_normal_pair(b);
  const NormalPair q = draw_normal_pair(b);
  CHECK(one[0] == p.first);
  CHECK(one[1] == p.second);
  CHECK(one[2] == q.first);
  CHECK(one[3] == q.second);
  // An odd count drops the last second number: 3 draws consume 2 pairs, like 4.
  std::mt19937_64 c(7), d(7);
  double three[3], four[4];
  draw_standard_normals(three, 3, c);
  draw_standard_normals(four, 4, d);
  CHECK(three[2] == four[2]);
  CHECK(c() == d());
  std::mt19937_64 e(7);
  draw_standard_normals(static_cast<double*>(nullptr), 0, e);  // nothing drawn
  CHECK(e() == std::mt19937_64(7)());
}

TEST_CASE("the float draws are the double draws rounded") {
  std::mt19937_64 a(3), b(3);
  std::vector<double> d(101);
  std::vector<float> f(101);
  draw_standard_normals(d.data(), d.size(), a);
  draw_standard_normals(f.data(), f.size(), b);
  for (std::size_t i = 0; i < d.size(); ++i) CHECK(f[i] == static_cast<float>(d[i]));
}

TEST_CASE("the draws have the moments of N(0, 1)") {
  std::mt19937_64 rng(11);
  std::vector<double> x(200000);
  draw_standard_normals(x.data(), x.size(), rng);
  double sum = 0.0, sq = 0.0;
  long within_one = 0;
  for (double v : x) {
    REQUIRE(std::isfinite(v));
    sum += v;
    sq += v * v;
    within_one += std::abs(v) < 1.0 ? 1 : 0;
  }
  const double n = static_cast<double>(x.size());
  const double mean = sum / n;
  CHECK(std::abs(mean) < 0.01);                        // sd of the mean: 0.0022
  CHECK(std::abs(sq / n - mean * mean - 1.0) < 0.02);  // sd of the variance: 0.0032
  CHECK(std::abs(static_cast<double>(within_one) / n - 0.682689) < 0.005);
}
