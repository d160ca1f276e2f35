// The trainer loop and train_state.bin, top to bottom: 1. the summary, 2. the
// checks before a step, 3. the loop, 4. the state file (header, log, the
// trainer's bytes).
#include "salsa/train/trainer.hpp"
#include "salsa/core/clock.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "salsa/core/binary_io.hpp"
#include "salsa/rl/parallel.hpp"
#include "salsa/rl/reward_terms.hpp"

namespace salsa {

// ---- 1. The summary ---------------------------------------------------------

std::string_view to_string(TrainTermination t) {
  switch (t) {
    case TrainTermination::not_run: return "not_run";
    case TrainTermination::budget_episodes: return "budget_episodes";
    case TrainTermination::budget_cut: return "budget_cut";
    case TrainTermination::budget_env_steps: return "budget_env_steps";
    case TrainTermination::budget_wall_s: return "budget_wall_s";
    case TrainTermination::trainer_stopped: return "trainer_stopped";
    case TrainTermination::trainer_failed: return "trainer_failed";
    case TrainTermination::stop_requested: return "stop_requested";
    case TrainTermination::non_finite: return "non_finite";
  }
  return "unknown";
}

std::string TrainSummary::brief_report() const {
  char buf[640];
  if (steps == 0) {  // no step: no last-step means to show (never NaN in the line)
    std::snprintf(buf, sizeof buf, "%s: %s after 0 %s (%ld episodes in all) in %.1f s on %d threads",
                  label.c_str(), termination_name.c_str(), layout.steps_noun.c_str(), total_episodes, wall_s,
                  threads_used);
    return std::string(buf) + (message.empty() ? "" : " (" + message + ")");
  }
  std::snprintf(
      buf, sizeof buf,
      "%s: %s after %ld %s (%ld episodes, %ld env steps this session; %ld episodes in all) in %.1f s "
      "on %d threads (rollouts %.1f s, %s %.2f s); last %s: mean return %.3f, success %.0f%%",
      label.c_str(), termination_name.c_str(), steps, layout.steps_noun.c_str(), episodes, env_steps,
      total_episodes, wall_s, threads_used, rollout_wall_s, layout.overhead_noun.c_str(), overhead_wall_s,
      layout.last_step_noun.c_str(), last_mean_return, 100.0 * last_success_rate);
  std::string out = buf;
  if (!layout.best_label.empty()) {
    std::snprintf(buf, sizeof buf, "; %s %.3f", layout.best_label.c_str(), best_return);
    out += buf;
  }
  if (termination == TrainTermination::non_finite || termination == TrainTermination::trainer_stopped ||
      termination == TrainTermination::trainer_failed || termination == TrainTermination::budget_cut ||
      termination == TrainTermination::budget_wall_s)
    out += " (" + message + ")";
  return out;
}

std::string Trainer::stop_reason(TrainTermination&) const { return ""; }

double Trainer::best_return() const { return kNotApplicable; }

std::optional<PolicyVector> Trainer::best_params() const { return std::nullopt; }

std::string Trainer::termination_name(TrainTermination t) const { return std::string(to_string(t)); }

// ---- 2. The checks before a step ----------------------------------------------

namespace {

// Why the next step cannot start ("" when it can); sets `t`.
std::string stop_before_step(const Trainer& trainer, const TrainState& s, const TrainHooks& hooks,
                             TrainTermination& t) {
  const std::string own = trainer.stop_reason(t);
  if (!own.empty()) return own;
  const TrainBudget budget = trainer.budget();
  const long remaining = budget.episodes - s.episodes;
  if (remaining <= 0) {
    t = TrainTermination::budget_episodes;
    return "trained for the budget of " + std::to_string(budget.episodes) + " episodes";
  }
  if (budget.env_steps > 0 && s.env_steps >= budget.env_steps) {
    t = TrainTermination::budget_env_steps;
    return "trained for the budget of " + std::to_string(budget.env_steps) + " env steps (" +
           std::to_string(s.env_steps) + " done)";
  }
  if (budget.wall_s > 0 && s.wall_s >= budget.wall_s) {
    t = TrainTermination::budget_wall_s;
    char buf[160];
    std::snprintf(buf, sizeof buf, "trained for the wall-time budget of %g s (%.3f s done, after %s %ld)",
                  budget.wall_s, s.wall_s, trainer.layout().counter.c_str(), s.steps);
    return buf;
  }
  if (hooks.stop_requested && hooks.stop_requested()) {
    t = TrainTermination::stop_requested;
    return "stopped on request after " + trainer.layout().counter + " " + std::to_string(s.steps);
  }
  const long need = trainer.next_step_episodes(s, remaining);
  if (need > remaining) {
    t = TrainTermination::budget_cut;
    return "the next " + trainer.layout().counter + " needs " + std::to_string(need) + " episodes but " +
           std::to_string(remaining) + " of the budget of " + std::to_string(budget.episodes) +
           " remain; stopped at " + std::to_string(s.episodes);
  }
  return "";
}

// Counts an applied step in the state (its row) and the summary.
void commit_step(const StepResult& r, double wall_s, TrainState& state, TrainSummary& summary) {
  state.steps += 1;
  state.episodes += r.episodes;
  state.env_steps += r.env_steps;
  state.wall_s = wall_s;
  CurveRow row;
  row.step = state.steps;
  row.episodes = state.episodes;
  row.env_steps = state.env_steps;
  row.wall_s = state.wall_s;
  row.means = r.means;
  row.extra = r.extra;
  state.log.push_back(std::move(row));
  summary.steps += 1;
  summary.episodes += r.episodes;
  summary.env_steps += r.env_steps;
  summary.last_mean_return = r.means.mean_return;
  summary.last_success_rate = r.means.success_rate;
}

}  // namespace

// ---- 3. The loop ------------------------------------------------------------------

TrainSummary train(Trainer& trainer, const EnvParams& env, int threads, TrainState& state,
                   const TrainHooks& hooks) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string error;
  if (!env.is_valid(&error)) throw std::invalid_argument("invalid EnvParams: " + error);
  if (state.steps < 0 || state.episodes < 0 || state.env_steps < 0)
    throw std::invalid_argument("train: negative counters in the state");
  TrainSummary summary;
  summary.label = trainer.label();
  summary.layout = trainer.layout();
  summary.threads_given = threads;
  summary.threads_used = resolve_threads(threads);
  const double wall_at_start = state.wall_s;
  for (;;) {
    summary.message = stop_before_step(trainer, state, hooks, summary.termination);
    if (!summary.message.empty()) break;
    const long first = state.episodes;
    const StepResult r = trainer.step(
        env, threads, state,
        hooks.on_episode ? std::function<void(int)>([&](int done) { hooks.on_episode(first + done); })
                         : std::function<void(int)>());
    summary.rollout_wall_s += r.rollout_wall_s;
    summary.overhead_wall_s += r.overhead_wall_s;
    summary.threads_used = r.threads_used;
    if (!r.failure.empty()) {
      summary.termination = TrainTermination::non_finite;
      summary.message = r.failure;
      break;
    }
    if (!std::isfinite(r.means.mean_return)) {  // NaN or inf actions: the parameters blew up
      summary.termination = TrainTermination::non_finite;
      summary.message = "the episodes of " + trainer.layout().counter + " " +
                        std::to_string(state.steps + 1) +
                        " returned a non-finite mean return: the parameters have grown too large "
                        "(lower --lr, or --sigma for a search trainer)";
      break;
    }
    commit_step(r, wall_at_start + seconds_since(t0), state, summary);
    if (hooks.on_step) hooks.on_step(state);
  }
  summary.termination_name = trainer.termination_name(summary.termination);
  summary.best_return = trainer.best_return();
  summary.total_episodes = state.episodes;
  summary.wall_s = seconds_since(t0);
  return summary;
}

