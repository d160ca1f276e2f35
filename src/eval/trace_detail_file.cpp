#include "salsa/eval/trace_detail_file.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "salsa/core/binary_io.hpp"

namespace salsa {

namespace {

constexpr char kMagic[8] = {'S', 'A', 'L', 'S', 'A', 'T', 'R', 'D'};
constexpr std::uint32_t kMaxString = 4096;       // [bytes] longest name the reader accepts
constexpr std::uint32_t kMaxSteps = 10'000'000;  // [-] most steps per episode the reader accepts
constexpr std::uint32_t kMaxRows = 100'000;      // [-] most plan rows / belief points the reader accepts

void write_f32(BinaryWriter& w, double v) {
  const float f = static_cast<float>(v);
  w.write_bytes(&f, sizeof f);
}

void write_u8(BinaryWriter& w, std::uint8_t v) { w.write_bytes(&v, 1); }

void write_string(BinaryWriter& w, const std::string& s) {
  w.write_u32(static_cast<std::uint32_t>(s.size()));
  w.write_bytes(s.data(), s.size());
}

void write_risk(BinaryWriter& w, const RiskEvaluation& r) {
  write_f32(w, r.risk);
  write_f32(w, r.collision_part);
  write_f32(w, r.side_part);
  const std::int32_t k = r.argmax;
  w.write_bytes(&k, sizeof k);
}

// The CEI part of one agent-step.
void write_cei(BinaryWriter& w, const TraceDetailHeader& h, const CeiDetail& c) {
  if (c.plan.size() != static_cast<std::size_t>(2 * h.plan_rows) ||
      c.belief.size() != static_cast<std::size_t>(kBeliefPointFields * h.belief_points))
    throw std::invalid_argument("write_trace_detail: a CEI step holds " + std::to_string(c.plan.size() / 2) +
                                " plan rows and " + std::to_string(c.belief.size() / kBeliefPointFields) +
                                " belief points; the header says " + std::to_string(h.plan_rows) + " and " +
                                std::to_string(h.belief_points));
  write_u8(w, c.flags);
  write_u8(w, static_cast<std::uint8_t>(c.termination));
  w.write_u32(static_cast<std::uint32_t>(c.evaluations));
  write_risk(w, c.risk_before);
  write_risk(w, c.risk_after);
  for (double v : {c.observed.x, c.observed.y, c.observed.v_lon, c.observed.v_lat, c.observed.heading})
    write_f32(w, v);
  w.write_bytes(c.plan.data(), c.plan.size() * sizeof(float));
  w.write_bytes(c.belief.data(), c.belief.size() * sizeof(float));
}

void write_agent(BinaryWriter& w, const TraceDetailHeader& h, const AgentDetail& a, bool cei) {
  write_u8(w, a.moved ? 1 : 0);
  if (!a.moved) return;
  const TraceRow& r = a.row;
  for (float v : {r.x, r.y, r.heading, r.v_lon, r.v_lat, r.u0, r.u1, r.u2, r.plan_mean_x})
    w.write_bytes(&v, sizeof v);
  if (!cei) return;
  if (!a.cei) throw std::invalid_argument("write_trace_detail: a CEI agent's step has no CEI detail");
  write_cei(w, h, *a.cei);
}

void write_episode(BinaryWriter& w, const TraceDetailHeader& h, const EpisodeRecord& rec,
                   const EpisodeDetail& d) {
  w.write_u32(static_cast<std::uint32_t>(rec.episode));
  w.write_u64(rec.seed);
  write_string(w, rec.scenario);
  write_string(w, rec.robot);
  write_string(w, d.kinds[0]);
  write_string(w, d.kinds[1]);
  for (int a = 0; a < 2; ++a)
    w.write_f64(rec.cei[a] ? rec.cei[a]->threshold : std::numeric_limits<double>::quiet_NaN());
  w.write_u32(static_cast<std::uint32_t>(d.steps.size()));
  for (const DetailStep& s : d.steps)
    for (int a = 0; a < 2; ++a) write_agent(w, h, s.agents[a], d.kinds[a] == "cei");
}

// Reading ---------------------------------------------------------------------

float read_f32(BinaryReader& r, const char* section) {
  float f = 0;
  r.read_bytes(&f, sizeof f, section);
  return f;
}

std::uint8_t read_u8(BinaryReader& r, const char* section) {
  std::uint8_t v = 0;
  r.read_bytes(&v, 1, section);
  return v;
}

std::string read_string(BinaryReader& r, const char* section) {
  const std::uint32_t n = r.read_u32(section);
  if (n > kMaxString) r.fail_corrupt(std::string(section) + " of " + std::to_string(n) + " bytes");
  std::string s(n, '\0');
  r.read_bytes(s.data(), n, section);
  return s;
}

RiskEvaluation read_risk(BinaryReader& r) {
  RiskEvaluation e;
  e.risk = read_f32(r, "risk");
  e.collision_part = read_f32(r, "risk");
  e.side_part = read_f32(r, "risk");
  std::int32_t k = 0;
  r.read_bytes(&k, sizeof k, "risk");
  e.argmax = k;
  return e;
}

CeiDetail read_cei(BinaryReader& r, const TraceDetailHeader& h) {
  CeiDetail c;
  c.flags = read_u8(r, "CEI flags");
  const std::uint8_t term = read_u8(r, "CEI flags");
  if (term > static_cast<std::uint8_t>(ReplanTermination::solver_error))
    r.fail_corrupt("replan termination code " + std::to_string(term));
  c.termination = static_cast<ReplanTermination>(term);
  c.evaluations = static_cast<int>(r.read_u32("CEI flags"));
  c.risk_before = read_risk(r);
  c.risk_after = read_risk(r);
  c.observed.x = read_f32(r, "observation");
  c.observed.y = read_f32(r, "observation");
  c.observed.v_lon = read_f32(r, "observation");
  c.observed.v_lat = read_f32(r, "observation");
  c.observed.heading = read_f32(r, "observation");
  c.plan.resize(static_cast<std::size_t>(2 * h.plan_rows));
  r.read_bytes(c.plan.data(), c.plan.size() * sizeof(float), "plan");
  c.belief.resize(static_cast<std::size_t>(kBeliefPointFields * h.belief_points));
  r.read_bytes(c.belief.data(), c.belief.size() * sizeof(float), "belief");
  return c;
}

AgentDetail read_agent(BinaryReader& r, const TraceDetailHeader& h, int episode, int step, int agent,
                       bool cei) {
  AgentDetail a;
  const std::uint8_t moved = read_u8(r, "agent step");
  if (moved > 1) r.fail_corrupt("moved flag " + std::to_string(moved));
  if (moved == 0) return a;
  a.moved = true;
  TraceRow& row = a.row;
  row.episode = episode;
  row.step = step;
  row.t_s = static_cast<float>(step * h.dt_s);
  row.agent = agent;
  for (float* v :
       {&row.x, &row.y, &row.heading, &row.v_lon, &row.v_lat, &row.u0, &row.u1, &row.u2, &row.plan_mean_x})
    *v = read_f32(r, "agent step");
  if (!cei) return a;
  a.cei = read_cei(r, h);
  row.risk_before = static_cast<float>(a.cei->risk_before.risk);
  row.risk_after = static_cast<float>(a.cei->risk_after.risk);
  row.replanned = (a.cei->flags & kDetailReplanned) != 0 ? 1 : 0;
  return a;
}

TraceDetailEpisode read_episode(BinaryReader& r, const TraceDetailHeader& h) {
  TraceDetailEpisode e;
  e.episode = static_cast<int>(r.read_u32("episode header"));
  e.seed = r.read_u64("episode header");
  e.scenario = read_string(r, "episode header");
  e.robot = read_string(r, "episode header");
  e.kinds[0] = read_string(r, "episode header");
  e.kinds[1] = read_string(r, "episode header");
  e.thresholds[0] = r.read_f64("episode header");
  e.thresholds[1] = r.read_f64("episode header");
  const std::uint32_t steps = r.read_u32("episode header");
  if (steps > kMaxSteps) r.fail_corrupt(std::to_string(steps) + " steps in an episode");
  for (std::uint32_t k = 0; k < steps; ++k) {  // grows as it reads: a corrupt count fails as truncated
    DetailStep& s = e.steps.emplace_back();
    for (int a = 0; a < 2; ++a)
      s.agents[a] = read_agent(r, h, e.episode, static_cast<int>(k), a, e.kinds[a] == "cei");
  }
  return e;
}

TraceDetailHeader read_header(BinaryReader& r) {
  char magic[8];
  r.read_bytes(magic, sizeof magic, "header");
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw std::runtime_error("'" + r.source() +
                             "' is not a salsa trace_detail file (no SALSATRD magic); write one with "
                             "`salsa simulate` or `salsa evaluate --trace-detail EPISODES`");
  const std::uint32_t version = r.read_u32("header");
  if (version != kTraceDetailVersion)
    throw std::runtime_error("'" + r.source() + "' has trace_detail format version " +
                             std::to_string(version) + "; this build reads version " +
                             std::to_string(kTraceDetailVersion) + " (rerun the command that wrote it)");
  TraceDetailHeader h;
  const std::uint32_t p = r.read_u32("header"), n = r.read_u32("header"), stride = r.read_u32("header");
  if (p == 0 || n == 0 || stride == 0 || p > kMaxRows || n > kMaxRows || stride > kMaxRows)
    r.fail_corrupt("plan rows " + std::to_string(p) + ", belief points " + std::to_string(n) +
                   ", plan stride " + std::to_string(stride));
  h.plan_rows = static_cast<int>(p);
  h.belief_points = static_cast<int>(n);
  h.plan_stride = static_cast<int>(stride);
  h.dt_s = r.read_f64("header");
  h.width_m = r.read_f64("header");
  h.length_m = r.read_f64("header");
  h.collision_distance_m = r.read_f64("header");
  h.wheelbase_m = r.read_f64("header");
  if (!(h.dt_s > 0) || !(h.width_m > 0) || !(h.length_m > 0)) r.fail_corrupt("world sizes are not positive");
  return h;
}

}  // namespace

TraceDetailHeader trace_detail_header(const SidewalkParams& world, const CeiParams& cei, double wheelbase_m) {
  TraceDetailHeader h;
  h.plan_rows = cei.plan_rows(world.dt_s);
  h.belief_points = cei.belief_points();
  h.plan_stride = cei.steps_per_plan_point(world.dt_s);
  h.dt_s = world.dt_s;
  h.width_m = world.width_m;
  h.length_m = world.length_m;
  h.collision_distance_m = world.collision_distance_m;
  h.wheelbase_m = wheelbase_m;
  return h;
}

void write_trace_detail(const std::filesystem::path& path, const TraceDetailHeader& h,
                        const std::vector<EpisodeRecord>& records,
                        const std::vector<EpisodeDetail>& details) {
  for (const EpisodeDetail& d : details)
    if (d.slot < 0 || d.slot >= static_cast<int>(records.size()))
      throw std::invalid_argument("write_trace_detail: slot " + std::to_string(d.slot) +
                                  " is not one of the " + std::to_string(records.size()) + " records");
  write_file_atomically(path, [&](std::ostream& out) {
    BinaryWriter w(out);
    w.write_bytes(kMagic, sizeof kMagic);
    w.write_u32(kTraceDetailVersion);
    w.write_u32(static_cast<std::uint32_t>(h.plan_rows));
    w.write_u32(static_cast<std::uint32_t>(h.belief_points));
    w.write_u32(static_cast<std::uint32_t>(h.plan_stride));
    for (double v : {h.dt_s, h.width_m, h.length_m, h.collision_distance_m, h.wheelbase_m}) w.write_f64(v);
    w.write_u32(static_cast<std::uint32_t>(details.size()));
    for (const EpisodeDetail& d : details) write_episode(w, h, records[d.slot], d);
    w.write_checksum();
  });
}

TraceDetailFile read_trace_detail(const std::filesystem::path& path) {
  std::ifstream in = open_for_reading(path);
  BinaryReader r(in, path.string());
  TraceDetailFile f;
  f.header = read_header(r);
  const std::uint32_t episodes = r.read_u32("header");
  if (episodes > kMaxSteps) r.fail_corrupt(std::to_string(episodes) + " episodes");
  for (std::uint32_t i = 0; i < episodes; ++i) f.episodes.push_back(read_episode(r, f.header));
  r.verify_checksum();
  r.expect_end();
  return f;
}

}  // namespace salsa
