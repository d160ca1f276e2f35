// The training rollout engine: determinism over threads, candidate layout,
// trajectories, mean actions against the evaluation loop, errors, allocations.
#include "salsa/rl/rollout.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>

#include "salsa/rl/robot_episodes.hpp"

using namespace salsa;

#include "alloc_counter.hpp"

namespace {

// A small network (fast tests) and its parameters for `seed`.
Policy small_policy() {
  PolicyOptions o;
  o.hidden_sizes = {16, 16};
  return Policy(o);
}

// Specs of episodes first .. first + n - 1 on one stage.
std::vector<EpisodeSpec> specs_of(std::uint64_t seed, int first, int n, Opponent opponent) {
  std::vector<EpisodeSpec> s(n);
  for (int k = 0; k < n; ++k) s[k] = {seed, first + k, opponent, RobotKind::bicycle};
  return s;
}

// Two candidate columns: init seeds 1 and 2.
Eigen::MatrixXf two_candidates(const Policy& p) {
  Eigen::MatrixXf m(p.num_params(), 2);
  m.col(0) = init_params<float>(p, 1);
  m.col(1) = init_params<float>(p, 2);
  return m;
}

}  // namespace

TEST_CASE("rollouts are bitwise identical on 1 and 2 threads, on every stage, with trajectories") {
  const Policy p = small_policy();
  const Eigen::MatrixXf params = two_candidates(p);
  const EnvParams env = training_env_params();
  std::vector<EpisodeSpec> specs = specs_of(5, 0, 3, Opponent::none);
  for (const EpisodeSpec& s : specs_of(5, 3, 2, Opponent::stationary)) specs.push_back(s);
  for (const EpisodeSpec& s : specs_of(5, 5, 2, Opponent::cei)) specs.push_back(s);
  RolloutOptions o;
  o.keep_trajectories = true;
  o.threads = 1;
  const RolloutBatch a = run_rollouts(p, params, env, specs, o);
  o.threads = 2;
  const RolloutBatch b = run_rollouts(p, params, env, specs, o);
  REQUIRE(a.results.size() == 14);
  REQUIRE(b.results.size() == 14);
  CHECK(b.run.threads_used == 2);
  CHECK(a.env_steps == b.env_steps);
  for (std::size_t i = 0; i < a.results.size(); ++i) {
    INFO("slot " << i);
    CHECK(a.results[i].ret == b.results[i].ret);
    CHECK(a.results[i].steps == b.results[i].steps);
    CHECK(a.results[i].record.end_state == b.results[i].record.end_state);
    const Trajectory& ta = a.trajectories[i];
    const Trajectory& tb = b.trajectories[i];
    REQUIRE(ta.steps == tb.steps);
    CHECK(ta.actions.leftCols(ta.steps) == tb.actions.leftCols(tb.steps));
    CHECK(ta.observations.leftCols(ta.steps) == tb.observations.leftCols(tb.steps));
  }
  CHECK(std::isnan(a.at(0, 0).mean_cei_risk));
  CHECK(std::isfinite(a.at(0, 5).mean_cei_risk));
  CHECK(a.at(1, 5).record.cei[0].has_value());
  CHECK(a.at(1, 0).opponent == Opponent::none);
  CHECK(a.at(1, 6).opponent == Opponent::cei);
}

