// The search trainer on a tiny network, made through its registry entries:
// budgets stop exactly (or cut the last generation), common random numbers, 1
// vs 2 threads, bit-identical resume through the state file, refusals,
// options; reward-term scaling.
#include "salsa/train/search_trainer.hpp"

#include <doctest/doctest.h>

#include "test_util.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>

#include "salsa/train/nlopt_search.hpp"
#include "salsa/train/reward_scale.hpp"
#include "salsa/train/trainer_registry.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

// A fast run: 13-[8]-2 on the `none` stage, K = 3 episodes per candidate.
TrainerConfig tiny(const std::string& trainer, long episodes) {
  TrainerConfig c;
  c.trainer = trainer;
  c.policy.hidden_sizes = {8};
  c.curriculum.none_episodes = 1000000;
  c.episodes = episodes;
  c.values["eval-episodes"] = "3";
  if (trainer.rfind("nlopt:", 0) != 0) c.values["population"] = "4";
  return c;
}

// The registry entry of a trainer name.
const TrainerEntry& entry_of(const std::string& trainer) {
  static const TrainerRegistry registry = builtin_trainers();
  const TrainerEntry* e = registry.find(trainer);
  REQUIRE(e != nullptr);
  return *e;
}

// The search trainer of a config (through its registry entry).
std::unique_ptr<SearchTrainer> make(const TrainerConfig& c, std::uint64_t seed) {
  TrainerConfig s = c;
  s.seed = seed;
  std::unique_ptr<Trainer> t = entry_of(c.trainer).make(s);
  return std::unique_ptr<SearchTrainer>(dynamic_cast<SearchTrainer*>(t.release()));
}

// A scratch file path for one test.
std::string scratch_file(const std::string& name) {
  const fs::path dir = fs::path(SALSA_TEST_TMP) / "search_trainer";
  fs::create_directories(dir);
  return (dir / name).string();
}

// The search trainer's own curve columns.
double best_return(const CurveRow& r) { return r.extra.at(0); }

// Field-by-field equality of two logs without wall times (NaN equal to NaN).
bool same_log(const std::vector<CurveRow>& a, const std::vector<CurveRow>& b) {
  if (a.size() != b.size()) return false;
  const auto eq = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  for (std::size_t i = 0; i < a.size(); ++i) {
    const CurveRow& x = a[i];
    const CurveRow& y = b[i];
    if (x.step != y.step || x.episodes != y.episodes || x.env_steps != y.env_steps ||
        !eq(x.means.mean_return, y.means.mean_return) || !eq(x.means.success_rate, y.means.success_rate) ||
        !eq(x.means.mean_steps, y.means.mean_steps) ||
        !eq(x.means.mean_rewards.progress, y.means.mean_rewards.progress) || x.extra.size() != y.extra.size())
      return false;
    for (std::size_t k = 0; k < x.extra.size(); ++k)
      if (!eq(x.extra[k], y.extra[k])) return false;
  }
  return true;
}

using salsa::test::error_of;

}  // namespace

TEST_CASE("SearchTrainerOptions and the strategies' options: each rule names its field") {
  std::string error;
  CHECK(search_trainer_options(tiny("sep-cmaes", 100)).is_valid(&error));
  const auto rule = [&](const char* trainer, const char* option, const char* value, const char* field) {
    TrainerConfig c = tiny(trainer, 100);
    c.values[option] = value;
    const std::string message = entry_of(trainer).is_valid(c);
    CHECK(message.find(field) != std::string::npos);
  };
  rule("cmaes", "eval-episodes", "0", "SearchTrainerOptions::eval_episodes");
  rule("cmaes", "population", "-1", "SearchTrainerOptions::population");
  rule("cmaes", "sigma", "-1", "SearchTrainerOptions::sigma");
  rule("cmaes", "max-memory-mb", "0", "SearchTrainerOptions::max_memory_mb");
  rule("cmaes", "ipop", "-1", "CmaTrainerOptions::ipop_restarts");
  rule("sep-cmaes", "ipop", "-1", "CmaTrainerOptions::ipop_restarts");
  rule("nlopt:LN_SBPLX", "box", "-1", "NloptTrainerOptions::box_half_width");
  rule("openai-es", "lr", "0", "OpenAiEsTrainerOptions::learning_rate");
  rule("openai-es", "weight-decay", "-1", "OpenAiEsTrainerOptions::weight_decay");
  rule("cmaes", "population", "x", "--population 'x': expected an integer");
  TrainerConfig c = tiny("cmaes", 0);
  CHECK(entry_of("cmaes").is_valid(c).find("SearchTrainerOptions::episodes") != std::string::npos);
  c = tiny("cmaes", 100);
  c.env_steps_budget = -1;
  CHECK(entry_of("cmaes").is_valid(c).find("SearchTrainerOptions::env_steps") != std::string::npos);
  c = tiny("cmaes", 100);
  c.policy.obs_size = 5;
  CHECK(entry_of("cmaes").is_valid(c).find("SearchTrainerOptions::policy") != std::string::npos);
  CHECK(entry_of("nlopt:LN_SBPLX").trainer_names().size() == 7);
}

