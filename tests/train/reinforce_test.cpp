// REINFORCE and the curriculum: returns-to-go, options, learning on the `none`
// stage, determinism over threads, exact resume, the NaN stop, state files.
#include "salsa/train/reinforce.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "salsa/nn/checkpoint.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

// A small, fast run on the `none` stage only.
ReinforceOptions tiny_options(long episodes) {
  ReinforceOptions o;
  o.policy.hidden_sizes = {16, 16};
  o.episodes = episodes;
  o.batch_episodes = 10;
  o.curriculum.none_episodes = 1000000;
  return o;
}

// A scratch file path for one test.
std::string scratch_file(const std::string& name) {
  const fs::path dir = fs::path(SALSA_TEST_TMP) / "reinforce";
  fs::create_directories(dir);
  return (dir / name).string();
}

// Mean return over log rows [first, last).
double mean_return_of(const std::vector<CurveRow>& log, std::size_t first, std::size_t last) {
  double s = 0.0;
  for (std::size_t i = first; i < last; ++i) s += log[i].means.mean_return;
  return s / static_cast<double>(last - first);
}

// The trainer's own curve columns: grad_norm, objective, mean_std.
double grad_norm(const CurveRow& r) { return r.extra.at(0); }
double mean_std(const CurveRow& r) { return r.extra.at(2); }

}  // namespace

TEST_CASE("returns-to-go are discounted sums of the later rewards") {
  Eigen::VectorXd r(4);
  r << 1.0, 0.0, -2.0, 4.0;
  const Eigen::VectorXd g = returns_to_go(r, 0.5);
  CHECK(g(3) == 4.0);
  CHECK(g(2) == -2.0 + 0.5 * 4.0);
  CHECK(g(1) == 0.0 + 0.5 * g(2));
  CHECK(g(0) == 1.0 + 0.5 * g(1));
  CHECK(returns_to_go(r, 1.0)(0) == 3.0);
  CHECK(returns_to_go(r, 0.0) == r);
  CHECK(returns_to_go(Eigen::VectorXd(0), 0.99).size() == 0);
}

TEST_CASE("ReinforceOptions defaults are MODEL 7's and every rule names its field") {
  const ReinforceOptions d;
  CHECK(d.gamma == 0.99);
  CHECK(d.batch_episodes == 20);
  CHECK(d.episodes == 12000);
  CHECK(d.adamw.lr == 1e-4);
  CHECK(d.adamw.maximize);
  CHECK(d.policy.hidden_sizes == std::vector<int>{256, 256, 256});
  CHECK(d.variance_reduction == VarianceReduction::batch_normalisation);
  CHECK(d.entropy_coef == 0.0);
  CHECK(d.max_grad_norm == 0.0);
  std::string error;
  CHECK(d.is_valid(&error));
  const std::pair<void (*)(ReinforceOptions&), const char*> rules[] = {
      {[](ReinforceOptions& o) { o.episodes = 0; }, "ReinforceOptions::episodes"},
      {[](ReinforceOptions& o) { o.batch_episodes = 0; }, "ReinforceOptions::batch_episodes"},
      {[](ReinforceOptions& o) { o.gamma = 1.5; }, "ReinforceOptions::gamma"},
      {[](ReinforceOptions& o) { o.gamma = -0.1; }, "ReinforceOptions::gamma"},
      {[](ReinforceOptions& o) { o.normalisation_eps = 0; }, "ReinforceOptions::normalisation_eps"},
      {[](ReinforceOptions& o) { o.baseline_decay = 1.0; }, "ReinforceOptions::baseline_decay"},
      {[](ReinforceOptions& o) { o.max_grad_norm = -1; }, "ReinforceOptions::max_grad_norm"},
      {[](ReinforceOptions& o) { o.entropy_coef = std::nan(""); }, "ReinforceOptions::entropy_coef"},
      {[](ReinforceOptions& o) { o.adamw.maximize = false; }, "ReinforceOptions::adamw.maximize"},
      {[](ReinforceOptions& o) { o.adamw.lr = 0; }, "AdamWOptions::lr"},
      {[](ReinforceOptions& o) { o.policy.obs_size = 5; }, "ReinforceOptions::policy"},
      {[](ReinforceOptions& o) { o.policy.init_std = -1; }, "PolicyOptions::init_std"},
      {[](ReinforceOptions& o) { o.curriculum.none_episodes = -1; }, "CurriculumOptions::none_episodes"},
      {[](ReinforceOptions& o) { o.gradient_chunk = 0; }, "ReinforceOptions::gradient_chunk"},
      {[](ReinforceOptions& o) { o.eval_every = -1; }, "ReinforceOptions::eval_every"},
      {[](ReinforceOptions& o) { o.eval_size = 0; }, "ReinforceOptions::eval_size"},
  };
  for (const auto& rule : rules) {  // no structured binding: clang 14 cannot capture one in INFO
    const auto& breaks = rule.first;
    const std::string field = rule.second;
    ReinforceOptions o;
    breaks(o);
    INFO(field);
    CHECK_FALSE(o.is_valid(&error));
    CHECK(error.find(field) != std::string::npos);
  }
  CHECK(parse_variance_reduction("baseline") == VarianceReduction::running_baseline);
  CHECK(parse_variance_reduction("batch_normalisation") == VarianceReduction::batch_normalisation);
  CHECK_THROWS_WITH_AS(parse_variance_reduction("pca"), doctest::Contains("valid: batch_normalisation"),
                       std::invalid_argument);
  // The options of issue 12 are off by default.
  CHECK(d.lr_schedule == LrSchedule::constant);
  CHECK(d.eval_every == 0);
  CHECK(d.gradient_chunk == 512);
  CHECK(parse_lr_schedule("linear") == LrSchedule::linear);
  CHECK(to_string(LrSchedule::constant) == "constant");
  CHECK_THROWS_WITH_AS(parse_lr_schedule("cosine"), doctest::Contains("valid: constant, linear"),
                       std::invalid_argument);
}

