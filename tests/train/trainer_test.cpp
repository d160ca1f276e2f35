// The trainer loop and train_state.bin with a scripted Trainer (no episodes):
// the order of the stop checks, budgets, the cut, a failed step, hooks, the
// summary line; the state file round trip and its refusals (another format
// version, trainer, seed, damage).
#include "salsa/train/trainer.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "salsa/core/binary_io.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

// A trainer whose steps are scripted: each "runs" `per_step` episodes of 7 env
// steps, its own column is the step number; it fails at step `fail_at` and
// stops itself after `stop_after` steps (0: never).
class ScriptedTrainer final : public Trainer {
 public:
  ScriptedTrainer(TrainBudget budget, long per_step, std::uint64_t seed = 1)
      : budget_(budget), per_step_(per_step), seed_(seed) {
    layout_.counter = "round";
    layout_.extra_columns = {"round_value"};
    layout_.steps_noun = "rounds";
    layout_.last_step_noun = "round";
  }
  long fail_at = -1;    // [-] the step that fails (1-based); -1: none
  long stop_after = 0;  // [-] stop itself after this many steps; 0: never
  long steps_run = 0;   // [-] applied steps (its own state, saved by write_state)

  std::string name() const override { return "scripted"; }
  const CurveLayout& layout() const override { return layout_; }
  std::uint64_t seed() const override { return seed_; }
  TrainBudget budget() const override { return budget_; }
  const Policy& policy() const override { return policy_; }
  PolicyVector deployed_params() const override { return PolicyVector::Zero(policy_.num_params()); }
  long next_step_episodes(const TrainState&, long) const override { return per_step_; }
  std::string stop_reason(TrainTermination& t) const override {
    if (stop_after == 0 || steps_run < stop_after) return "";
    t = TrainTermination::trainer_stopped;
    return "converged";
  }
  StepResult step(const EnvParams&, int, const TrainState& state,
                  const std::function<void(int)>& on_episode) override {
    StepResult r;
    if (state.steps + 1 == fail_at) {
      r.failure = "round " + std::to_string(fail_at) + " is NaN";
      return r;
    }
    for (int e = 1; e <= per_step_; ++e)
      if (on_episode) on_episode(e);
    steps_run += 1;
    r.means.mean_return = static_cast<double>(steps_run);
    r.means.success_rate = 0.5;
    r.extra = {static_cast<double>(steps_run)};
    r.episodes = per_step_;
    r.env_steps = 7 * per_step_;
    r.threads_used = 1;
    return r;
  }
  void describe(nlohmann::json& config) const override { config["run"]["scripted"] = per_step_; }
  void write_state(std::ostream& out) const override {
    BinaryWriter w(out);
    w.write_u64(static_cast<std::uint64_t>(steps_run));
  }
  void read_state(std::istream& in, const std::string& source, const TrainState& state) override {
    BinaryReader r(in, source);
    steps_run = static_cast<long>(r.read_u64("scripted state"));
    if (steps_run != state.steps) r.fail_corrupt("step counts differ");
  }

 private:
  TrainBudget budget_;
  long per_step_;
  std::uint64_t seed_;
  CurveLayout layout_;
  Policy policy_{PolicyOptions{}};
};

// A scratch file path for one test.
std::string scratch_file(const std::string& name) {
  const fs::path dir = fs::path(SALSA_TEST_TMP) / "trainer";
  fs::create_directories(dir);
  return (dir / name).string();
}

// The bytes of a file.
std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_CASE("the loop runs steps until the episode budget, counting rows, episodes and env steps") {
  ScriptedTrainer t({30, 0}, 10);
  TrainState s;
  long seen_steps = 0, last_episode = 0;
  TrainHooks hooks;
  hooks.on_step = [&](const TrainState& st) { seen_steps = st.steps; };
  hooks.on_episode = [&](long done) { last_episode = done; };
  const TrainSummary sum = train(t, training_env_params(), 1, s, hooks);
  CHECK(sum.termination == TrainTermination::budget_episodes);
  CHECK(sum.message == "trained for the budget of 30 episodes");
  CHECK(s.steps == 3);
  CHECK(s.episodes == 30);
  CHECK(s.env_steps == 210);
  CHECK(seen_steps == 3);
  CHECK(last_episode == 30);  // run totals, not per step
  REQUIRE(s.log.size() == 3);
  CHECK(s.log[1].step == 2);
  CHECK(s.log[1].episodes == 20);
  CHECK(s.log[1].env_steps == 140);
  CHECK(s.log[2].extra == std::vector<double>{3.0});
  CHECK(sum.steps == 3);
  CHECK(sum.total_episodes == 30);
  CHECK(sum.last_mean_return == 3.0);
  CHECK(sum.brief_report().rfind("scripted: budget_episodes after 3 rounds (30 episodes, 210 env steps", 0) ==
        0);
  CHECK(sum.brief_report().find("last round: mean return 3.000, success 50%") != std::string::npos);
  // A second call continues from the state and stops at once.
  const TrainSummary again = train(t, training_env_params(), 1, s);
  CHECK(again.steps == 0);
  CHECK(again.termination == TrainTermination::budget_episodes);
}

