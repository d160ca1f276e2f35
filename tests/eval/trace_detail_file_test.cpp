// trace_detail.bin: what is written is read back bit for bit, its size is the
// documented one, and a damaged, truncated or foreign file is refused by name.
#include "salsa/eval/trace_detail_file.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "salsa/rl/pedestrian_scenarios.hpp"
#include "test_util.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

// Two recorded scenario episodes (slots 1 and 0 of three) and their records.
struct Recorded {
  std::vector<EpisodeRecord> records;
  std::vector<EpisodeDetail> details;
  TraceDetailHeader header;
};
Recorded record_run() {
  SidewalkParams world;
  CeiParams cei;
  Recorded r;
  r.records = run_pedestrian_episodes(world, cei, {find_pedestrian_scenario("different_sides")}, 3, 8, 1,
                                      nullptr, {}, nullptr, DetailRequest{{1, 0}, &r.details});
  r.header = trace_detail_header(world, cei, 0.5);
  return r;
}

std::string bytes_of(const fs::path& p) { return test::read_text(p); }

void write_bytes(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

}  // namespace

TEST_CASE("trace_detail.bin reads back exactly what was written") {
  const Recorded r = record_run();
  const fs::path path = test::fresh_dir("trace_detail_roundtrip") / "trace_detail.bin";
  write_trace_detail(path, r.header, r.records, r.details);
  CHECK_FALSE(fs::exists(path.string() + ".tmp"));
  const TraceDetailFile f = read_trace_detail(path);
  CHECK(f.header.plan_rows == 140);
  CHECK(f.header.belief_points == 28);
  CHECK(f.header.plan_stride == 5);
  CHECK(f.header.width_m == 2.5);
  REQUIRE(f.episodes.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    const TraceDetailEpisode& e = f.episodes[i];
    const EpisodeRecord& rec = r.records[r.details[i].slot];
    const EpisodeDetail& d = r.details[i];
    CHECK(e.episode == rec.episode);
    CHECK(e.seed == rec.seed);
    CHECK(e.scenario == "different_sides");
    CHECK(e.robot == "cei");
    CHECK(e.kinds == std::array<std::string, 2>{"cei", "cei"});
    CHECK(e.thresholds[1] == rec.cei[1]->threshold);
    REQUIRE(e.steps.size() == d.steps.size());
    for (std::size_t k = 0; k < d.steps.size(); ++k)
      for (int a = 0; a < 2; ++a) {
        const AgentDetail &got = e.steps[k].agents[a], &want = d.steps[k].agents[a];
        REQUIRE(got.moved == want.moved);
        if (!want.moved) continue;
        CHECK(std::memcmp(&got.row, &want.row, sizeof(TraceRow)) == 0);  // every field, NaNs included
        REQUIRE(got.cei.has_value());
        CHECK(got.cei->flags == want.cei->flags);
        CHECK(got.cei->termination == want.cei->termination);
        CHECK(got.cei->evaluations == want.cei->evaluations);
        CHECK(got.cei->risk_before.argmax == want.cei->risk_before.argmax);
        CHECK(got.cei->risk_after.side_part == static_cast<float>(want.cei->risk_after.side_part));
        CHECK(got.cei->observed.heading == static_cast<float>(want.cei->observed.heading));
        CHECK(got.cei->plan == want.cei->plan);
        CHECK(got.cei->belief == want.cei->belief);
      }
  }
}

TEST_CASE("trace_detail.bin has the documented size: 2,335 bytes per CEI agent and step") {
  const Recorded r = record_run();
  const fs::path path = test::fresh_dir("trace_detail_size") / "trace_detail.bin";
  write_trace_detail(path, r.header, r.records, r.details);
  // Header 8 + 4 + 3 * 4 + 5 * 8 + 4; per episode 4 + 8 + 4 strings (4 + length) + 2 * 8 + 4;
  // per step and agent 1 byte, and when it moved 9 * 4 + the CEI part:
  // 1 + 1 + 4 + 2 * 16 + 5 * 4 + P * 8 + N * 40 = 2,298 bytes for P = 140, N = 28; checksum 8.
  std::uintmax_t expected = 8 + 4 + 12 + 40 + 4 + 8;
  for (const EpisodeDetail& d : r.details) {
    expected += 4 + 8 + 4 * 4 + std::string("different_sides").size() + 3 * 3 + 16 + 4;
    for (const DetailStep& s : d.steps)
      for (const AgentDetail& a : s.agents) expected += 1 + (a.moved ? 36 + 2298 : 0);
  }
  CHECK(fs::file_size(path) == expected);
}

TEST_CASE("a foreign, damaged, truncated or newer trace_detail.bin is refused with its name") {
  const Recorded r = record_run();
  const fs::path dir = test::fresh_dir("trace_detail_bad");
  const fs::path good = dir / "good.bin";
  write_trace_detail(good, r.header, r.records, r.details);
  const std::string bytes = bytes_of(good);

  const fs::path foreign = dir / "foreign.bin";
  write_bytes(foreign, "episode,seed\n0,1\n");
  CHECK(test::message_of<std::runtime_error>([&] { read_trace_detail(foreign); }) ==
        "'" + foreign.string() +
            "' is not a salsa trace_detail file (no SALSATRD magic); write one with `salsa simulate` or "
            "`salsa evaluate --trace-detail EPISODES`");

  const fs::path damaged = dir / "damaged.bin";
  std::string flipped = bytes;
  flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x10);
  write_bytes(damaged, flipped);
  CHECK(test::message_of<std::runtime_error>([&] { read_trace_detail(damaged); }).find("' is corrupt: ") !=
        std::string::npos);

  const fs::path truncated = dir / "truncated.bin";
  write_bytes(truncated, bytes.substr(0, bytes.size() - 100));
  CHECK(test::message_of<std::runtime_error>([&] {
          read_trace_detail(truncated);
        }).find("' is truncated: it ends inside the ") != std::string::npos);

  const fs::path newer = dir / "newer.bin";
  std::string v2 = bytes;
  v2[8] = 2;
  write_bytes(newer, v2);
  CHECK(test::message_of<std::runtime_error>([&] { read_trace_detail(newer); }) ==
        "'" + newer.string() +
            "' has trace_detail format version 2; this build reads version 1 (rerun the command that wrote "
            "it)");

  CHECK(test::message_of<std::runtime_error>([&] {
          read_trace_detail(dir / "missing.bin");
        }).find("missing.bin") != std::string::npos);
}

TEST_CASE("write_trace_detail refuses a slot outside the records and leaves no file") {
  const Recorded r = record_run();
  const fs::path path = test::fresh_dir("trace_detail_slot") / "trace_detail.bin";
  std::vector<EpisodeDetail> bad = r.details;
  bad[0].slot = 3;
  CHECK(test::error_of([&] { write_trace_detail(path, r.header, r.records, bad); }) ==
        "write_trace_detail: slot 3 is not one of the 3 records");
  CHECK_FALSE(fs::exists(path));
  TraceDetailHeader small = r.header;
  small.plan_rows = 10;
  CHECK(test::error_of([&] {
          write_trace_detail(path, small, r.records, r.details);
        }).find("holds 140 plan rows and 28 belief points; the header says 10 and 28") != std::string::npos);
  CHECK_FALSE(fs::exists(path));
  CHECK_FALSE(fs::exists(path.string() + ".tmp"));
}