TEST_CASE("REINFORCE learns to drive alone: the mean return rises clearly within 600 episodes") {
  // Seeds 1-6 all gain more than 60 from the first 3 batches to the last 3
  // (about -55 -> +12..27; success 5-15 % -> 65-100 %), so a gain of 40 and a
  // success rate of 60 % cannot be reached by chance: a broken gradient sign
  // or update stays near -50 (out of bounds almost every episode).
  ReinforceOptions o = tiny_options(600);
  o.policy.hidden_sizes = {32, 32};
  o.batch_episodes = 20;
  o.adamw.lr = 3e-3;
  ReinforceTrainer t(o, 1);
  TrainState s;
  const TrainSummary sum = train(t, training_env_params(), 0, s);
  REQUIRE(sum.termination == TrainTermination::budget_episodes);
  REQUIRE(s.log.size() == 30);
  const double first = mean_return_of(s.log, 0, 3), last = mean_return_of(s.log, 27, 30);
  double success = 0.0;
  for (std::size_t i = 27; i < 30; ++i) success += s.log[i].means.success_rate / 3;
  MESSAGE("mean return of the first 3 batches " << first << ", of the last 3 " << last
                                                << ", their success rate " << success);
  CHECK(last > first + 40.0);
  CHECK(success >= 0.6);
  CHECK(mean_std(s.log.back()) < mean_std(s.log.front()));
  CHECK(s.episodes == 600);
  CHECK(sum.episodes == 600);
  CHECK(sum.brief_report().find("REINFORCE: budget_reached after 30 updates") != std::string::npos);
}

TEST_CASE("training is bitwise identical on 1 and 2 threads") {
  const ReinforceOptions o = tiny_options(30);
  ReinforceTrainer a(o, 3), b(o, 3);
  TrainState sa, sb;
  train(a, training_env_params(), 1, sa);
  const TrainSummary sum = train(b, training_env_params(), 2, sb);
  CHECK(sum.threads_used == 2);
  CHECK(a.params() == b.params());
  CHECK(a.optimiser().m == b.optimiser().m);
  REQUIRE(sa.log.size() == 3);
  for (std::size_t i = 0; i < sa.log.size(); ++i)
    CHECK(sa.log[i].means.mean_return == sb.log[i].means.mean_return);
  CHECK(a.params() != ReinforceTrainer(o, 3).params());
}