TEST_CASE("refusals say why and which space would work") {
  TrainerConfig o = tiny("cmaes", 12000);
  o.policy.hidden_sizes = {256, 256, 256};  // d = 137732 in --space full
  const std::string cma = entry_of("cmaes").feasibility(o);
  CHECK(cma.find("cmaes needs 304 GB for d = 137732 (C and B: 16 d^2 bytes") != std::string::npos);
  CHECK(cma.find("use --space subspace:500 or --trainer sep-cmaes") != std::string::npos);
  o.values["space"] = "subspace:500";
  CHECK(entry_of("cmaes").feasibility(o).empty());
  o = tiny("nlopt:LN_BOBYQA", 12000);
  o.policy.hidden_sizes = {256, 256, 256};
  const std::string bobyqa = entry_of("nlopt:LN_BOBYQA").feasibility(o);
  CHECK(bobyqa.find("nlopt:LN_BOBYQA needs 1.1 TB for d = 137732") != std::string::npos);
  CHECK(bobyqa.find("use --space subspace:") != std::string::npos);
  // The initial design over the episode budget: 2 d + 1 evaluations of K = 3 episodes.
  o.values["space"] = "subspace:5000";
  const std::string design = entry_of("nlopt:LN_BOBYQA").feasibility(o);
  CHECK(design.find("needs 10001 evaluations (30003 episodes at --eval-episodes 3) before its first step") !=
        std::string::npos);
  CHECK(design.find("use --space subspace:1999 (or smaller)") != std::string::npos);  // 3 (2 d + 1) <= 12000
  o = tiny("sep-cmaes", 10);
  CHECK(entry_of("sep-cmaes")
            .feasibility(o)
            .find("needs 12 episodes per generation (population 4 x "
                  "--eval-episodes 3) but the budget is 10 episodes") != std::string::npos);
  // The trainer refuses at construction with the same message.
  TrainerConfig big = tiny("cmaes", 1000);
  big.policy.hidden_sizes = {64, 64};
  CHECK(error_of([&] { make(big, 1); }).find("cmaes needs") != std::string::npos);
  big.values["space"] = "subspace:50";
  CHECK(error_of([&] { make(big, 1); }).empty());
}

TEST_CASE(
    "the loop: P K episodes per generation, the episode budget stops exactly, or cuts the last generation") {
  auto run = make(tiny("sep-cmaes", 36), 3);  // 3 generations of 4 x 3
  TrainState state;
  long seen = 0;
  TrainHooks hooks;
  hooks.on_step = [&](const TrainState& s) { seen = s.steps; };
  const TrainSummary s = train(*run, training_env_params(), 1, state, hooks);
  CHECK(s.termination == TrainTermination::budget_episodes);
  CHECK(state.episodes == 36);
  CHECK(state.steps == 3);
  CHECK(seen == 3);
  REQUIRE(state.log.size() == 3);
  CHECK(state.log[0].episodes == 12);
  CHECK(state.log[2].env_steps == state.env_steps);
  CHECK(run->strategy().evaluations() == 12);
  CHECK(state.log[0].means.stage_first == Opponent::none);
  CHECK(s.brief_report().find("sep-cmaes: budget_episodes after 3 generations (36 episodes") !=
        std::string::npos);
  // best_return is the best candidate's mean return, never below the generation's mean.
  for (const CurveRow& r : state.log) CHECK(best_return(r) >= r.means.mean_return - 1e-9);
  // 40 episodes: the fourth generation (12) does not fit in the 4 left.
  auto cut = make(tiny("sep-cmaes", 40), 3);
  TrainState cs;
  const TrainSummary c = train(*cut, training_env_params(), 1, cs);
  CHECK(c.termination == TrainTermination::budget_cut);
  CHECK(cs.episodes == 36);
  CHECK(c.message.find("the next generation needs 12 episodes but 4 of the budget of 40 remain") !=
        std::string::npos);
  CHECK(same_log(cs.log, state.log));
}

