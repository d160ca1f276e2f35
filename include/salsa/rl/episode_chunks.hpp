// A long run of episodes in fixed chunks (`salsa simulate`, `salsa evaluate`):
// the slots 0 .. total - 1 are run `chunk` at a time on the one parallel loop
// (distributed_for, through a range runner such as run_robot_episodes), and each
// chunk's records and traces are handed to the caller, in slot order, before the
// next chunk starts. So a caller that writes them out and keeps little holds one
// chunk's traces at a time, not the run's. The chunk size is a constant, not a
// function of the threads or ranks, and every slot's episode depends only on its
// index: the records are those of one unchunked run, whatever the chunk size.
#pragma once

#include <functional>
#include <vector>

#include "salsa/rl/episode_detail.hpp"
#include "salsa/rl/episode_record.hpp"
#include "salsa/rl/parallel.hpp"

namespace salsa {

inline constexpr int kEpisodeChunk = 1024;  // [-] slots per chunk of simulate and evaluate

// The results of one chunk: the slots first .. first + records.size() - 1.
struct EpisodeChunk {
  int first = 0;                              // [-] run slot of records[0]
  std::vector<EpisodeRecord> records;         // records[k]: slot first + k
  std::vector<std::vector<TraceRow>> traces;  // traces[k]: slot first + k; empty without traces
};

// Runs the slots first .. first + count - 1 of a run: fills one trace per slot
// when `traces` is given, calls progress(done) with the chunk's finished count,
// records the detailed traces of detail.slots (0: slot `first`) and sets
// `summary`; returns one record per slot. run_robot_episodes and
// run_pedestrian_episode_slots have this shape.
using EpisodeRangeRunner = std::function<std::vector<EpisodeRecord>(
    int first, int count, std::vector<std::vector<TraceRow>>* traces,
    const std::function<void(int)>& progress, ParallelSummary* summary, const DetailRequest& detail)>;

// Runs slots 0 .. total - 1 through `run`, `chunk` at a time, and calls
// consume(chunk) after each chunk (traces filled when `traces`). detail.slots
// are run slots; detail.out gets one entry per slot in their order, its `slot`
// the run slot (as prepare_detail does for one unchunked run). progress(done)
// counts the run's finished slots. Returns the loops' summary, their wall times
// added. Throws std::invalid_argument for a chunk below 1, a negative total, a
// detail slot out of range or listed twice, or detailed traces on more than one
// MPI rank; all before the first episode.
ParallelSummary run_in_chunks(int total, int chunk, bool traces, const DetailRequest& detail,
                              const EpisodeRangeRunner& run,
                              const std::function<void(EpisodeChunk&)>& consume,
                              const std::function<void(int)>& progress = {});

// Frees a record's solver timings (replan_wall_us, step_wall_us: benchmarks
// read them, no result file does), so that a record kept for a summary holds
// no more than its fixed size and its two names.
void drop_wall_samples(EpisodeRecord& record);

}  // namespace salsa
