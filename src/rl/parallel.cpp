#include "salsa/rl/parallel.hpp"
#include "salsa/core/clock.hpp"

#include <atomic>
#include <chrono>
#include <exception>

#include <omp.h>

namespace salsa {

int resolve_threads(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

ParallelSummary parallel_for(int count, int threads, const std::function<void(int)>& body,
                             const std::function<void(int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  ParallelSummary summary;
  summary.threads_given = threads;
  const int used = resolve_threads(threads);
  std::exception_ptr first_error;
  std::atomic<bool> failed{false};
  int done = 0;
  int threads_seen = 1;
#pragma omp parallel for schedule(dynamic, 1) num_threads(used)
  for (int i = 0; i < count; ++i) {
    if (failed.load(std::memory_order_relaxed)) continue;
    try {
      body(i);
    } catch (...) {
#pragma omp critical(salsa_parallel_error)
      if (!first_error) first_error = std::current_exception();
      failed.store(true);
    }
#pragma omp critical(salsa_parallel_progress)
    {
      ++done;
      threads_seen = omp_get_num_threads();
      if (progress && !failed.load()) {
        try {
          progress(done);
        } catch (...) {
          if (!first_error) first_error = std::current_exception();
          failed.store(true);
        }
      }
    }
  }
  summary.threads_used = threads_seen;
  summary.wall_s = seconds_since(t0);
  if (first_error) std::rethrow_exception(first_error);
  return summary;
}

}  // namespace salsa