TEST_CASE("results are candidate-major, the same episode index gives the same world to every candidate") {
  const Policy p = small_policy();
  Eigen::MatrixXf params(p.num_params(), 3);
  params.col(0) = init_params<float>(p, 1);
  params.col(1) = init_params<float>(p, 2);
  params.col(2) = params.col(0);
  RolloutOptions o;
  o.keep_trajectories = true;
  const RolloutBatch b =
      run_rollouts(p, params, training_env_params(), specs_of(3, 10, 2, Opponent::none), o);
  REQUIRE(b.results.size() == 6);
  for (int c = 0; c < 3; ++c)
    for (int e = 0; e < 2; ++e) {
      CHECK(b.at(c, e).candidate == c);
      CHECK(b.at(c, e).episode == 10 + e);
    }
  CHECK(b.at(2, 0).ret == b.at(0, 0).ret);  // same parameters, same episode: same result
  CHECK(b.at(2, 1).ret == b.at(0, 1).ret);
  CHECK(b.at(1, 0).ret != b.at(0, 0).ret);
  // Same start state for every candidate (randomisation from (seed, index) only).
  CHECK(b.trajectories[0].observations.col(0) == b.trajectories[2].observations.col(0));
  CHECK(b.trajectories[0].observations.col(0) == b.trajectories[1 * 2].observations.col(0));
  CHECK(b.mean_return(0) == doctest::Approx((b.at(0, 0).ret + b.at(0, 1).ret) / 2));
}

TEST_CASE("trajectories add up to the results: rewards, steps, per-term totals") {
  const Policy p = small_policy();
  const Eigen::VectorXf params = init_params<float>(p, 4);
  RolloutOptions o;
  o.keep_trajectories = true;
  std::vector<EpisodeSpec> specs = specs_of(9, 0, 2, Opponent::none);
  specs.push_back({9, 2, Opponent::cei, RobotKind::bicycle});
  const RolloutBatch b = run_rollouts(p, params, training_env_params(), specs, o);
  for (std::size_t i = 0; i < b.results.size(); ++i) {
    const Trajectory& t = b.trajectories[i];
    const RolloutResult& r = b.results[i];
    CHECK(t.steps == r.steps);
    CHECK(t.steps > 0);
    CHECK(t.rewards.head(t.steps).sum() == doctest::Approx(r.ret).epsilon(1e-12));
    REQUIRE(r.record.rewards.has_value());
    CHECK(r.record.rewards->total() == doctest::Approx(r.ret).epsilon(1e-9));
    CHECK(r.record.end_state != EndState::running);
    // The sampled actions are noisy: not all inside [-1, 1] equal to the clipped previous-action entries.
    CHECK(t.observations(11, 1) == doctest::Approx(std::clamp(t.actions(0, 0), -1.0f, 1.0f)));
  }
  long steps = 0;
  for (const auto& r : b.results) steps += r.steps;
  CHECK(b.env_steps == steps);
}

TEST_CASE("mean actions reproduce the evaluation loop of a policy robot exactly") {
  const Policy p = small_policy();
  const auto params = std::make_shared<const Eigen::VectorXf>(init_params<float>(p, 6));
  RobotDriver d;
  d.name = "policy";
  d.make_policy = [&p, params]() -> RobotPolicy {
    auto ws = std::make_shared<PolicyWorkspace<float>>(p);
    auto action = std::make_shared<Eigen::VectorXf>(2);
    return [&p, params, ws, action](const float* obs) {
      mean_action<float>(p, *params, Eigen::Map<const Eigen::VectorXf>(obs, kObservationSize), *ws, *action);
      return BicycleInput{(*action)(0), (*action)(1)};
    };
  };
  const EnvParams env = evaluation_env_params();
  RolloutOptions o;
  o.actions = ActionMode::mean;
  const RolloutBatch b = run_rollouts(p, *params, env, specs_of(11, 0, 2, Opponent::cei), o);
  const std::vector<EpisodeRecord> ref =
      run_robot_episodes(env, d, Opponent::cei, 11, 0, 2, 1, "evaluation", nullptr);
  for (int e = 0; e < 2; ++e) {
    CHECK(b.at(0, e).record.rewards->total() == ref[e].rewards->total());  // same terms, bit for bit
    CHECK(b.at(0, e).ret == doctest::Approx(ref[e].rewards->total()).epsilon(1e-12));
    CHECK(b.at(0, e).record.end_state == ref[e].end_state);
    CHECK(b.at(0, e).record.duration_s == ref[e].duration_s);
    CHECK(b.at(0, e).record.cei[0]->max_norm_risk == ref[e].cei[0]->max_norm_risk);
  }
  CHECK(b.trajectories.empty());
}

