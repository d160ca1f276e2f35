#include "salsa/train/noise_table.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "salsa/core/normal.hpp"

using namespace salsa;

TEST_CASE("noise table: the default size is max(2^20, 32 n)") {
  CHECK(default_noise_table_size(1) == 1048576);
  CHECK(default_noise_table_size(32768) == 1048576);
  CHECK(default_noise_table_size(137732) == 4407424);
}

TEST_CASE("noise table: the values are the draw_standard_normals stream of its seed, rounded to float") {
  const NoiseTable table(1001, 42);
  std::mt19937_64 rng(42);
  std::vector<double> expected(1001);
  draw_standard_normals(expected.data(), expected.size(), rng);
  const auto all = table.window(0, 1001);
  for (long i = 0; i < 1001; ++i) CHECK(all(i) == static_cast<float>(expected[static_cast<std::size_t>(i)]));
  CHECK(table.seed() == 42);
  CHECK(table.size() == 1001);
}

TEST_CASE("noise table: a window is the slice at its offset") {
  const NoiseTable table(100, 3);
  const auto all = table.window(0, 100);
  const auto w = table.window(37, 5);
  REQUIRE(w.size() == 5);
  for (long i = 0; i < 5; ++i) CHECK(w(i) == all(37 + i));
  CHECK(table.window(95, 5)(4) == all(99));
}

TEST_CASE("noise table: offsets are rng() modulo size - n + 1 and cover the table") {
  const NoiseTable table(10, 1);
  std::mt19937_64 a(9), b(9);
  std::vector<int> hits(8, 0);
  for (int i = 0; i < 2000; ++i) {
    const long o = table.draw_offset(a, 3);
    CHECK(o == static_cast<long>(b() % 8));
    REQUIRE(o >= 0);
    REQUIRE(o <= 7);
    ++hits[static_cast<std::size_t>(o)];
  }
  for (int h : hits) CHECK(h > 150);  // 250 expected per offset
  std::mt19937_64 c(1);
  CHECK(table.draw_offset(c, 10) == 0);  // n = size: one window
}

TEST_CASE("noise table: the values are standard normal and shifted windows are uncorrelated") {
  const NoiseTable table(1 << 20, 5);
  const auto all = table.window(0, table.size());
  const double mean = all.cast<double>().mean();
  const double var = all.cast<double>().squaredNorm() / static_cast<double>(table.size()) - mean * mean;
  CHECK(std::abs(mean) < 5e-3);
  CHECK(std::abs(var - 1.0) < 1e-2);
  const long n = 100000;
  const double corr = table.window(0, n).cast<double>().dot(table.window(1, n).cast<double>()) / n;
  CHECK(std::abs(corr) < 0.02);  // 1/sqrt(n) = 0.003
}

TEST_CASE("noise table: bad sizes, dimensions and windows are refused with a message") {
  CHECK_THROWS_WITH_AS(NoiseTable(0, 1), doctest::Contains("size 0 is not positive"), std::invalid_argument);
  const NoiseTable table(10, 1);
  std::mt19937_64 rng(1);
  CHECK_THROWS_WITH_AS(table.draw_offset(rng, 11),
                       doctest::Contains("dimension 11 does not fit a table of 10"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(table.draw_offset(rng, 0), doctest::Contains("dimension 0"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(table.window(8, 3), doctest::Contains("[8, 11) leaves a table of 10"),
                       std::out_of_range);
  CHECK_THROWS_WITH_AS(table.window(-1, 3), doctest::Contains("leaves a table"), std::out_of_range);
}

TEST_CASE("noise table: make_noise_table resolves size 0 to the default") {
  CHECK(make_noise_table(0, 10, 1)->size() == 1048576);
  CHECK(make_noise_table(64, 10, 1)->size() == 64);
}
