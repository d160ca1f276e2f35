// The one parallel loop of salsa: OpenMP over independent work items
// (episodes, or (candidate, episode) pairs). STYLE rule 10.
#pragma once

#include <functional>
#include <string>

namespace salsa {

// How the loop ran.
struct ParallelSummary {
  int threads_given = 0;  // [-] requested threads; 0: auto
  int threads_used = 0;   // [-] threads OpenMP ran
  double wall_s = 0.0;    // [s] wall time of the loop
};

// Runs body(i) for i in [0, count) on `threads` OpenMP threads (0: all cores).
// Each item must write only its own result slot. An exception in any item is
// caught, the remaining items are skipped, and the first one is rethrown after
// the loop. `progress(done)` (optional) is called under a lock after each item.
ParallelSummary parallel_for(int count, int threads, const std::function<void(int)>& body,
                             const std::function<void(int)>& progress = {});

// Number of threads `threads` resolves to (0: OpenMP's maximum).
int resolve_threads(int threads);

}  // namespace salsa
