// trace_detail.bin: the detailed traces of a run's chosen episodes
// (`--trace-detail`, rl/episode_detail.hpp) in one little-endian binary file
// with an FNV-1a 64 checksum, written all-or-nothing. `salsa replay` reads it.
//
// Layout (docs/replay.md has the same table; f32/f64 IEEE, i32/u32/u64 integers):
//   magic "SALSATRD" (8 bytes), version u32 (kTraceDetailVersion)
//   plan_rows P u32, belief_points N u32, plan_stride R u32 (belief point k meets plan row R (k+1) - 1)
//   dt_s, width_m, length_m, collision_distance_m, wheelbase_m: f64 each
//   episodes u32, then per episode:
//     episode u32, seed u64, scenario, robot, kind of agent 0, kind of agent 1 (strings: u32 length, bytes)
//     threshold of agent 0, of agent 1: f64 (NaN: not a CEI pedestrian)
//     steps u32, then per step and agent 0, 1:
//       moved u8 (0: absent or finished, nothing follows)
//       x, y, heading, v_lon, v_lat, u0, u1, u2, plan_mean_x: f32 (traces.csv's meaning; NaN: n/a)
//       when the agent's kind is "cei":
//         flags u8 (1 solved, 2 replanned, 4 solve failed), termination u8, evaluations u32
//         risk_before: risk, collision part, side part f32, arg max i32; risk_after: the same
//         observed other: x, y, v_lon, v_lat, heading f32
//         plan: P x (x, y) f32; belief: N x (mu0..2, sd0..2, weight0..2, y) f32
//   checksum u64 (FNV-1a 64 of every byte before it)
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "salsa/rl/episode_detail.hpp"
#include "salsa/rl/episode_record.hpp"

namespace salsa {

constexpr std::uint32_t kTraceDetailVersion = 1;  // [-] layout version of trace_detail.bin

// The run's constants a reader needs to draw the traces.
struct TraceDetailHeader {
  int plan_rows = 140;                 // [-] P, rows of the rolled-out plan (MODEL 3)
  int belief_points = 28;              // [-] N, belief points (MODEL 3)
  int plan_stride = 5;                 // [-] R, simulation steps per planning step (MODEL 3)
  double dt_s = 0.05;                  // [s] simulation step (MODEL 1)
  double width_m = 2.5;                // [m] sidewalk width W (MODEL 1)
  double length_m = 15.0;              // [m] sidewalk length L (MODEL 1)
  double collision_distance_m = 0.25;  // [m] centre distance of a collision (MODEL 1)
  double wheelbase_m = 0.5;            // [m] the bicycle robot's wheelbase (MODEL 5.1)
};

// One episode of the file.
struct TraceDetailEpisode {
  int episode = 0;                                // [-] episode index in its run
  std::uint64_t seed = 0;                         // [-] the episode's seed (episodes.csv's `seed`)
  std::string scenario;                           // episodes.csv's `scenario`
  std::string robot;                              // episodes.csv's `robot`
  std::array<std::string, 2> kinds;               // EpisodeDetail::kinds
  std::array<double, 2> thresholds = {0.0, 0.0};  // [-] theta per agent; NaN: not a CEI pedestrian
  std::vector<DetailStep> steps;                  // one per simulated step
};

// A whole file.
struct TraceDetailFile {
  TraceDetailHeader header;
  std::vector<TraceDetailEpisode> episodes;
};

// The header of a run with these parameters.
TraceDetailHeader trace_detail_header(const SidewalkParams& world, const CeiParams& cei, double wheelbase_m);

// Writes the detailed traces atomically (tmp + rename); details[i].slot
// indexes `records` (its episode, seed, scenario, robot and thresholds).
// Throws std::invalid_argument when a slot or a plan/belief size does not fit.
void write_trace_detail(const std::filesystem::path& path, const TraceDetailHeader& header,
                        const std::vector<EpisodeRecord>& records, const std::vector<EpisodeDetail>& details);

// Reads a file written by write_trace_detail. Throws std::runtime_error naming
// the file: missing, not a trace_detail file, another version, truncated, corrupt.
TraceDetailFile read_trace_detail(const std::filesystem::path& path);

}  // namespace salsa
