#include "salsa/rl/rollout.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>

#include <omp.h>

#include "salsa/rl/distributed.hpp"
#include "salsa/rl/episode_loop.hpp"
#include "salsa/rl/record_codec.hpp"
#include "salsa/core/normal.hpp"
#include "salsa/rl/seeding.hpp"

namespace salsa {

namespace {

// Per-thread buffers: the network workspace and the per-step vectors.
struct ThreadScratch {
  explicit ThreadScratch(const Policy& policy) : ws(policy), obs(kObservationSize), noise(2), action(2) {}
  PolicyWorkspace<float> ws;
  Eigen::VectorXf obs, noise, action;
};

// Throws std::invalid_argument when the inputs cannot run (before any episode).
void check_rollout_inputs(const Policy& policy, const Eigen::Ref<const Eigen::MatrixXf>& params,
                          const EnvParams& env, const std::vector<EpisodeSpec>& specs) {
  if (policy.obs_size() != kObservationSize || policy.action_size() != 2)
    throw std::invalid_argument("run_rollouts: the policy " + policy.shape() + " must map " +
                                std::to_string(kObservationSize) + " observations to 2 actions");
  if (params.rows() != policy.num_params())
    throw std::invalid_argument("run_rollouts: parameter vectors have " + std::to_string(params.rows()) +
                                " rows but the policy " + policy.shape() + " has " +
                                std::to_string(policy.num_params()) +
                                " parameters (one candidate per column)");
  for (std::size_t e = 0; e < specs.size(); ++e)
    if (specs[e].robot != RobotKind::bicycle)
      throw std::invalid_argument("run_rollouts: spec " + std::to_string(e) +
                                  " asks for a robot other than the bicycle; policies drive the bicycle");
  std::string error;
  if (!env.is_valid(&error)) throw std::invalid_argument("run_rollouts: invalid EnvParams: " + error);
}

// The action of one step: a Gaussian sample or the mean, written to scratch.action.
void choose_action(const Policy& policy, const Eigen::Map<const Eigen::VectorXf>& params, const float* obs,
                   ActionMode mode, std::mt19937_64& rng, ThreadScratch& t) {
  const Eigen::Map<const Eigen::VectorXf> o(obs, kObservationSize);
  if (mode == ActionMode::mean) {
    mean_action<float>(policy, params, o, t.ws, t.action);
    return;
  }
  draw_standard_normals(t.noise.data(), t.noise.size(), rng);
  sample_action<float>(policy, params, o, t.noise, t.ws, t.action);
}

// Runs one episode of one candidate on the episode loop; fills `result` and,
// when given, `traj`.
void run_one(const Policy& policy, const Eigen::Map<const Eigen::VectorXf>& params, const EnvParams& env,
             const EpisodeSpec& spec, ActionMode mode, ThreadScratch& t, RolloutResult& result,
             Trajectory* traj) {
  EnvState s = reset_env(env, spec);
  std::mt19937_64 rng = make_rng(s.seed, RngStream::policy);
  const int max_steps = env.world.max_steps();
  if (traj != nullptr) {
    traj->observations.resize(kObservationSize, max_steps);
    traj->actions.resize(2, max_steps);
    traj->rewards.resize(max_steps);
  }
  EpisodeHooks hooks;
  hooks.act = [&](int k, const float* obs) {
    choose_action(policy, params, obs, mode, rng, t);
    if (traj != nullptr) {
      traj->observations.col(k) = Eigen::Map<const Eigen::VectorXf>(obs, kObservationSize);
      traj->actions.col(k) = t.action;
    }
    return BicycleInput{t.action(0), t.action(1)};
  };
  if (traj != nullptr) hooks.after_step = [traj](int k, const EnvStep& r) { traj->rewards(k) = r.reward; };
  const EpisodeTotals totals = run_episode(env, s, hooks);
  if (traj != nullptr) traj->steps = s.step;
  result.ret = totals.ret;
  result.steps = s.step;
  result.opponent = spec.opponent;
  result.episode = spec.index;
  result.mean_cei_risk = totals.mean_cei_risk;
  result.record = episode_record(env, s, "policy", std::string(to_string(spec.opponent)));
  const EndState end = result.record.end_state;
  result.success = std::isfinite(result.record.robot_finish_s) && end != EndState::collision &&
                   end != EndState::out_of_bounds;
}

}  // namespace

std::string_view to_string(ActionMode m) { return m == ActionMode::sample ? "sample" : "mean"; }

double RolloutBatch::mean_return(int c) const {
  if (episodes_per_candidate == 0) return kNotApplicable;
  double sum = 0.0;
  for (int e = 0; e < episodes_per_candidate; ++e) sum += at(c, e).ret;
  return sum / episodes_per_candidate;
}

BatchMeans batch_means(const RolloutBatch& batch) {
  BatchMeans m;
  if (batch.results.empty()) return m;
  const double n = static_cast<double>(batch.results.size());
  double max_risk = 0.0, risk = 0.0;
  int cei = 0;
  RewardTotals& t = m.mean_rewards;
  for (const RolloutResult& e : batch.results) {
    m.mean_return += e.ret;
    m.success_rate += e.success ? 1.0 : 0.0;
    m.mean_steps += e.steps;
    if (e.record.rewards) t += *e.record.rewards;
    if (e.record.cei[0]) {
      max_risk += e.record.cei[0]->max_norm_risk;
      risk += std::isfinite(e.mean_cei_risk) ? e.mean_cei_risk : 0.0;
      ++cei;
    }
  }
  m.mean_return /= n;
  m.success_rate /= n;
  m.mean_steps /= n;
  t /= n;
  m.mean_max_norm_risk = cei > 0 ? max_risk / cei : kNotApplicable;
  m.mean_cei_risk = cei > 0 ? risk / cei : kNotApplicable;
  m.stage_first = batch.results.front().opponent;
  m.stage_last = batch.results.back().opponent;
  return m;
}

RolloutBatch run_rollouts(const Policy& policy, const Eigen::Ref<const Eigen::MatrixXf>& params,
                          const EnvParams& env, const std::vector<EpisodeSpec>& specs,
                          const RolloutOptions& options, const std::function<void(int)>& progress) {
  check_rollout_inputs(policy, params, env, specs);
  RolloutBatch batch;
  batch.candidates = static_cast<int>(params.cols());
  batch.episodes_per_candidate = static_cast<int>(specs.size());
  const int count = batch.candidates * batch.episodes_per_candidate;
  batch.results.resize(count);
  if (options.keep_trajectories) batch.trajectories.resize(count);
  std::vector<std::unique_ptr<ThreadScratch>> scratch(resolve_threads(options.threads));
  for (auto& t : scratch) t = std::make_unique<ThreadScratch>(policy);
  const Eigen::Index n = policy.num_params();
  batch.run = distributed_for(
      count, options.threads,
      [&](int i) {
        const int c = i / batch.episodes_per_candidate, e = i % batch.episodes_per_candidate;
        const int tid = omp_get_thread_num();
        if (tid < 0 || tid >= static_cast<int>(scratch.size()))
          throw std::logic_error("run_rollouts: thread " + std::to_string(tid) + " has no workspace");
        const Eigen::Map<const Eigen::VectorXf> p(params.col(c).data(), n);
        RolloutResult& r = batch.results[i];
        r.candidate = c;
        run_one(policy, p, env, specs[e], options.actions, *scratch[tid], r,
                options.keep_trajectories ? &batch.trajectories[i] : nullptr);
      },
      [&](int i, mpi::ByteWriter& w) {
        put_rollout_result(w, batch.results[i]);
        if (options.keep_trajectories) put_trajectory(w, batch.trajectories[i]);
      },
      [&](int i, mpi::ByteReader& r) {
        batch.results[i] = get_rollout_result(r);
        if (options.keep_trajectories) batch.trajectories[i] = get_trajectory(r);
      },
      progress);
  for (const RolloutResult& r : batch.results) batch.env_steps += r.steps;
  return batch;
}

}  // namespace salsa
