// The one parallel loop: every item once in its own slot, errors caught and
// rethrown after the loop, progress counted, the same results on 1 and 2 threads.
#include "salsa/rl/parallel.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <random>
#include <stdexcept>
#include <vector>

#include <omp.h>

#include "salsa/rl/seeding.hpp"

using namespace salsa;

namespace {

// Item i's result: draws from its own generator, seeded from (run seed, i).
std::vector<double> run_items(int count, int threads, ParallelSummary* summary) {
  std::vector<double> out(count);
  const ParallelSummary s = parallel_for(count, threads, [&](int i) {
    std::mt19937_64 rng = make_rng(episode_seed(17, static_cast<std::uint64_t>(i)), RngStream::policy);
    double sum = 0.0;
    for (int k = 0; k < 1000 + 100 * (i % 5); ++k) sum += std::uniform_real_distribution<double>()(rng);
    out[i] = sum;
  });
  if (summary != nullptr) *summary = s;
  return out;
}

}  // namespace

TEST_CASE("every item runs once, and 1 and 2 threads give identical results") {
  ParallelSummary s1, s2;
  const std::vector<double> one = run_items(33, 1, &s1), two = run_items(33, 2, &s2);
  CHECK(one == two);
  CHECK(s1.threads_given == 1);
  CHECK(s1.threads_used == 1);
  CHECK(s2.threads_given == 2);
  CHECK(s2.threads_used == 2);
  CHECK(s2.wall_s >= 0.0);
  std::vector<std::atomic<int>> runs(50);
  parallel_for(50, 2, [&](int i) { runs[i].fetch_add(1); });
  for (const auto& r : runs) CHECK(r.load() == 1);
}

TEST_CASE("progress counts finished items 1 .. count, one call each, in order") {
  for (int threads : {1, 2}) {
    std::vector<int> done;
    parallel_for(
        20, threads, [](int) {}, [&](int d) { done.push_back(d); });
    REQUIRE(done.size() == 20);
    for (int k = 0; k < 20; ++k) CHECK(done[k] == k + 1);
  }
}

TEST_CASE("an error in an item is rethrown after the loop, with its type and message") {
  CHECK_THROWS_WITH_AS(parallel_for(8, 2,
                                    [](int i) {
                                      if (i == 3) throw std::invalid_argument("episode 3 broke");
                                    }),
                       "episode 3 broke", std::invalid_argument);
}

TEST_CASE("after an error the remaining items are skipped and progress stops") {
  std::atomic<int> ran{0};
  std::vector<int> done;
  CHECK_THROWS_AS(parallel_for(
                      10, 1,
                      [&](int i) {
                        ran.fetch_add(1);
                        if (i == 2) throw std::runtime_error("item 2");
                      },
                      [&](int d) { done.push_back(d); }),
                  std::runtime_error);
  CHECK(ran.load() == 3);  // items 0, 1, 2 on one thread, then none
  CHECK(done == std::vector<int>{1, 2});
}

TEST_CASE("an error in the progress callback is rethrown after the loop too") {
  CHECK_THROWS_WITH(parallel_for(
                        4, 2, [](int) {},
                        [](int d) {
                          if (d == 2) throw std::runtime_error("progress broke");
                        }),
                    "progress broke");
}

TEST_CASE("no items: no call, no error, and 0 threads resolves to OpenMP's maximum") {
  int calls = 0;
  const ParallelSummary s = parallel_for(
      0, 2, [&](int) { ++calls; }, [&](int) { ++calls; });
  CHECK(calls == 0);
  CHECK(s.threads_given == 2);
  CHECK(resolve_threads(0) == omp_get_max_threads());
  CHECK(resolve_threads(3) == 3);
}
