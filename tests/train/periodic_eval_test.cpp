// The shared periodic evaluation: its episodes and environment, one
// evaluation against a direct rollout, the best-checkpoint criterion by hand,
// its state record and config.json object.
#include "salsa/train/periodic_eval.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

using namespace salsa;

namespace {

// Means with the two fields the criterion reads.
BatchMeans means(double success, double ret) {
  BatchMeans m;
  m.success_rate = success;
  m.mean_return = ret;
  return m;
}

// A parameter vector of `n` entries all equal to `v`.
PolicyVector filled(Eigen::Index n, float v) { return PolicyVector::Constant(n, v); }

}  // namespace

TEST_CASE("periodic_eval_specs: eval_size CEI episodes 0..n-1 of their own seed stream") {
  const std::vector<EpisodeSpec> specs = periodic_eval_specs(4, 9);
  REQUIRE(specs.size() == 4);
  CHECK(periodic_eval_seed(9) != 9);
  CHECK(periodic_eval_seed(9) != periodic_eval_seed(10));
  for (int k = 0; k < 4; ++k) {
    CHECK(specs[k].run_seed == periodic_eval_seed(9));
    CHECK(specs[k].index == k);
    CHECK(specs[k].opponent == Opponent::cei);
    CHECK(specs[k].robot == RobotKind::bicycle);
  }
  CHECK(periodic_eval_specs(0, 9).empty());
}

TEST_CASE("periodic_eval_env: the run's reward and world with MODEL 7's evaluation randomisation") {
  EnvParams training = training_env_params();
  training.reward.risk_averse = true;
  const EnvParams e = periodic_eval_env(training), protocol = evaluation_env_params();
  CHECK(e.reward.risk_averse);
  CHECK(e.threshold.min == protocol.threshold.min);
  CHECK(e.threshold.max == protocol.threshold.max);
  CHECK(e.offset_x_m.max == protocol.offset_x_m.max);
  CHECK(e.offset_y_m.min == protocol.offset_y_m.min);
  CHECK(e.end_when_robot_finishes == protocol.end_when_robot_finishes);
}

TEST_CASE("run_periodic_eval: the mean-action rollout of the specs on the evaluation env") {
  PolicyOptions o;
  o.hidden_sizes = {8};
  const Policy policy(o);
  const PolicyVector params = init_params<float>(policy, 3);
  const PeriodicEval e = run_periodic_eval(policy, params, training_env_params(), 3, 5, 1);
  RolloutOptions rollout;
  rollout.actions = ActionMode::mean;
  rollout.threads = 2;
  const RolloutBatch batch = run_rollouts(policy, params, periodic_eval_env(training_env_params()),
                                          periodic_eval_specs(3, 5), rollout);
  const BatchMeans direct = batch_means(batch);
  int reached = 0;  // MODEL 7: the CEI agent reached its threshold when max risk / theta >= 1
  for (const RolloutResult& r : batch.results) {
    REQUIRE(r.record.cei[0]);
    reached += r.record.cei[0]->max_norm_risk >= 1.0;
  }
  CHECK(e.means.mean_return == direct.mean_return);
  CHECK(e.means.success_rate == direct.success_rate);
  const std::vector<double> v = periodic_eval_values(&e);
  REQUIRE(v.size() == periodic_eval_columns().size());
  CHECK(v[0] == direct.mean_return);
  CHECK(v[1] == direct.success_rate);
  CHECK((v[2] == direct.mean_max_norm_risk || (std::isnan(v[2]) && std::isnan(direct.mean_max_norm_risk))));
  CHECK(v[3] == reached / 3.0);
  CHECK(e.threshold_reached_rate == v[3]);
  const std::vector<double> none = periodic_eval_values(nullptr);
  CHECK(none.size() == periodic_eval_columns().size());
  for (double x : none) CHECK(std::isnan(x));
  CHECK(periodic_eval_columns() == std::vector<std::string>{"eval_return", "eval_success_rate",
                                                            "eval_max_norm_risk",
                                                            "eval_threshold_reached_rate"});
}