TEST_CASE("the env-step budget stops after the generation that reaches it") {
  TrainerConfig o = tiny("openai-es", 1000);
  o.env_steps_budget = 1;
  auto run = make(o, 3);
  TrainState state;
  const TrainSummary s = train(*run, training_env_params(), 1, state);
  CHECK(s.termination == TrainTermination::budget_env_steps);
  CHECK(state.steps == 1);
  CHECK(state.episodes == 12);
}

TEST_CASE(
    "common random numbers: every candidate meets the same episodes, the curriculum follows the episode "
    "count") {
  // With sigma tiny, every candidate is theta0 in float: same specs, so the same returns.
  TrainerConfig o = tiny("openai-es", 24);
  o.values["sigma"] = "1e-30";
  o.curriculum.none_episodes = 12;
  o.curriculum.stationary_episodes = 1000;
  auto run = make(o, 5);
  TrainState state;
  train(*run, training_env_params(), 2, state);
  REQUIRE(state.log.size() == 2);
  CHECK(best_return(state.log[0]) == doctest::Approx(state.log[0].means.mean_return).epsilon(1e-12));
  CHECK(best_return(state.log[1]) == doctest::Approx(state.log[1].means.mean_return).epsilon(1e-12));
  CHECK(state.log[0].means.stage_first == Opponent::none);
  CHECK(state.log[1].means.stage_first == Opponent::stationary);  // the generation starting at episode 12
}

TEST_CASE("1 and 2 threads give identical runs") {
  for (const char* trainer : {"sep-cmaes", "nlopt:LN_SBPLX", "ars", "snes", "openai-es"}) {
    CAPTURE(trainer);
    TrainerConfig o = tiny(trainer, 24);
    o.values["space"] = "subspace:6";
    if (std::string(trainer) == "ars" || std::string(trainer) == "openai-es") o.values["obs-norm"] = "on";
    auto a = make(o, 9), b = make(o, 9);
    TrainState sa, sb;
    train(*a, training_env_params(), 1, sa);
    train(*b, training_env_params(), 2, sb);
    CHECK(same_log(sa.log, sb.log));
    CHECK(a->deployed_params() == b->deployed_params());
  }
}

