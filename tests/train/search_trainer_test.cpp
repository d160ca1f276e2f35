// The search trainer loop on a tiny network: budgets stop exactly (or cut the
// last generation), common random numbers, 1 vs 2 threads, bit-identical
// resume through the state file, refusals, options; reward-term scaling.
#include "salsa/train/search_trainer.hpp"

#include <doctest/doctest.h>

#include "test_util.hpp"

#include <filesystem>
#include <stdexcept>
#include <string>

#include "salsa/train/reward_scale.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

// A fast run: 13-[8]-2 on the `none` stage, K = 3 episodes per candidate.
SearchTrainerOptions tiny(const std::string& trainer, long episodes) {
  SearchTrainerOptions o;
  o.trainer = trainer;
  o.policy.hidden_sizes = {8};
  o.curriculum.none_episodes = 1000000;
  o.episodes = episodes;
  o.eval_episodes = 3;
  o.population = trainer.rfind("nlopt:", 0) == 0 ? 0 : 4;
  return o;
}

// A scratch file path for one test.
std::string scratch_file(const std::string& name) {
  const fs::path dir = fs::path(SALSA_TEST_TMP) / "search_trainer";
  fs::create_directories(dir);
  return (dir / name).string();
}

// The log without wall times (they differ between runs).
std::vector<SearchLogRowCurve> without_wall(std::vector<SearchLogRowCurve> log) {
  for (SearchLogRowCurve& r : log) r.wall_s = 0.0;
  return log;
}

// Field-by-field equality of two logs (NaN equal to NaN).
bool same_log(const std::vector<SearchLogRowCurve>& a, const std::vector<SearchLogRowCurve>& b) {
  if (a.size() != b.size()) return false;
  const auto eq = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  for (std::size_t i = 0; i < a.size(); ++i) {
    const SearchLogRowCurve& x = a[i];
    const SearchLogRowCurve& y = b[i];
    if (x.generation != y.generation || x.episodes != y.episodes || x.env_steps != y.env_steps ||
        !eq(x.mean_return, y.mean_return) || !eq(x.success_rate, y.success_rate) ||
        !eq(x.best_return, y.best_return) || !eq(x.sigma, y.sigma) || !eq(x.grad_norm, y.grad_norm) ||
        !eq(x.mean_steps, y.mean_steps) || !eq(x.mean_rewards.progress, y.mean_rewards.progress))
      return false;
  }
  return true;
}

using salsa::test::error_of;

}  // namespace

TEST_CASE("SearchTrainerOptions: each rule names its field, the trainer names") {
  std::string error;
  CHECK(tiny("sep-cmaes", 100).is_valid(&error));
  SearchTrainerOptions o = tiny("ppo", 100);
  CHECK_FALSE(o.is_valid(&error));
  CHECK(error.find("SearchTrainerOptions::trainer = ppo: must be one of cmaes, sep-cmaes, openai-es, nlopt:GN_ESCH") !=
        std::string::npos);
  const auto rule = [&](auto change, const char* field) {
    SearchTrainerOptions x = tiny("cmaes", 100);
    change(x);
    CHECK_FALSE(x.is_valid(&error));
    CHECK(error.find(field) != std::string::npos);
  };
  rule([](SearchTrainerOptions& x) { x.episodes = 0; }, "SearchTrainerOptions::episodes");
  rule([](SearchTrainerOptions& x) { x.env_steps = -1; }, "SearchTrainerOptions::env_steps");
  rule([](SearchTrainerOptions& x) { x.eval_episodes = 0; }, "SearchTrainerOptions::eval_episodes");
  rule([](SearchTrainerOptions& x) { x.population = -1; }, "SearchTrainerOptions::population");
  rule([](SearchTrainerOptions& x) { x.sigma = -1; }, "SearchTrainerOptions::sigma");
  rule([](SearchTrainerOptions& x) { x.box_half_width = -1; }, "SearchTrainerOptions::box_half_width");
  rule([](SearchTrainerOptions& x) { x.ipop_restarts = -1; }, "SearchTrainerOptions::ipop_restarts");
  rule([](SearchTrainerOptions& x) { x.learning_rate = 0; }, "SearchTrainerOptions::learning_rate");
  rule([](SearchTrainerOptions& x) { x.weight_decay = -1; }, "SearchTrainerOptions::weight_decay");
  rule([](SearchTrainerOptions& x) { x.max_memory_mb = 0; }, "SearchTrainerOptions::max_memory_mb");
  rule([](SearchTrainerOptions& x) { x.policy.obs_size = 5; }, "SearchTrainerOptions::policy");
  CHECK(search_trainer_names().size() == 10);
}