TEST_CASE("the stop checks: the trainer's own stop, env steps, a stop request, a step that does not fit") {
  ScriptedTrainer own({100, 0}, 10);
  own.stop_after = 2;
  TrainState s1;
  const TrainSummary a = train(own, training_env_params(), 1, s1);
  CHECK(a.termination == TrainTermination::trainer_stopped);
  CHECK(s1.steps == 2);
  CHECK(a.brief_report().find("(converged)") != std::string::npos);
  ScriptedTrainer env({100, 15}, 10);
  TrainState s2;
  const TrainSummary b = train(env, training_env_params(), 1, s2);
  CHECK(b.termination == TrainTermination::budget_env_steps);
  CHECK(s2.steps == 1);  // 70 env steps >= 15 after the first
  ScriptedTrainer req({100, 0}, 10);
  TrainState s3;
  TrainHooks hooks;
  hooks.stop_requested = [&] { return s3.steps == 4; };
  const TrainSummary c = train(req, training_env_params(), 1, s3, hooks);
  CHECK(c.termination == TrainTermination::stop_requested);
  CHECK(c.message == "stopped on request after round 4");
  ScriptedTrainer cut({25, 0}, 10);
  TrainState s4;
  const TrainSummary d = train(cut, training_env_params(), 1, s4);
  CHECK(d.termination == TrainTermination::budget_cut);
  CHECK(s4.episodes == 20);
  CHECK(d.message == "the next round needs 10 episodes but 5 of the budget of 25 remain; stopped at 20");
  CHECK(d.termination_name == "budget_cut");
}

TEST_CASE("the wall-time budget stops at the first step boundary after it, summed over sessions") {
  ScriptedTrainer wall({100, 0, 1e-12}, 10);  // any step takes longer than 1e-12 s
  TrainState s1;
  const TrainSummary a = train(wall, training_env_params(), 1, s1);
  CHECK(a.termination == TrainTermination::budget_wall_s);
  CHECK(s1.steps == 1);
  CHECK(s1.episodes == 10);
  CHECK(a.message.find("trained for the wall-time budget of 1e-12 s") != std::string::npos);
  CHECK(a.message.find("after round 1") != std::string::npos);
  CHECK(a.brief_report().find("(trained for the wall-time budget") != std::string::npos);
  // A resumed state that has used its budget in earlier sessions runs no step.
  ScriptedTrainer resumed({100, 0, 5.0}, 10);
  TrainState s2;
  s2.wall_s = 5.0;
  const TrainSummary b = train(resumed, training_env_params(), 1, s2);
  CHECK(b.termination == TrainTermination::budget_wall_s);
  CHECK(b.steps == 0);
  CHECK(b.message.find("(5.000 s done, after round 0)") != std::string::npos);
  // Off (0) or not yet reached: the run goes to its episode budget.
  ScriptedTrainer off({30, 0, 0.0}, 10), far({30, 0, 1e9}, 10);
  TrainState s3, s4;
  CHECK(train(off, training_env_params(), 1, s3).termination == TrainTermination::budget_episodes);
  CHECK(train(far, training_env_params(), 1, s4).termination == TrainTermination::budget_episodes);
}

TEST_CASE("a failed step is not applied: the state keeps the last good step") {
  ScriptedTrainer t({100, 0}, 10);
  t.fail_at = 3;
  TrainState s;
  const TrainSummary sum = train(t, training_env_params(), 1, s);
  CHECK(sum.termination == TrainTermination::non_finite);
  CHECK(sum.message == "round 3 is NaN");
  CHECK(s.steps == 2);
  CHECK(s.log.size() == 2);
  CHECK(t.steps_run == 2);
  CHECK(sum.brief_report().find("non_finite after 2 rounds") != std::string::npos);
  EnvParams bad = training_env_params();
  bad.threshold = {0.9, 0.6};  // min above max
  CHECK_THROWS_AS(train(t, bad, 1, s), std::invalid_argument);
}