TEST_CASE("sampled and mean actions differ, sampling is reproducible from (seed, index)") {
  const Policy p = small_policy();
  const Eigen::VectorXf params = init_params<float>(p, 8);
  RolloutOptions o;
  o.keep_trajectories = true;
  const auto specs = specs_of(2, 0, 1, Opponent::none);
  const RolloutBatch s1 = run_rollouts(p, params, training_env_params(), specs, o);
  const RolloutBatch s2 = run_rollouts(p, params, training_env_params(), specs, o);
  o.actions = ActionMode::mean;
  const RolloutBatch m = run_rollouts(p, params, training_env_params(), specs, o);
  CHECK(s1.trajectories[0].actions.col(0) == s2.trajectories[0].actions.col(0));
  CHECK(s1.trajectories[0].actions.col(0) != m.trajectories[0].actions.col(0));
  const RolloutBatch other =
      run_rollouts(p, params, training_env_params(), specs_of(3, 0, 1, Opponent::none), o);
  CHECK(other.results[0].ret != m.results[0].ret);  // another run seed, another world
}

TEST_CASE("rollouts refuse bad inputs before any episode") {
  const Policy p = small_policy();
  const Eigen::VectorXf params = init_params<float>(p, 1);
  const EnvParams env = training_env_params();
  RolloutOptions o;
  const Eigen::VectorXf short_params = params.head(10);
  CHECK_THROWS_WITH_AS(run_rollouts(p, short_params, env, specs_of(1, 0, 1, Opponent::none), o),
                       doctest::Contains("have 10 rows but the policy 13-[16,16]-2"), std::invalid_argument);
  auto sf = specs_of(1, 0, 1, Opponent::none);
  sf[0].robot = RobotKind::social_forces;
  CHECK_THROWS_WITH_AS(run_rollouts(p, params, env, sf, o),
                       doctest::Contains("spec 0 asks for a robot other"), std::invalid_argument);
  EnvParams bad = env;
  bad.reward.finish = std::nan("");
  CHECK_THROWS_WITH_AS(run_rollouts(p, params, bad, specs_of(1, 0, 1, Opponent::none), o),
                       doctest::Contains("RewardWeights::finish"), std::invalid_argument);
  PolicyOptions wide;
  wide.obs_size = 7;
  wide.hidden_sizes = {4};
  const Policy q(wide);
  CHECK_THROWS_WITH_AS(run_rollouts(q, init_params<float>(q, 1), env, specs_of(1, 0, 1, Opponent::none), o),
                       doctest::Contains("must map 13 observations to 2 actions"), std::invalid_argument);
}

TEST_CASE("no allocation per step: a long and a short episode allocate alike") {
  SALSA_SKIP_WITHOUT_ALLOCATION_COUNTING();
  const Policy p = small_policy();
  const Eigen::VectorXf params = init_params<float>(p, 1);
  EnvParams env = training_env_params();
  RolloutOptions o;
  o.threads = 1;
  o.actions = ActionMode::mean;
  const auto specs = specs_of(1, 0, 1, Opponent::none);
  const auto count = [&](double max_time_s) {
    env.world.max_time_s = max_time_s;
    const long before = malloc_calls();
    const RolloutBatch b = run_rollouts(p, params, env, specs, o);
    const long calls = malloc_calls() - before;
    return std::make_pair(calls, b.results[0].steps);
  };
  count(1.0);  // warm-up (OpenMP's thread pool)
  const auto [short_calls, short_steps] = count(1.0);
  const auto [long_calls, long_steps] = count(8.0);
  REQUIRE(long_steps > short_steps + 100);
  CHECK(long_calls == short_calls);
}
