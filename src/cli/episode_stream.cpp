#include "episode_stream.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cli_common.hpp"
#include "salsa/core/mpi.hpp"

namespace salsa::cli {

namespace {

// [B] heap of one name longer than std::string's inline buffer: malloc's block
// for up to 55 characters on glibc (the names of salsa are under 30).
constexpr double kNameHeapBytes = 64;

// "576 B", "82 kB": a per-episode size for a message (format_bytes starts at MB).
std::string format_episode_bytes(double bytes) {
  char buf[32];
  if (bytes < 1e3) std::snprintf(buf, sizeof buf, "%.0f B", bytes);
  else if (bytes < 1e6) std::snprintf(buf, sizeof buf, "%.0f kB", bytes / 1e3);
  else return format_bytes(bytes);
  return buf;
}

}  // namespace

int episode_chunk() {
  const char* text = std::getenv("SALSA_EPISODE_CHUNK");
  if (text == nullptr) return kEpisodeChunk;
  int v = 0;
  const char* end = text + std::strlen(text);
  const auto [stop, ec] = std::from_chars(text, end, v);
  if (ec != std::errc() || stop != end || v < 1)
    throw UsageError("SALSA_EPISODE_CHUNK '" + std::string(text) +
                     "': must be a positive number of episodes (a test switch; unset it for the default " +
                     std::to_string(kEpisodeChunk) + ")");
  return v;
}

double kept_record_bytes() { return static_cast<double>(sizeof(EpisodeRecord)) + 2 * kNameHeapBytes; }

double chunked_run_memory_bytes(long total, int chunk, int max_steps, bool traces) {
  const double in_flight = static_cast<double>(std::min<long>(std::max(chunk, 1), std::max(total, 0L)));
  return in_flight * episode_memory_bytes(max_steps, traces) +
         static_cast<double>(std::max(total, 0L)) * kept_record_bytes();
}

void check_episode_memory(const std::string& what, long total, int chunk, int max_steps, bool traces) {
  const long in_flight = std::min<long>(chunk, total);
  check_memory(what, chunked_run_memory_bytes(total, chunk, max_steps, traces),
               std::to_string(total) + " episode records kept for summary.md at " +
                   format_episode_bytes(kept_record_bytes()) + " each, and a chunk of " +
                   std::to_string(in_flight) + " episodes in flight at up to " +
                   format_episode_bytes(episode_memory_bytes(max_steps, traces)) + " each" +
                   (traces ? " with traces" : ""),
               "lower --episodes");
}

EpisodeFileStream::EpisodeFileStream(const std::filesystem::path& dir, long total, bool traces,
                                     const ResultFileOptions& options) {
  if (!mpi::is_root()) return;  // rank 0 alone writes
  episodes_.emplace(dir / "episodes.csv", options);
  if (traces) traces_.emplace(dir / "traces.csv");
  kept_.reserve(static_cast<std::size_t>(std::max(total, 0L)));
}

void EpisodeFileStream::consume(EpisodeChunk& chunk) {
  if (!episodes_) return;
  for (std::size_t k = 0; k < chunk.records.size(); ++k) {
    episodes_->write(chunk.records[k]);
    if (traces_) traces_->write(chunk.records[k], chunk.traces.at(k));
  }
  for (EpisodeRecord& r : chunk.records) {
    drop_wall_samples(r);
    kept_.push_back(std::move(r));
  }
  std::vector<std::vector<TraceRow>>().swap(chunk.traces);
}

const std::vector<EpisodeRecord>& EpisodeFileStream::commit() {
  if (episodes_) episodes_->commit();
  if (traces_) traces_->commit();
  return kept_;
}

}  // namespace salsa::cli
