// The periodic evaluation: 1. its episodes and environment, 2. one
// evaluation, 3. the best checkpoint, 4. config.json.
#include "salsa/train/periodic_eval.hpp"

#include <stdexcept>

#include "salsa/core/binary_io.hpp"
#include "salsa/nn/checkpoint.hpp"
#include "salsa/rl/seeding.hpp"

namespace salsa {

// ---- 1. Episodes and environment ------------------------------------------------

std::uint64_t periodic_eval_seed(std::uint64_t seed) { return mix_seed(seed ^ 0xE7A1C0FFEE5EEDULL); }

std::vector<EpisodeSpec> periodic_eval_specs(int eval_size, std::uint64_t seed) {
  std::vector<EpisodeSpec> specs(static_cast<std::size_t>(std::max(eval_size, 0)));
  for (int k = 0; k < eval_size; ++k)
    specs[k] = {periodic_eval_seed(seed), k, Opponent::cei, RobotKind::bicycle};
  return specs;
}

EnvParams periodic_eval_env(const EnvParams& training) {
  const EnvParams protocol = evaluation_env_params();
  EnvParams e = training;
  e.threshold = protocol.threshold;
  e.offset_x_m = protocol.offset_x_m;
  e.offset_y_m = protocol.offset_y_m;
  e.end_when_robot_finishes = protocol.end_when_robot_finishes;
  return e;
}

// ---- 2. One evaluation ---------------------------------------------------------------

PeriodicEval run_periodic_eval(const Policy& policy, const PolicyVector& params, const EnvParams& training,
                               int eval_size, std::uint64_t seed, int threads) {
  RolloutOptions rollout;
  rollout.actions = ActionMode::mean;
  rollout.threads = threads;
  const RolloutBatch batch = run_rollouts(policy, params, periodic_eval_env(training),
                                          periodic_eval_specs(eval_size, seed), rollout);
  PeriodicEval e{batch_means(batch), kNotApplicable, batch.run.wall_s};
  int cei = 0, reached = 0;
  for (const RolloutResult& r : batch.results)
    if (r.record.cei[0]) {
      ++cei;
      reached += reached_threshold(r.record.cei[0]->max_norm_risk);
    }
  if (cei > 0) e.threshold_reached_rate = static_cast<double>(reached) / cei;
  return e;
}

std::vector<double> periodic_eval_values(const PeriodicEval* eval) {
  if (eval == nullptr) return std::vector<double>(periodic_eval_columns().size(), kNotApplicable);
  const BatchMeans& m = eval->means;
  return {m.mean_return, m.success_rate, m.mean_max_norm_risk, eval->threshold_reached_rate};
}

// ---- 3. The best checkpoint -------------------------------------------------------------

std::string_view to_string(BestTieBreak t) { return t == BestTieBreak::latest ? "latest" : "return"; }

BestTieBreak parse_best_tie_break(std::string_view name) {
  if (name == "return") return BestTieBreak::highest_return;
  if (name == "latest") return BestTieBreak::latest;
  throw std::invalid_argument("--best-tie-break '" + std::string(name) + "': unknown; valid: return, latest");
}

const char* best_checkpoint_criterion(BestTieBreak t) {
  return t == BestTieBreak::latest ? kBestCheckpointCriterionLatest : kBestCheckpointCriterion;
}

bool BestCheckpoint::offer(long at, const BatchMeans& m, const PolicyVector& p, BestTieBreak tie_break) {
  const bool tie = m.success_rate == success;
  const bool better = step == 0 || m.success_rate > success ||
                      (tie && (tie_break == BestTieBreak::latest || m.mean_return > ret));
  if (!better) return false;
  step = at;
  success = m.success_rate;
  ret = m.mean_return;
  params = p;
  return true;
}

void BestCheckpoint::write(std::ostream& out, const Policy& policy) const {
  BinaryWriter w(out);
  w.write_u64(static_cast<std::uint64_t>(step));
  w.write_f64(success);
  w.write_f64(ret);
  if (step > 0) write_policy(out, policy, params);
}

void BestCheckpoint::read(std::istream& in, const std::string& source, Eigen::Index num_params) {
  BinaryReader r(in, source);
  const long s = static_cast<long>(r.read_u64("best checkpoint"));
  const double su = r.read_f64("best checkpoint");
  const double re = r.read_f64("best checkpoint");
  PolicyVector p;
  if (s > 0) p = read_policy<float>(in, source).params;
  if (p.size() != (s > 0 ? num_params : 0))
    throw std::runtime_error("'" + source + "' is corrupt: the best checkpoint holds " +
                             std::to_string(p.size()) + " parameters");
  step = s;
  success = su;
  ret = re;
  params = std::move(p);
}

// ---- 4. config.json ---------------------------------------------------------------------

nlohmann::json periodic_eval_json(int every, const std::string& steps_noun, int eval_size, std::uint64_t seed,
                                  BestTieBreak tie_break) {
  return {{"every_" + steps_noun, every},
          {"episodes", eval_size},
          {"seed", periodic_eval_seed(seed)},
          {"actions", "mean"},
          {"opponent", "cei"},
          {"randomisation", "MODEL 7 evaluation (theta ~ U[0.6, 0.7], offsets ~ U[-0.1, 0.1] m)"},
          {"best_checkpoint", "policy_best.bin"},
          {"criterion", best_checkpoint_criterion(tie_break)}};
}

}  // namespace salsa