TEST_CASE("refusals say why and which space would work") {
  SearchTrainerOptions o = tiny("cmaes", 12000);
  const std::string cma = search_feasibility(o, 137732);
  CHECK(cma.find("cmaes needs 304 GB for d = 137732 (C and B: 16 d^2 bytes") != std::string::npos);
  CHECK(cma.find("use --space subspace:500 or --trainer sep-cmaes") != std::string::npos);
  CHECK(search_feasibility(o, 500).empty());
  o = tiny("nlopt:LN_BOBYQA", 12000);
  const std::string bobyqa = search_feasibility(o, 137732);
  CHECK(bobyqa.find("nlopt:LN_BOBYQA needs 1.1 TB for d = 137732") != std::string::npos);
  CHECK(bobyqa.find("use --space subspace:") != std::string::npos);
  // The initial design over the episode budget: 2 d + 1 evaluations of K = 3 episodes.
  const std::string design = search_feasibility(o, 5000);
  CHECK(design.find("needs 10001 evaluations (30003 episodes at --eval-episodes 3) before its first step") !=
        std::string::npos);
  CHECK(design.find("use --space subspace:1999 (or smaller)") != std::string::npos);  // 3 (2 d + 1) <= 12000
  o = tiny("sep-cmaes", 10);
  CHECK(search_feasibility(o, 50).find("needs 12 episodes per generation (population 4 x --eval-episodes 3) but "
                                       "the budget is 10 episodes") != std::string::npos);
  // The run refuses at construction with the same message.
  SearchTrainerOptions big = tiny("cmaes", 1000);
  big.policy.hidden_sizes = {64, 64};
  CHECK(error_of([&] { SearchRun run(big, 1); }).find("cmaes needs") != std::string::npos);
  big.space = parse_search_space("subspace:50");
  CHECK(error_of([&] { SearchRun run(big, 1); }).empty());
}

TEST_CASE("the loop: P K episodes per generation, the episode budget stops exactly, or cuts the last generation") {
  SearchRun run(tiny("sep-cmaes", 36), 3);  // 3 generations of 4 x 3
  SearchTrainerState state;
  long seen = 0;
  SearchHooks hooks;
  hooks.on_generation = [&](const SearchTrainerState& s) { seen = s.generations; };
  const SearchTrainSummary s = train_search(run, training_env_params(), 1, state, hooks);
  CHECK(s.termination == SearchTrainTermination::budget_episodes);
  CHECK(state.episodes == 36);
  CHECK(state.generations == 3);
  CHECK(seen == 3);
  REQUIRE(state.log.size() == 3);
  CHECK(state.log[0].episodes == 12);
  CHECK(state.log[2].env_steps == state.env_steps);
  CHECK(run.strategy->evaluations() == 12);
  CHECK(state.log[0].stage_first == Opponent::none);
  CHECK(s.brief_report().find("sep-cmaes: budget_episodes after 3 generations (36 episodes") != std::string::npos);
  // best_return is the best candidate's mean return, never below the generation's mean.
  for (const SearchLogRowCurve& r : state.log) CHECK(r.best_return >= r.mean_return - 1e-9);
  // 40 episodes: the fourth generation (12) does not fit in the 4 left.
  SearchRun cut(tiny("sep-cmaes", 40), 3);
  SearchTrainerState cs;
  const SearchTrainSummary c = train_search(cut, training_env_params(), 1, cs);
  CHECK(c.termination == SearchTrainTermination::budget_cut);
  CHECK(cs.episodes == 36);
  CHECK(c.message.find("the next generation needs 12 episodes but 4 of the budget of 40 remain") != std::string::npos);
  CHECK(same_log(without_wall(cs.log), without_wall(state.log)));
}

TEST_CASE("the env-step budget stops after the generation that reaches it") {
  SearchTrainerOptions o = tiny("openai-es", 1000);
  o.env_steps = 1;
  SearchRun run(o, 3);
  SearchTrainerState state;
  const SearchTrainSummary s = train_search(run, training_env_params(), 1, state);
  CHECK(s.termination == SearchTrainTermination::budget_env_steps);
  CHECK(state.generations == 1);
  CHECK(state.episodes == 12);
}