// ---- 4. The state file ------------------------------------------------------------

namespace {

constexpr char kStateMagic[8] = {'S', 'A', 'L', 'S', 'A', 'T', 'R', 'N'};
// The per-family files of format version 1 (REINFORCE, search), refused by name.
constexpr char kReinforceMagicV1[8] = {'S', 'A', 'L', 'S', 'A', 'R', 'F', 'S'};
constexpr char kSearchMagicV1[8] = {'S', 'A', 'L', 'S', 'A', 'S', 'R', 'S'};
constexpr std::uint64_t kMaxLogRows = 1ull << 32;
constexpr std::uint64_t kMaxExtraColumns = 1024;
constexpr std::uint64_t kMaxTrainerBytes = 1ull << 36;

// The doubles of a log row's shared part, in file order (the reward terms in reward_terms() order).
std::vector<double*> row_doubles(CurveRow& r) {
  BatchMeans& m = r.means;
  std::vector<double*> v = {&r.wall_s, &m.mean_return, &m.success_rate, &m.mean_steps};
  for (const RewardTerm& t : reward_terms()) v.push_back(&(m.mean_rewards.*t.total));
  v.insert(v.end(), {&m.mean_max_norm_risk, &m.mean_cei_risk});
  return v;
}

// Writes a length-prefixed string.
void write_string(BinaryWriter& w, const std::string& s) {
  w.write_u64(s.size());
  w.write_bytes(s.data(), s.size());
}

// Reads a length-prefixed string of at most `limit` bytes.
std::string read_string(BinaryReader& r, const char* section, std::uint64_t limit) {
  const std::uint64_t size = r.read_u64(section);
  if (size > limit) r.fail_corrupt(std::string("implausible length of the ") + section);
  std::string s(size, '\0');
  r.read_bytes(s.data(), size, section);
  return s;
}

// Writes one log row.
void write_row(BinaryWriter& w, CurveRow row) {
  w.write_u64(static_cast<std::uint64_t>(row.step));
  w.write_u64(static_cast<std::uint64_t>(row.episodes));
  w.write_u64(static_cast<std::uint64_t>(row.env_steps));
  w.write_u32(static_cast<std::uint32_t>(row.means.stage_first));
  w.write_u32(static_cast<std::uint32_t>(row.means.stage_last));
  for (double* v : row_doubles(row)) w.write_f64(*v);
  w.write_u64(row.extra.size());
  for (double v : row.extra) w.write_f64(v);
}

// Reads one opponent code of the log.
Opponent read_opponent(BinaryReader& r) {
  const std::uint32_t v = r.read_u32("log");
  if (v > static_cast<std::uint32_t>(Opponent::cei))
    r.fail_corrupt("unknown stage code " + std::to_string(v));
  return static_cast<Opponent>(v);
}

// Reads one log row of a trainer with `extras` own columns.
CurveRow read_row(BinaryReader& r, std::uint64_t extras) {
  CurveRow row;
  row.step = static_cast<long>(r.read_u64("log"));
  row.episodes = static_cast<long>(r.read_u64("log"));
  row.env_steps = static_cast<long>(r.read_u64("log"));
  row.means.stage_first = read_opponent(r);
  row.means.stage_last = read_opponent(r);
  for (double* v : row_doubles(row)) *v = r.read_f64("log");
  const std::uint64_t n = r.read_u64("log");
  if (n > kMaxExtraColumns || n != extras)
    r.fail_corrupt("a log row has " + std::to_string(n) + " trainer columns, the trainer " +
                   std::to_string(extras));
  row.extra.resize(n);
  for (double& v : row.extra) v = r.read_f64("log");
  return row;
}

// Reads and checks magic and version; refuses the version-1 files by name.
void read_version(BinaryReader& r) {
  char magic[8];
  r.read_bytes(magic, sizeof magic, "header");
  const bool v1 =
      std::equal(magic, magic + 8, kReinforceMagicV1) || std::equal(magic, magic + 8, kSearchMagicV1);
  if (!v1 && !std::equal(magic, magic + 8, kStateMagic))
    throw std::runtime_error("'" + r.source() + "' is not a salsa training state (wrong magic)");
  const std::uint32_t version = r.read_u32("header");
  if (v1 || version != kTrainStateVersion)
    throw std::runtime_error("'" + r.source() + "' is a training state of format version " +
                             std::to_string(v1 ? 1u : version) + "; this build reads version " +
                             std::to_string(kTrainStateVersion) +
                             " only: start the run again without --resume (or continue it with the salsa "
                             "that wrote it)");
}

}  // namespace