TEST_CASE("the parallel update: policy bytes identical on 1 and 2 threads with several gradient chunks") {
  ReinforceOptions o = tiny_options(30);
  o.gradient_chunk = 64;  // batches of 10 episodes of 50-250 steps: 8 chunks and more per update
  ReinforceTrainer a(o, 7), b(o, 7);
  TrainState sa, sb;
  train(a, training_env_params(), 1, sa);
  const TrainSummary sum = train(b, training_env_params(), 2, sb);
  CHECK(sum.threads_used == 2);
  REQUIRE(sa.log.size() == 3);
  CHECK(sa.env_steps / 3 > 4 * o.gradient_chunk);  // several chunks per update, so the threads share work
  const std::string pa = scratch_file("threads1.bin"), pb = scratch_file("threads2.bin");
  save_policy(pa, a.policy(), a.params());
  save_policy(pb, b.policy(), b.params());
  const auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  CHECK(bytes(pa) == bytes(pb));
  CHECK(a.optimiser().v == b.optimiser().v);
  for (std::size_t i = 0; i < sa.log.size(); ++i) CHECK(grad_norm(sa.log[i]) == grad_norm(sb.log[i]));
  // The chunk is part of the arithmetic (the order of the sums): another chunk moves the last bits only.
  ReinforceOptions whole = o;
  whole.gradient_chunk = 1 << 20;
  ReinforceTrainer c(whole, 7);
  TrainState sc;
  train(c, training_env_params(), 2, sc);
  CHECK(grad_norm(sc.log[0]) == doctest::Approx(grad_norm(sa.log[0])).epsilon(1e-4));
}

TEST_CASE("the linear learning-rate schedule decays lr from the first update to 0 at the budget") {
  ReinforceOptions o = tiny_options(40);
  o.lr_schedule = LrSchedule::linear;
  const ReinforceTrainer lin(o, 8);
  CHECK(lin.learning_rate(0) == o.adamw.lr);
  CHECK(lin.learning_rate(10) == doctest::Approx(0.75 * o.adamw.lr));
  CHECK(lin.learning_rate(30) == doctest::Approx(0.25 * o.adamw.lr));
  CHECK(lin.learning_rate(40) == 0.0);
  const ReinforceTrainer constant(tiny_options(40), 8);
  CHECK(constant.learning_rate(30) == o.adamw.lr);
  // The first update is the constant schedule's (factor 1); the second is not.
  ReinforceTrainer a(o, 8), b(tiny_options(40), 8);
  TrainState sa, sb;
  TrainHooks one;
  one.stop_requested = [&sa] { return sa.steps == 1; };
  train(a, training_env_params(), 0, sa, one);
  TrainHooks one_b;
  one_b.stop_requested = [&sb] { return sb.steps == 1; };
  train(b, training_env_params(), 0, sb, one_b);
  CHECK(a.params() == b.params());
  train(a, training_env_params(), 0, sa);
  train(b, training_env_params(), 0, sb);
  CHECK(a.params() != b.params());
  // AdamW's step with an explicit lr equals a step with those options.
  AdamWOptions half = o.adamw;
  half.lr = 0.5 * o.adamw.lr;
  AdamW<float> x(o.adamw, 3), y(half, 3);
  Eigen::VectorXf px = Eigen::VectorXf::Constant(3, 1.0f), py = px;
  const Eigen::VectorXf g = Eigen::VectorXf::LinSpaced(3, -1.0f, 2.0f);
  x.step(px, g, half.lr);
  y.step(py, g);
  CHECK(px == py);
}