TEST_CASE("resume through the state file continues bit for bit (every strategy family)") {
  const std::pair<const char*, const char*> cases[] = {
      {"sep-cmaes", "full"},    {"openai-es", "layers:head"},
      {"cmaes", "subspace:5"},  {"nlopt:LN_SBPLX", "subspace:3"},
      {"ars", "full"},          {"snes", "full"},
      {"ars+obs-norm", "full"}, {"sep-cmaes+obs-norm", "layers:head"}};
  for (const auto& c : cases) {  // no structured binding: clang 14 cannot capture one in CAPTURE
    const auto& name = c.first;
    const auto& space = c.second;
    CAPTURE(name);
    const std::string label = name, trainer = label.substr(0, label.find('+'));
    TrainerConfig o = tiny(trainer, 24);
    o.values["space"] = space;
    if (label.find("+obs-norm") != std::string::npos) o.values["obs-norm"] = "on";
    auto straight = make(o, 4);
    TrainState ss;
    train(*straight, training_env_params(), 1, ss);
    // Half the budget, save, a fresh trainer loads it and goes on with the full budget.
    TrainerConfig half = o;
    half.episodes = 12;
    auto first = make(half, 4);
    TrainState fs1;
    train(*first, training_env_params(), 2, fs1);
    const std::string path = scratch_file("state_" + std::to_string(label.size()) + ".bin");
    save_train_state(path, *first, fs1);
    auto second = make(o, 4);
    TrainState fs2 = load_train_state(path, *second);
    CHECK(fs2.episodes == 12);
    train(*second, training_env_params(), 1, fs2);
    CHECK(fs2.episodes == ss.episodes);
    CHECK(same_log(fs2.log, ss.log));
    CHECK(second->deployed_params() == straight->deployed_params());
    // Another seed is refused, naming both.
    auto other_seed = make(o, 5);
    CHECK_THROWS_WITH_AS(load_train_state(path, *other_seed), doctest::Contains("resume with --seed 4"),
                         std::runtime_error);
    // A fresh trainer refuses to continue a state it did not load.
    CHECK_THROWS_AS(train(*make(o, 4), training_env_params(), 1, fs1), std::invalid_argument);
  }
  auto sep = make(tiny("sep-cmaes", 24), 4);
  const std::string path = scratch_file("state_9.bin");
  save_train_state(path, *sep, {});
  auto oes = make(tiny("openai-es", 24), 4);
  CHECK_THROWS_WITH_AS(load_train_state(path, *oes),
                       doctest::Contains("holds a sep-cmaes run, not openai-es"), std::runtime_error);
  TrainerConfig layers = tiny("sep-cmaes", 24);
  layers.values["space"] = "layers:head";
  auto other_space = make(layers, 4);
  CHECK_THROWS_WITH_AS(load_train_state(path, *other_space), doctest::Contains("holds sep-cmaes in full"),
                       std::runtime_error);
}

TEST_CASE("the deployed point is theta0 + P mean, sigma auto is 0.02 per parameter") {
  TrainerConfig o = tiny("sep-cmaes", 24);
  o.values["space"] = "subspace:4";
  auto run = make(o, 2);
  CHECK(run->deployed_params() == run->theta0());  // mean 0 before training
  const Eigen::Index n = run->policy().num_params();
  CHECK(resolved_sigma(run->options(), n, 4) == doctest::Approx(0.02 * std::sqrt(n / 4.0)));
  CHECK(resolved_sigma(search_trainer_options(tiny("cmaes", 1)), n, static_cast<int>(n)) == 0.02);
  CHECK(resolved_box(NloptTrainerOptions{}, 0.02) == doctest::Approx(0.2));
  CHECK(run->options().init_seed != 0);
  CHECK(run->options().space.projection_seed != 0);
  nlohmann::json config;
  run->describe(config);
  CHECK(config["run"]["search"]["dimension"] == 4);
  CHECK(config["run"]["search"]["ipop_restarts"] == 0);
  CHECK(config.contains("search_space"));
}

TEST_CASE("reward scale: TERM=FACTOR items scale the MODEL 6 weights, errors list the valid terms") {
  const RewardScale s = parse_reward_scale("collision=2,perceived_risk=0");
  REQUIRE(s.size() == 2);
  const RewardWeights w = scale_reward_weights(RewardWeights{}, s);
  CHECK(w.collision == -100.0);
  CHECK(w.perceived_risk == 0.0);
  CHECK(w.finish == RewardWeights{}.finish);
  CHECK(parse_reward_scale("").empty());
  CHECK(reward_term_names().size() == 10);
  for (const std::string& t : reward_term_names()) CHECK(parse_reward_scale(t + "=0.5").size() == 1);
  const auto message = [](const char* text) { return error_of([&] { parse_reward_scale(text); }); };
  CHECK(message("colision=2").find("valid terms: progress, speed, heading, input, input_change, collision") !=
        std::string::npos);
  CHECK(message("collision").find("is not TERM=FACTOR") != std::string::npos);
  CHECK(message("collision=x").find("the factor of 'collision=x' is not a finite number") !=
        std::string::npos);
  CHECK(message("collision=inf").find("not a finite number") != std::string::npos);
  CHECK(message("finish=1,finish=2").find("term 'finish' is given twice") != std::string::npos);
}