TEST_CASE("train_state.bin: a round trip restores counters, log and the trainer's own state") {
  ScriptedTrainer t({30, 0}, 10, 5);
  TrainState s;
  train(t, training_env_params(), 1, s);
  s.log[1].means.mean_cei_risk = kNotApplicable;
  s.log[1].means.stage_last = Opponent::cei;
  const std::string path = scratch_file("round_trip.bin");
  save_train_state(path, t, s);
  CHECK_FALSE(fs::exists(path + ".tmp"));
  ScriptedTrainer u({30, 0}, 10, 5);
  const TrainState r = load_train_state(path, u);
  CHECK(u.steps_run == 3);
  CHECK(r.steps == 3);
  CHECK(r.episodes == 30);
  CHECK(r.env_steps == 210);
  CHECK(r.wall_s == s.wall_s);
  REQUIRE(r.log.size() == 3);
  CHECK(std::isnan(r.log[1].means.mean_cei_risk));
  CHECK(r.log[1].means.stage_last == Opponent::cei);
  CHECK(r.log[2].extra == s.log[2].extra);
  CHECK(r.log[2].means.mean_return == s.log[2].means.mean_return);
  // Another seed or trainer is refused, naming both.
  ScriptedTrainer other({30, 0}, 10, 6);
  CHECK_THROWS_WITH_AS(load_train_state(path, other),
                       doctest::Contains("seed 5, not 6; resume with --seed 5"), std::runtime_error);
  // Damage: a flipped byte fails the checksum, a cut file is truncated.
  std::string bytes = bytes_of(path);
  const std::string cut = scratch_file("cut.bin");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - 20);
  CHECK_THROWS_WITH_AS(load_train_state(cut, u), doctest::Contains("truncated"), std::runtime_error);
  bytes[bytes.size() - 30] = static_cast<char>(bytes[bytes.size() - 30] ^ 0x10);
  const std::string flipped = scratch_file("flipped.bin");
  std::ofstream(flipped, std::ios::binary) << bytes;
  CHECK_THROWS_WITH_AS(load_train_state(flipped, u), doctest::Contains("checksum"), std::runtime_error);
}

TEST_CASE(
    "a state file of another format version is refused, naming the version found and the one expected") {
  // The version-1 files of before the trainer boundary: REINFORCE's and the search trainers' magic,
  // version 1.
  for (const char* magic : {"SALSARFS", "SALSASRS"}) {
    CAPTURE(magic);
    const std::string path = scratch_file(std::string("v1_") + magic + ".bin");
    {
      std::ofstream out(path, std::ios::binary);
      BinaryWriter w(out);
      w.write_bytes(magic, 8);
      w.write_u32(1);
      w.write_u64(5);
      w.write_checksum();
    }
    ScriptedTrainer t({30, 0}, 10, 5);
    CHECK_THROWS_WITH_AS(
        load_train_state(path, t),
        doctest::Contains("is a training state of format version 1; this build reads version 3"),
        std::runtime_error);
  }
  // This format's magic with another version: 2 (three periodic-evaluation columns) and a future 9.
  ScriptedTrainer t({30, 0}, 10, 5);
  TrainState s;
  for (const char version : {'\x02', '\x09'}) {
    const std::string path = scratch_file("v" + std::to_string(int(version)) + ".bin");
    save_train_state(path, t, s);
    std::string bytes = bytes_of(path);
    bytes[8] = version;  // the version follows the 8-byte magic
    std::ofstream(path, std::ios::binary) << bytes;
    const std::string message =
        "format version " + std::to_string(int(version)) + "; this build reads version 3";
    CHECK_THROWS_WITH_AS(load_train_state(path, t), doctest::Contains(message.c_str()), std::runtime_error);
  }
  CHECK(kTrainStateVersion == 3);
  const std::string junk = scratch_file("junk.bin");
  std::ofstream(junk, std::ios::binary) << "not a state file at all";
  CHECK_THROWS_WITH_AS(load_train_state(junk, t), doctest::Contains("wrong magic"), std::runtime_error);
}

TEST_CASE("to_string names every termination") {
  CHECK(to_string(TrainTermination::not_run) == "not_run");
  CHECK(to_string(TrainTermination::budget_episodes) == "budget_episodes");
  CHECK(to_string(TrainTermination::budget_cut) == "budget_cut");
  CHECK(to_string(TrainTermination::budget_env_steps) == "budget_env_steps");
  CHECK(to_string(TrainTermination::budget_wall_s) == "budget_wall_s");
  CHECK(to_string(TrainTermination::trainer_stopped) == "trainer_stopped");
  CHECK(to_string(TrainTermination::trainer_failed) == "trainer_failed");
  CHECK(to_string(TrainTermination::stop_requested) == "stop_requested");
  CHECK(to_string(TrainTermination::non_finite) == "non_finite");
}