TEST_CASE(
    "periodic evaluation: every K updates, mean-action episodes of their own stream, not in the budget") {
  ReinforceOptions o = tiny_options(40);
  o.eval_every = 2;
  o.eval_size = 3;
  ReinforceTrainer t(o, 9);
  CHECK(t.layout().extra_columns ==
        std::vector<std::string>{"grad_norm", "objective", "mean_std", "eval_return", "eval_success_rate",
                                 "eval_max_norm_risk", "eval_threshold_reached_rate"});
  CHECK(ReinforceTrainer(tiny_options(40), 9).layout().extra_columns.size() == 3);  // off: unchanged
  CHECK_FALSE(t.best_params());
  std::vector<PolicyVector> params_after;
  TrainHooks hooks;
  hooks.on_step = [&](const TrainState&) { params_after.push_back(t.params()); };
  TrainState s;
  train(t, training_env_params(), 0, s, hooks);
  REQUIRE(s.log.size() == 4);
  CHECK(s.episodes == 40);  // the 2 x 3 evaluation episodes are not counted
  for (std::size_t i = 0; i < 4; ++i) {
    INFO("update " << i + 1);
    CHECK(std::isnan(s.log[i].extra[3]) == (i % 2 == 0));  // rows 2 and 4 only
  }
  // Each evaluation is the mean-action run of periodic_eval_specs on periodic_eval_env, checked by hand.
  const std::vector<EpisodeSpec> specs = periodic_eval_specs(o.eval_size, 9);
  REQUIRE(specs.size() == 3);
  CHECK(specs[0].run_seed == periodic_eval_seed(9));
  CHECK(specs[0].run_seed != 9);
  CHECK(specs[2].index == 2);
  CHECK(specs[2].opponent == Opponent::cei);
  const EnvParams env = periodic_eval_env(training_env_params());
  CHECK(env.threshold.max == evaluation_env_params().threshold.max);
  CHECK_FALSE(env.end_when_robot_finishes);
  RolloutOptions mean;
  mean.actions = ActionMode::mean;
  for (std::size_t i : {1u, 3u}) {
    const BatchMeans m = batch_means(run_rollouts(t.policy(), params_after[i], env, specs, mean));
    CHECK(s.log[i].extra[3] == m.mean_return);
    CHECK(s.log[i].extra[4] == m.success_rate);
  }
  // The best: higher success, then higher return; its parameters are those after its update.
  const bool second_better =
      s.log[3].extra[4] > s.log[1].extra[4] ||
      (s.log[3].extra[4] == s.log[1].extra[4] && s.log[3].extra[3] > s.log[1].extra[3]);
  const std::size_t best = second_better ? 3 : 1;
  CHECK(t.best_update() == static_cast<long>(best + 1));
  CHECK(t.best_eval_return() == s.log[best].extra[3]);
  REQUIRE(t.best_params());
  CHECK(*t.best_params() == params_after[best]);
}

TEST_CASE("stop, save, load, continue: the same parameters as an uninterrupted run") {
  for (const bool issue12 : {false, true})
    for (const VarianceReduction vr :
         {VarianceReduction::batch_normalisation, VarianceReduction::running_baseline}) {
      ReinforceOptions o = tiny_options(40);
      o.variance_reduction = vr;
      o.max_grad_norm = 0.5;
      o.entropy_coef = 0.01;
      if (issue12) {  // the linear schedule and the periodic evaluation with its best checkpoint
        o.lr_schedule = LrSchedule::linear;
        o.eval_every = 1;
        o.eval_size = 2;
        o.gradient_chunk = 100;
      }
      ReinforceTrainer straight(o, 4);
      TrainState ss;
      train(straight, training_env_params(), 0, ss);
      ReinforceTrainer part(o, 4);
      TrainState ps;
      TrainHooks hooks;
      hooks.stop_requested = [&ps] { return ps.steps == 2; };
      const TrainSummary s1 = train(part, training_env_params(), 0, ps, hooks);
      CHECK(s1.termination == TrainTermination::stop_requested);
      CHECK(ps.episodes == 20);
      const std::string path = scratch_file("state.bin");
      save_train_state(path, part, ps);
      ReinforceTrainer resumed(o, 4);
      TrainState rs = load_train_state(path, resumed);
      CHECK(rs.episodes == 20);
      CHECK(rs.log.size() == 2);
      CHECK(resumed.params() == part.params());
      train(resumed, training_env_params(), 0, rs);
      INFO(to_string(vr));
      CHECK(resumed.params() == straight.params());
      CHECK(resumed.optimiser().v == straight.optimiser().v);
      CHECK(resumed.optimiser().steps == 4);
      CHECK(rs.env_steps == ss.env_steps);
      if (vr == VarianceReduction::running_baseline) CHECK(resumed.baseline() == straight.baseline());
      CHECK(resumed.best_update() == straight.best_update());
      CHECK(resumed.best_params() == straight.best_params());
      if (issue12) CHECK(resumed.best_update() > 0);
      REQUIRE(rs.log.size() == 4);
      for (std::size_t i = 0; i < 4; ++i) {
        CHECK(grad_norm(rs.log[i]) == grad_norm(ss.log[i]));
        CHECK(rs.log[i].means.mean_rewards.input_change == ss.log[i].means.mean_rewards.input_change);
        CHECK(rs.log[i].step == static_cast<long>(i + 1));
      }
    }
}