TEST_CASE("--obs-norm: statistics of every training step, folded into the deployed first layer") {
  TrainerConfig o = tiny("ars", 24);
  o.values["obs-norm"] = "on";
  auto run = make(o, 3);
  CHECK(run->normaliser().count() == 0.0);
  TrainState state;
  train(*run, training_env_params(), 2, state);
  CHECK(run->normaliser().count() == static_cast<double>(state.env_steps));
  CHECK((run->normaliser().variance().array() > 0.0).any());
  PolicyVector expected = run->space().to_params(run->strategy().mean());
  run->normaliser().fold(run->policy(), expected);
  CHECK(run->deployed_params() == expected);
  CHECK(run->deployed_params() != run->space().to_params(run->strategy().mean()));
  nlohmann::json config;
  run->describe(config);
  CHECK(config["run"]["search"]["obs_norm"] == "on");
  // Off (the default): no key, the plain mean deployed.
  auto plain = make(tiny("ars", 24), 3);
  nlohmann::json plain_config;
  plain->describe(plain_config);
  CHECK_FALSE(plain_config["run"]["search"].contains("obs_norm"));
  o.values["obs-norm"] = "yes";
  CHECK(entry_of("ars").is_valid(o).find("--obs-norm must be 'on' or 'off', not 'yes'") != std::string::npos);
}

TEST_CASE("--eval-every: the deployed point plays REINFORCE's evaluation episodes every K generations") {
  for (const char* trainer : {"openai-es", "nlopt:LN_SBPLX", "ars", "sep-cmaes"}) {
    CAPTURE(trainer);
    TrainerConfig o = tiny(trainer, 1000);
    o.values["space"] = "subspace:3";
    o.values["eval-every"] = "2";
    o.values["eval-size"] = "3";
    auto run = make(o, 6);
    CHECK(run->layout().extra_columns ==
          std::vector<std::string>{"best_return", "best_ever_return", "sigma", "grad_norm", "eval_return",
                                   "eval_success_rate", "eval_max_norm_risk", "eval_threshold_reached_rate"});
    TrainHooks hooks;
    std::vector<PolicyVector> deployed;  // the deployed point after each generation
    hooks.on_step = [&](const TrainState&) { deployed.push_back(run->deployed_params()); };
    TrainState state;
    const long per_generation = run->next_step_episodes(state, 1000);
    TrainerConfig budget = o;
    budget.episodes = 4 * per_generation;
    run = make(budget, 6);
    train(*run, training_env_params(), 1, state, hooks);
    REQUIRE(state.log.size() == 4);
    CHECK(state.episodes == 4 * per_generation);  // the evaluations are not in the budget
    for (std::size_t g = 0; g < 4; ++g) {
      const std::vector<double>& x = state.log[g].extra;
      REQUIRE(x.size() == 8);
      if (g % 2 == 0) {  // generations 1 and 3: none due
        CHECK(std::isnan(x[4]));
        continue;
      }
      const PeriodicEval e = run_periodic_eval(run->policy(), deployed[g], training_env_params(), 3, 6, 2);
      CHECK(x[4] == e.means.mean_return);
      CHECK(x[5] == e.means.success_rate);
      CHECK(x[7] == e.threshold_reached_rate);
    }
    // The best of the two evaluations (generations 2 and 4), by the shared criterion.
    const std::vector<double>&e2 = state.log[1].extra, &e4 = state.log[3].extra;
    const bool fourth = e4[5] > e2[5] || (e4[5] == e2[5] && e4[4] > e2[4]);
    CHECK(run->best_checkpoint().step == (fourth ? 4 : 2));
    REQUIRE(run->best_params());
    CHECK(*run->best_params() == deployed[fourth ? 3 : 1]);
    nlohmann::json config;
    run->describe(config);
    CHECK(config["run"]["search"]["eval"]["every_generations"] == 2);
    CHECK(config["run"]["search"]["eval"]["seed"] == periodic_eval_seed(6));
  }
}

