#include "salsa/rl/episode_chunks.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "salsa/rl/distributed.hpp"

namespace salsa {

namespace {

// The detailed traces of one chunk: the request's slots in [first, first +
// count), counted from `first`, and where each goes in the run's request.
struct ChunkDetail {
  std::vector<int> slots;            // [-] chunk slots (0: run slot `first`)
  std::vector<std::size_t> entries;  // [-] index into the run's detail.out per slot
};

// The part of `detail` that falls into the chunk [first, first + count).
ChunkDetail chunk_detail(const DetailRequest& detail, int first, int count) {
  ChunkDetail c;
  if (detail.out == nullptr) return c;
  for (std::size_t i = 0; i < detail.slots.size(); ++i) {
    const int slot = detail.slots[i];
    if (slot < first || slot >= first + count) continue;
    c.slots.push_back(slot - first);
    c.entries.push_back(i);
  }
  return c;
}

}  // namespace

ParallelSummary run_in_chunks(int total, int chunk, bool traces, const DetailRequest& detail,
                              const EpisodeRangeRunner& run,
                              const std::function<void(EpisodeChunk&)>& consume,
                              const std::function<void(int)>& progress) {
  if (chunk < 1)
    throw std::invalid_argument("run_in_chunks: a chunk of " + std::to_string(chunk) +
                                " episodes; give at least 1");
  if (total < 0) throw std::invalid_argument("run_in_chunks: " + std::to_string(total) + " episodes");
  if (detail.out != nullptr) {
    check_detail_slots(detail.slots, total);
    detail.out->assign(detail.slots.size(), {});
  }
  refuse_on_ranks(detail.out != nullptr && !detail.slots.empty(), "detailed traces (--trace-detail)");
  ParallelSummary summary;
  for (int first = 0; first < total; first += std::min(chunk, total - first)) {
    EpisodeChunk c;
    c.first = first;
    const int count = std::min(chunk, total - first);
    const ChunkDetail part = chunk_detail(detail, first, count);
    std::vector<EpisodeDetail> details;
    ParallelSummary s;
    c.records = run(
        first, count, traces ? &c.traces : nullptr,
        [&](int done) {
          if (progress) progress(first + done);
        },
        &s, DetailRequest{part.slots, detail.out != nullptr ? &details : nullptr});
    if (c.records.size() != static_cast<std::size_t>(count) ||
        (traces && c.traces.size() != c.records.size()) ||
        (detail.out != nullptr && details.size() != part.slots.size()))
      throw std::logic_error("run_in_chunks: the runner of " + std::to_string(count) + " slots from " +
                             std::to_string(first) + " returned " + std::to_string(c.records.size()) +
                             " records, " + std::to_string(c.traces.size()) + " traces and " +
                             std::to_string(details.size()) + " of " + std::to_string(part.slots.size()) +
                             " detailed traces");
    for (std::size_t j = 0; j < part.entries.size(); ++j) {
      details[j].slot += first;  // the run slot, as one unchunked run numbers it
      (*detail.out)[part.entries[j]] = std::move(details[j]);
    }
    summary.threads_given = s.threads_given;
    summary.threads_used = std::max(summary.threads_used, s.threads_used);
    summary.wall_s += s.wall_s;
    consume(c);
  }
  return summary;
}

void drop_wall_samples(EpisodeRecord& record) {
  std::vector<float>().swap(record.replan_wall_us);
  std::vector<float>().swap(record.step_wall_us);
}

}  // namespace salsa