TEST_CASE("BestCheckpoint: highest success, then highest return, the earliest on a tie") {
  BestCheckpoint b;
  CHECK(b.offer(1, means(0.5, -1.0), filled(3, 1)));        // the first evaluation is the best
  CHECK_FALSE(b.offer(2, means(0.5, -2.0), filled(3, 2)));  // same success, lower return
  CHECK_FALSE(b.offer(3, means(0.5, -1.0), filled(3, 3)));  // a tie: the earliest stays
  CHECK(b.offer(4, means(0.6, -5.0), filled(3, 4)));        // higher success wins over return
  CHECK_FALSE(b.offer(5, means(0.4, 10.0), filled(3, 5)));
  CHECK(b.offer(6, means(0.6, -4.0), filled(3, 6)));  // same success, higher return
  CHECK(b.step == 6);
  CHECK(b.success == 0.6);
  CHECK(b.ret == -4.0);
  CHECK(b.params == filled(3, 6));
}

TEST_CASE("BestCheckpoint, tie break latest: highest success, then the latest evaluation") {
  BestCheckpoint b;
  const BestTieBreak latest = BestTieBreak::latest;
  CHECK(b.offer(1, means(0.5, 3.0), filled(3, 1), latest));
  CHECK(b.offer(2, means(0.5, -2.0), filled(3, 2), latest));        // same success, lower return: later wins
  CHECK_FALSE(b.offer(3, means(0.4, 10.0), filled(3, 3), latest));  // lower success never wins
  CHECK(b.offer(4, means(0.6, -5.0), filled(3, 4), latest));
  CHECK_FALSE(b.offer(5, means(0.5, 9.0), filled(3, 5), latest));
  CHECK(b.offer(6, means(0.6, -6.0), filled(3, 6), latest));
  CHECK(b.step == 6);
  CHECK(b.success == 0.6);
  CHECK(b.ret == -6.0);
  CHECK(b.params == filled(3, 6));
}

TEST_CASE("BestTieBreak: names, and an unknown name is refused with the valid ones") {
  CHECK(parse_best_tie_break("return") == BestTieBreak::highest_return);
  CHECK(parse_best_tie_break("latest") == BestTieBreak::latest);
  CHECK(to_string(BestTieBreak::latest) == "latest");
  CHECK(to_string(BestTieBreak::highest_return) == "return");
  CHECK_THROWS_WITH_AS(parse_best_tie_break("last"),
                       doctest::Contains("--best-tie-break 'last': unknown; valid: return, latest"),
                       std::invalid_argument);
}

TEST_CASE("BestCheckpoint: write and read round trip, a record of another size is refused") {
  PolicyOptions o;
  o.hidden_sizes = {4};
  const Policy policy(o);
  BestCheckpoint none;
  std::stringstream empty(std::ios::in | std::ios::out | std::ios::binary);
  none.write(empty, policy);
  BestCheckpoint read_none;
  read_none.read(empty, "empty", policy.num_params());
  CHECK(read_none.step == 0);
  CHECK(read_none.params.size() == 0);
  BestCheckpoint b;
  b.offer(7, means(0.25, -3.5), init_params<float>(policy, 2));
  std::stringstream bytes(std::ios::in | std::ios::out | std::ios::binary);
  b.write(bytes, policy);
  const std::string saved = bytes.str();
  BestCheckpoint r;
  r.read(bytes, "best", policy.num_params());
  CHECK(r.step == 7);
  CHECK(r.success == 0.25);
  CHECK(r.ret == -3.5);
  CHECK(r.params == b.params);
  std::stringstream again(saved, std::ios::in | std::ios::binary);
  BestCheckpoint wrong;
  CHECK_THROWS_WITH_AS(wrong.read(again, "best.bin", policy.num_params() + 1),
                       doctest::Contains("'best.bin' is corrupt: the best checkpoint holds"),
                       std::runtime_error);
}

TEST_CASE("periodic_eval_json: the schedule under the trainer's noun, the episodes and their seed") {
  const nlohmann::json j = periodic_eval_json(5, "generations", 20, 3);
  CHECK(j["every_generations"] == 5);
  CHECK(j["episodes"] == 20);
  CHECK(j["seed"] == periodic_eval_seed(3));
  CHECK(j["best_checkpoint"] == "policy_best.bin");
  CHECK(j["criterion"] == kBestCheckpointCriterion);
  CHECK(periodic_eval_json(2, "updates", 4, 1).contains("every_updates"));
  CHECK(periodic_eval_json(2, "updates", 4, 1, BestTieBreak::latest)["criterion"] ==
        kBestCheckpointCriterionLatest);
}
