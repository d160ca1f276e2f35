// How `salsa simulate` and `salsa evaluate` hold a long run: the episodes run in
// chunks (rl/episode_chunks), each chunk's rows go to episodes.csv and traces.csv
// as it ends, and what is kept across chunks is each episode's record without its
// solver timings, for summary.md and trace_detail.bin. The memory check of both
// commands estimates exactly that.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "salsa/eval/result_files.hpp"
#include "salsa/rl/episode_chunks.hpp"

namespace salsa::cli {

// [-] slots per chunk: kEpisodeChunk, or N with the test-only switch
// SALSA_EPISODE_CHUNK=N (tests run tiny chunks through the binary). UsageError
// naming the switch when it is set to anything but a positive number.
int episode_chunk();

// [B] upper estimate of a record kept for the summaries (drop_wall_samples
// applied): its fixed size and the heap of its two names (robot, scenario).
double kept_record_bytes();

// [B] upper estimate of what a run of `total` episodes in chunks of `chunk`
// holds: one chunk at episode_memory_bytes(max_steps, traces) each, and
// kept_record_bytes() for every episode of the run.
double chunked_run_memory_bytes(long total, int chunk, int max_steps, bool traces);

// check_memory of such a run; `what` names the option ("--episodes 100"). The
// message gives both parts of the estimate.
void check_episode_memory(const std::string& what, long total, int chunk, int max_steps, bool traces);

// The receiving end of run_in_chunks: on rank 0 it writes each chunk's rows
// into DIR/episodes.csv and (with traces) DIR/traces.csv and keeps its records,
// solver timings dropped; on the other MPI ranks it writes and keeps nothing.
class EpisodeFileStream {
 public:
  // Opens the writers (rank 0) and reserves room for `total` kept records.
  EpisodeFileStream(const std::filesystem::path& dir, long total, bool traces,
                    const ResultFileOptions& options);

  // Writes the chunk's rows and moves its records into the kept ones; the
  // chunk's traces are freed.
  void consume(EpisodeChunk& chunk);

  // Commits the files (rank 0) and returns every kept record, in slot order
  // (empty on the other ranks).
  const std::vector<EpisodeRecord>& commit();

 private:
  std::optional<EpisodesCsvWriter> episodes_;  // rank 0 only
  std::optional<TracesCsvWriter> traces_;      // rank 0 with traces only
  std::vector<EpisodeRecord> kept_;            // every record so far, solver timings dropped
};

}  // namespace salsa::cli