TEST_CASE("common random numbers: every candidate meets the same episodes, the curriculum follows the episode count") {
  // With sigma tiny, every candidate is theta0 in float: same specs, so the same returns.
  SearchTrainerOptions o = tiny("openai-es", 24);
  o.sigma = 1e-30;
  o.curriculum.none_episodes = 12;
  o.curriculum.stationary_episodes = 1000;
  SearchRun run(o, 5);
  SearchTrainerState state;
  train_search(run, training_env_params(), 2, state);
  REQUIRE(state.log.size() == 2);
  CHECK(state.log[0].best_return == doctest::Approx(state.log[0].mean_return).epsilon(1e-12));
  CHECK(state.log[1].best_return == doctest::Approx(state.log[1].mean_return).epsilon(1e-12));
  CHECK(state.log[0].stage_first == Opponent::none);
  CHECK(state.log[1].stage_first == Opponent::stationary);  // the generation starting at episode 12
}

TEST_CASE("1 and 2 threads give identical runs") {
  for (const char* trainer : {"sep-cmaes", "nlopt:LN_SBPLX"}) {
    CAPTURE(trainer);
    SearchTrainerOptions o = tiny(trainer, 24);
    o.space = parse_search_space("subspace:6");
    SearchRun a(o, 9), b(o, 9);
    SearchTrainerState sa, sb;
    train_search(a, training_env_params(), 1, sa);
    train_search(b, training_env_params(), 2, sb);
    CHECK(same_log(without_wall(sa.log), without_wall(sb.log)));
    CHECK(deployed_params(a.space, *a.strategy) == deployed_params(b.space, *b.strategy));
  }
}

TEST_CASE("resume through the state file continues bit for bit (every strategy family)") {
  const std::pair<const char*, const char*> cases[] = {
      {"sep-cmaes", "full"}, {"openai-es", "layers:head"}, {"cmaes", "subspace:5"}, {"nlopt:LN_SBPLX", "subspace:3"}};
  for (const auto& [trainer, space] : cases) {
    CAPTURE(trainer);
    SearchTrainerOptions o = tiny(trainer, 24);
    o.space = parse_search_space(space);
    SearchRun straight(o, 4);
    SearchTrainerState ss;
    train_search(straight, training_env_params(), 1, ss);
    // Half the budget, save, a fresh run loads it and goes on with the full budget.
    SearchTrainerOptions half = o;
    half.episodes = 12;
    SearchRun first(half, 4);
    SearchTrainerState fs1;
    train_search(first, training_env_params(), 2, fs1);
    const std::string path = scratch_file(std::string("state_") + std::to_string(o.trainer.size()) + ".bin");
    save_search_state(path, first, fs1);
    SearchRun second(o, 4);
    SearchTrainerState fs2 = load_search_state(path, second);
    CHECK(fs2.episodes == 12);
    train_search(second, training_env_params(), 1, fs2);
    CHECK(fs2.episodes == ss.episodes);
    CHECK(same_log(without_wall(fs2.log), without_wall(ss.log)));
    CHECK(deployed_params(second.space, *second.strategy) == deployed_params(straight.space, *straight.strategy));
    // Another seed or trainer is refused, naming both.
    SearchRun other_seed(o, 5);
    CHECK_THROWS_WITH_AS(load_search_state(path, other_seed), doctest::Contains("resume with --seed 4"),
                         std::runtime_error);
  }
  SearchRun sep(tiny("sep-cmaes", 24), 4);
  const std::string path = scratch_file("state_9.bin");
  save_search_state(path, sep, {});
  SearchRun oes(tiny("openai-es", 24), 4);
  CHECK_THROWS_WITH_AS(load_search_state(path, oes), doctest::Contains("holds sep-cmaes in full"), std::runtime_error);
}

TEST_CASE("the deployed point is theta0 + P mean, sigma auto is 0.02 per parameter") {
  SearchTrainerOptions o = tiny("sep-cmaes", 24);
  o.space = parse_search_space("subspace:4");
  SearchRun run(o, 2);
  CHECK(deployed_params(run.space, *run.strategy) == run.theta0);  // mean 0 before training
  const Eigen::Index n = run.policy.num_params();
  CHECK(resolved_sigma(o, n, 4) == doctest::Approx(0.02 * std::sqrt(n / 4.0)));
  CHECK(resolved_sigma(tiny("cmaes", 1), n, static_cast<int>(n)) == 0.02);
  CHECK(resolved_box(tiny("nlopt:LN_SBPLX", 1), n, static_cast<int>(n)) == doctest::Approx(0.2));
  CHECK(run.options.init_seed != 0);
  CHECK(run.options.space.projection_seed != 0);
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
  CHECK(message("collision=x").find("the factor of 'collision=x' is not a finite number") != std::string::npos);
  CHECK(message("collision=inf").find("not a finite number") != std::string::npos);
  CHECK(message("finish=1,finish=2").find("term 'finish' is given twice") != std::string::npos);
}