TEST_CASE("an absurd learning rate stops training with a message naming the update, the state stays good") {
  ReinforceOptions o = tiny_options(200);
  o.adamw.lr = 1e37;
  o.adamw.weight_decay = 0.0;
  ReinforceTrainer t(o, 5);
  TrainState s;
  const TrainSummary sum = train(t, training_env_params(), 0, s);
  REQUIRE(sum.termination == TrainTermination::non_finite);
  MESSAGE(sum.message);
  const std::string label = "update " + std::to_string(s.steps + 1) + ": ";
  CHECK(sum.message.rfind(label, 0) == 0);
  CHECK(sum.message.find("the state keeps update " + std::to_string(s.steps)) != std::string::npos);
  CHECK(t.params().allFinite());
  CHECK(s.log.size() == static_cast<std::size_t>(s.steps));
  CHECK(s.episodes == 10 * s.steps);
  CHECK(sum.brief_report().find("non_finite") != std::string::npos);
}

TEST_CASE("the running baseline and clipping change the update as documented") {
  ReinforceOptions o = tiny_options(20);
  o.variance_reduction = VarianceReduction::running_baseline;
  ReinforceTrainer t(o, 6);
  TrainState s;
  CHECK(std::isnan(t.baseline()));
  train(t, training_env_params(), 0, s);
  // b starts at batch 1's mean G and moves 10 % towards batch 2's.
  CHECK(std::isfinite(t.baseline()));
  ReinforceOptions c = tiny_options(10);
  c.max_grad_norm = 1e-12;  // far below AdamW's eps: the step shrinks to almost nothing
  ReinforceTrainer clipped(c, 6), free(tiny_options(10), 6);
  TrainState cs, fs;
  const PolicyVector start = clipped.params();
  train(clipped, training_env_params(), 0, cs);
  train(free, training_env_params(), 0, fs);
  CHECK(grad_norm(cs.log[0]) == grad_norm(fs.log[0]));  // logged before clipping
  CHECK((clipped.params() - start).norm() < 0.01 * (free.params() - start).norm());
}

TEST_CASE("state files refuse another seed, another network, other AdamW options, damage") {
  const ReinforceOptions o = tiny_options(10);
  ReinforceTrainer t(o, 7);
  TrainState s;
  train(t, training_env_params(), 0, s);
  const std::string path = scratch_file("checked.bin");
  save_train_state(path, t, s);
  ReinforceTrainer same(o, 7);
  load_train_state(path, same);
  CHECK(same.params() == t.params());
  ReinforceTrainer other_seed(o, 8);
  CHECK_THROWS_WITH_AS(load_train_state(path, other_seed), doctest::Contains("seed 7, not 8"),
                       std::runtime_error);
  ReinforceOptions wide = o;
  wide.policy.hidden_sizes = {32, 16};
  ReinforceTrainer wide_trainer(wide, 7);
  CHECK_THROWS_WITH_AS(load_train_state(path, wide_trainer), doctest::Contains("13-[16,16]-2"),
                       std::runtime_error);
  ReinforceOptions lr = o;
  lr.adamw.lr = 2e-3;
  ReinforceTrainer lr_trainer(lr, 7);
  CHECK_THROWS_WITH_AS(load_train_state(path, lr_trainer),
                       doctest::Contains("AdamW lr is 1e-04 in the file but 0.002"), std::runtime_error);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string cut = scratch_file("cut.bin");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, 40);
  ReinforceTrainer fresh(o, 7);
  CHECK_THROWS_WITH_AS(load_train_state(cut, fresh), doctest::Contains("truncated"), std::runtime_error);
  std::string flipped = bytes;
  flipped[63] =
      static_cast<char>(flipped[63] ^ 0x40);  // inside wall_s (after magic, version, name, seed, counters)
  const std::string bad = scratch_file("bad.bin");
  std::ofstream(bad, std::ios::binary) << flipped;
  CHECK_THROWS_WITH_AS(load_train_state(bad, fresh), doctest::Contains("checksum"), std::runtime_error);
  // A run with periodic evaluation: its state holds the best checkpoint, which a trainer without refuses.
  ReinforceOptions eval = o;
  eval.eval_every = 1;
  ReinforceTrainer evaluating(eval, 7);
  const std::string eval_path = scratch_file("eval.bin");
  save_train_state(eval_path, evaluating, TrainState{});
  CHECK_THROWS_WITH_AS(load_train_state(eval_path, fresh), doctest::Contains("holds a best checkpoint"),
                       std::runtime_error);
  ReinforceTrainer evaluating_too(eval, 7);
  CHECK_THROWS_WITH_AS(load_train_state(path, evaluating_too), doctest::Contains("trainer columns"),
                       std::runtime_error);  // 3 columns in the log, 6 with the evaluation's
}