void save_train_state(const std::string& path, const Trainer& trainer, const TrainState& state) {
  std::ostringstream own(std::ios::binary);
  trainer.write_state(own);
  const std::string bytes = std::move(own).str();
  write_file_atomically(path, [&](std::ostream& out) {
    BinaryWriter w(out);
    w.write_bytes(kStateMagic, sizeof kStateMagic);
    w.write_u32(kTrainStateVersion);
    write_string(w, trainer.name());
    w.write_u64(trainer.seed());
    w.write_u64(static_cast<std::uint64_t>(state.steps));
    w.write_u64(static_cast<std::uint64_t>(state.episodes));
    w.write_u64(static_cast<std::uint64_t>(state.env_steps));
    w.write_f64(state.wall_s);
    w.write_u64(state.log.size());
    for (const CurveRow& row : state.log) write_row(w, row);
    write_string(w, bytes);
    w.write_checksum();
  });
}

TrainState load_train_state(const std::string& path, Trainer& trainer) {
  std::ifstream in = open_for_reading(path);
  BinaryReader r(in, path);
  read_version(r);
  const std::string name = read_string(r, "header", 4096);
  if (name != trainer.name())
    throw std::runtime_error("'" + path + "' holds a " + name + " run, not " + trainer.name() +
                             "; resume with --trainer " + name);
  const std::uint64_t seed = r.read_u64("header");
  if (seed != trainer.seed())
    throw std::runtime_error("'" + path + "' belongs to a run with seed " + std::to_string(seed) + ", not " +
                             std::to_string(trainer.seed()) + "; resume with --seed " + std::to_string(seed));
  TrainState s;
  s.steps = static_cast<long>(r.read_u64("header"));
  s.episodes = static_cast<long>(r.read_u64("header"));
  s.env_steps = static_cast<long>(r.read_u64("header"));
  s.wall_s = r.read_f64("header");
  const std::uint64_t rows = r.read_u64("header");
  if (rows > kMaxLogRows || rows != static_cast<std::uint64_t>(s.steps))
    r.fail_corrupt("the log has " + std::to_string(rows) + " rows for " + std::to_string(s.steps) + " " +
                   trainer.layout().steps_noun);
  s.log.reserve(rows);
  const std::uint64_t extras = trainer.layout().extra_columns.size();
  for (std::uint64_t i = 0; i < rows; ++i) s.log.push_back(read_row(r, extras));
  const std::string bytes = read_string(r, "trainer state", kMaxTrainerBytes);
  r.verify_checksum();
  r.expect_end();
  std::istringstream own(bytes, std::ios::binary);
  trainer.read_state(own, path, s);
  return s;
}

}  // namespace salsa