TEST_CASE("--eval-every off: the layout, config.json and the state bytes of a run without it") {
  TrainerConfig o = tiny("openai-es", 24);
  auto run = make(o, 6);
  CHECK(run->layout().extra_columns ==
        std::vector<std::string>{"best_return", "best_ever_return", "sigma", "grad_norm"});
  TrainState state;
  train(*run, training_env_params(), 1, state);
  CHECK_FALSE(run->best_params());
  nlohmann::json config;
  run->describe(config);
  CHECK_FALSE(config["run"]["search"].contains("eval"));
  // The trainer's bytes end with the strategy's state (no best-checkpoint record).
  std::ostringstream own(std::ios::binary);
  run->write_state(own);
  const std::string strategy = run->strategy().save_state();
  const std::string bytes = own.str();
  REQUIRE(bytes.size() > strategy.size());
  CHECK(bytes.substr(bytes.size() - strategy.size()) == strategy);
}

TEST_CASE("--eval-every: resume through the state file continues bit for bit, the best checkpoint included") {
  for (const char* trainer : {"openai-es", "nlopt:LN_SBPLX", "sep-cmaes+obs-norm", "snes"}) {
    CAPTURE(trainer);
    const std::string label = trainer, name = label.substr(0, label.find('+'));
    TrainerConfig o = tiny(name, 36);
    o.values["space"] = "subspace:3";
    o.values["eval-every"] = "1";
    o.values["eval-size"] = "2";
    if (label.find("+obs-norm") != std::string::npos) o.values["obs-norm"] = "on";
    auto straight = make(o, 8);
    TrainState ss;
    train(*straight, training_env_params(), 1, ss);
    TrainerConfig half = o;
    half.episodes = 12;
    auto first = make(half, 8);
    TrainState fs1;
    train(*first, training_env_params(), 2, fs1);
    REQUIRE(first->best_params());
    const std::string path = scratch_file("eval_state_" + std::to_string(label.size()) + ".bin");
    save_train_state(path, *first, fs1);
    auto second = make(o, 8);
    TrainState fs2 = load_train_state(path, *second);
    CHECK(second->best_checkpoint().step == first->best_checkpoint().step);
    train(*second, training_env_params(), 1, fs2);
    CHECK(same_log(fs2.log, ss.log));
    CHECK(second->deployed_params() == straight->deployed_params());
    REQUIRE(second->best_params());
    CHECK(second->best_checkpoint().step == straight->best_checkpoint().step);
    CHECK(*second->best_params() == *straight->best_params());
    // A trainer without --eval-every refuses the state (its bytes hold the best checkpoint).
    TrainerConfig off = o;
    off.values.erase("eval-every");
    auto without = make(off, 8);
    CHECK_THROWS_AS(load_train_state(path, *without), std::runtime_error);
  }
}

TEST_CASE("--budget-wall-s stops a search run at the first generation boundary after it") {
  TrainerConfig o = tiny("sep-cmaes", 1000);
  o.wall_s_budget = 1e-12;
  auto run = make(o, 3);
  CHECK(run->budget().wall_s == 1e-12);
  TrainState state;
  const TrainSummary s = train(*run, training_env_params(), 1, state);
  CHECK(s.termination == TrainTermination::budget_wall_s);
  CHECK(state.steps == 1);
  CHECK(s.brief_report().find("trained for the wall-time budget of 1e-12 s") != std::string::npos);
}

TEST_CASE("the periodic evaluation and wall-budget options: each rule names its field") {
  const std::pair<const char*, const char*> bad[] = {{"eval-every", "-1"}, {"eval-size", "0"}};
  for (const auto& [name, value] : bad) {
    TrainerConfig o = tiny("openai-es", 24);
    o.values[name] = value;
    const std::string field = std::string("SearchTrainerOptions::") +
                              (name == std::string("eval-every") ? "eval_every" : "eval_size");
    CHECK(entry_of("openai-es").is_valid(o).find(field) != std::string::npos);
  }
  TrainerConfig w = tiny("openai-es", 24);
  w.wall_s_budget = -1.0;
  CHECK(entry_of("openai-es").is_valid(w).find("SearchTrainerOptions::wall_s") != std::string::npos);
  CHECK(entry_of("reinforce").is_valid(w).find("ReinforceOptions::wall_s_budget") != std::string::npos);
}
