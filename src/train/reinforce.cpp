// REINFORCE, top to bottom (CleanRL style): 0. options, 1. preamble, 2. one
// batch of episodes, 3. returns-to-go and advantages, 4. gradient, 5. checks,
// clipping and the AdamW step, 6. the log row, 7. the loop, 8. the state file.
#include "salsa/train/reinforce.hpp"

#include <algorithm>
#include <chrono>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>

#include "salsa/core/binary_io.hpp"
#include "salsa/nn/checkpoint.hpp"
#include "salsa/rl/rollout.hpp"
#include "salsa/rl/seeding.hpp"
#include "salsa/core/validate.hpp"

namespace salsa {

// ---- 0. Options --------------------------------------------------------------

std::string_view to_string(VarianceReduction v) {
  return v == VarianceReduction::batch_normalisation ? "batch_normalisation" : "running_baseline";
}

VarianceReduction parse_variance_reduction(std::string_view name) {
  if (name == "batch_normalisation" || name == "normalise") return VarianceReduction::batch_normalisation;
  if (name == "running_baseline" || name == "baseline") return VarianceReduction::running_baseline;
  throw std::invalid_argument("unknown variance reduction '" + std::string(name) +
                              "'; valid: batch_normalisation (normalise), running_baseline (baseline)");
}

std::string_view to_string(ReinforceTermination t) {
  switch (t) {
    case ReinforceTermination::not_run: return "not_run";
    case ReinforceTermination::budget_reached: return "budget_reached";
    case ReinforceTermination::stop_requested: return "stop_requested";
    case ReinforceTermination::non_finite: return "non_finite";
  }
  return "unknown";
}

AdamWOptions reinforce_adamw_defaults() {
  AdamWOptions o;
  o.lr = 3e-4;  // MODEL 7 says 1e-3; 3e-4 chosen by measurement (docs/training.md): 1e-3 collapsed to 0 % success late in training
  o.maximize = true;
  return o;
}

bool ReinforceOptions::is_valid(std::string* error) const {
  if (!policy.is_valid(error) || !adamw.is_valid(error) || !curriculum.is_valid(error)) return false;
  if (policy.obs_size != kObservationSize || policy.action_size != 2)
    return detail::option_fails(error, "ReinforceOptions::policy", policy_shape(policy),
                                "a 13-observation, 2-action network (MODEL 6)");
  if (!adamw.maximize)
    return detail::option_fails(error, "ReinforceOptions::adamw.maximize", "false",
                                "true (REINFORCE ascends J)");
  SALSA_OPTION_GE(ReinforceOptions, episodes, 1);
  SALSA_OPTION_GE(ReinforceOptions, env_steps_budget, 0);
  SALSA_OPTION_GE(ReinforceOptions, batch_episodes, 1);
  SALSA_OPTION_GE(ReinforceOptions, gamma, 0.0);
  SALSA_OPTION_LE(ReinforceOptions, gamma, 1.0);
  SALSA_OPTION_GT(ReinforceOptions, normalisation_eps, 0.0);
  SALSA_OPTION_GE(ReinforceOptions, baseline_decay, 0.0);
  if (!(baseline_decay < 1.0))
    return detail::option_fails(error, "ReinforceOptions::baseline_decay", baseline_decay, "< 1");
  SALSA_OPTION_GE(ReinforceOptions, max_grad_norm, 0.0);
  SALSA_OPTION_GE(ReinforceOptions, entropy_coef, 0.0);
  return true;
}

std::string ReinforceSummary::brief_report() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "REINFORCE: %s after %ld updates (%ld episodes, %ld env steps this session; %ld "
                "episodes in all) in %.1f s on %d threads (rollouts %.1f s, updates %.2f s); last batch: mean "
                "return %.3f, success %.0f%%",
                std::string(to_string(termination)).c_str(), updates, episodes, env_steps,
                total_episodes, wall_s, threads_used, rollout_wall_s, update_wall_s, last_mean_return,
                100.0 * last_success_rate);
  std::string out = buf;
  if (termination == ReinforceTermination::non_finite) out += " (" + message + ")";
  return out;
}

std::uint64_t reinforce_init_seed(const ReinforceOptions& options, std::uint64_t seed) {
  return options.init_seed != 0 ? options.init_seed : mix_seed(seed ^ 0x5EEDF00DC0FFEEULL);
}

ReinforceState initial_reinforce_state(const ReinforceOptions& options, std::uint64_t seed) {
  const Policy policy(options.policy);
  ReinforceState s;
  s.params = init_params<float>(policy, reinforce_init_seed(options, seed));
  s.optimiser = AdamW<float>(options.adamw, policy.num_params()).state();
  return s;
}

Eigen::VectorXd returns_to_go(const Eigen::Ref<const Eigen::VectorXd>& rewards, double gamma) {
  Eigen::VectorXd g(rewards.size());
  double next = 0.0;
  for (Eigen::Index t = rewards.size(); t-- > 0;) next = g(t) = rewards(t) + gamma * next;
  return g;
}

namespace {

// Buffers of the update, reused from batch to batch (they only grow).
struct UpdateBuffers {
  explicit UpdateBuffers(const Policy& policy) : ws(policy), grad(policy.num_params()), chunk_grad(policy.num_params()) {}
  PolicyWorkspace<float> ws;
  Eigen::MatrixXf obs, actions;   // (13 x steps), (2 x steps) of the whole batch
  Eigen::VectorXd returns;        // (steps) G_t, then A_t
  Eigen::VectorXf weights;        // (steps) A_t / B
  Eigen::VectorXf grad, chunk_grad;  // (num_params)
  Eigen::Index steps = 0;         // [-] filled columns
};

// What one update computed before it is accepted.
struct UpdateResult {
  std::string failure;   // "" when every value is finite; else what is not
  double objective = 0.0, grad_norm = 0.0, mean_std = 0.0;
};

constexpr Eigen::Index kGradientChunk = 2048;  // [-] columns per policy_gradient call (bounds the workspace)

// Restores Eigen's thread count on scope exit (the update runs on one thread,
// so its result never depends on how Eigen splits a product; docs/nn.md).
struct EigenThreadsGuard {
  EigenThreadsGuard() : saved(Eigen::nbThreads()) { Eigen::setNbThreads(1); }
  ~EigenThreadsGuard() { Eigen::setNbThreads(saved); }
  int saved;
};

// "update 7: " for messages.
std::string update_label(long update) { return "update " + std::to_string(update) + ": "; }

// Index of the first non-finite entry, or -1.
template <typename V>
Eigen::Index first_non_finite(const V& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v(i))) return i;
  return -1;
}

// ---- 1. Preamble -------------------------------------------------------------

// Throws std::invalid_argument before any work for bad options, env or state.
void check_preamble(const ReinforceOptions& options, const EnvParams& env, const Policy& policy,
                    const ReinforceState& state) {
  std::string error;
  if (!options.is_valid(&error)) throw std::invalid_argument("invalid ReinforceOptions: " + error);
  if (!env.is_valid(&error)) throw std::invalid_argument("invalid EnvParams: " + error);
  const Eigen::Index n = policy.num_params();
  if (state.params.size() != n || state.optimiser.m.size() != n || state.optimiser.v.size() != n)
    throw std::invalid_argument("train_reinforce: the state holds " + std::to_string(state.params.size()) +
                                " parameters but the network " + policy.shape() + " has " +
                                std::to_string(n));
  const Eigen::Index bad = first_non_finite(state.params);
  if (bad >= 0)
    throw std::invalid_argument("train_reinforce: parameter " + std::to_string(bad) +
                                " of the starting state is not finite");
  if (state.episodes < 0 || state.updates < 0)
    throw std::invalid_argument("train_reinforce: negative counters in the state");
}

// ---- 2. One batch of sampled episodes ------------------------------------------

// Episodes first .. first + count - 1 of the run, each with its curriculum stage.
std::vector<EpisodeSpec> batch_specs(const ReinforceOptions& options, std::uint64_t seed, long first,
                                     int count) {
  std::vector<EpisodeSpec> specs(count);
  for (int k = 0; k < count; ++k) {
    specs[k].run_seed = seed;
    specs[k].index = static_cast<int>(first + k);
    specs[k].opponent = curriculum_opponent(options.curriculum, first + k);
    specs[k].robot = RobotKind::bicycle;
  }
  return specs;
}

// ---- 3. Returns-to-go and advantages -------------------------------------------

// Copies the trajectories into one batch (obs, actions, G_t); returns "" or the
// first episode whose return is not finite.
std::string gather_batch(const RolloutBatch& batch, double gamma, UpdateBuffers& b) {
  Eigen::Index total = 0;
  for (const Trajectory& t : batch.trajectories) total += t.steps;
  if (b.obs.cols() < total) {
    b.obs.resize(kObservationSize, total);
    b.actions.resize(2, total);
    b.returns.resize(total);
    b.weights.resize(total);
  }
  b.steps = total;
  Eigen::Index col = 0;
  for (std::size_t e = 0; e < batch.trajectories.size(); ++e) {
    const Trajectory& t = batch.trajectories[e];
    if (!std::isfinite(batch.results[e].ret))
      return "the return of episode " + std::to_string(batch.results[e].episode) + " is " +
             std::to_string(batch.results[e].ret);
    b.obs.middleCols(col, t.steps) = t.observations.leftCols(t.steps);
    b.actions.middleCols(col, t.steps) = t.actions.leftCols(t.steps);
    b.returns.segment(col, t.steps) = returns_to_go(t.rewards.head(t.steps), gamma);
    col += t.steps;
  }
  return "";
}

// Turns G_t into the weights A_t / B of log pi (the variance-reduction choice).
void compute_weights(const ReinforceOptions& options, int episodes, double& baseline, UpdateBuffers& b) {
  auto g = b.returns.head(b.steps);
  const double mean = b.steps > 0 ? g.mean() : 0.0;
  if (options.variance_reduction == VarianceReduction::batch_normalisation) {
    const double var = b.steps > 0 ? (g.array() - mean).square().mean() : 0.0;
    g = (g.array() - mean) / (std::sqrt(var) + options.normalisation_eps);
  } else {
    if (!std::isfinite(baseline)) baseline = mean;  // first batch: centre on its own mean
    g.array() -= baseline;
    baseline = options.baseline_decay * baseline + (1.0 - options.baseline_decay) * mean;
  }
  b.weights.head(b.steps) = (g / episodes).cast<float>();
}

// ---- 4. The gradient of J --------------------------------------------------------

// grad of J = sum_i w_i log pi(a_i | o_i) + (entropy_coef / B) sum_i H_i over the
// batch, in chunks of kGradientChunk columns (summed in order: deterministic).
UpdateResult compute_gradient(const Policy& policy, const ReinforceOptions& options,
                              const PolicyVector& params, int episodes, UpdateBuffers& b) {
  EigenThreadsGuard one_thread;
  UpdateResult r;
  b.grad.setZero();
  const float entropy = static_cast<float>(options.entropy_coef / episodes);
  double std_sum = 0.0;
  for (Eigen::Index c0 = 0; c0 < b.steps; c0 += kGradientChunk) {
    const Eigen::Index n = std::min(kGradientChunk, b.steps - c0);
    r.objective += policy_gradient<float>(policy, params, b.obs.middleCols(c0, n),
                                          b.actions.middleCols(c0, n), b.weights.segment(c0, n),
                                          entropy, b.ws, b.chunk_grad);
    std_sum += b.ws.stddev.leftCols(n).cast<double>().sum();
    b.grad += b.chunk_grad;
  }
  r.mean_std = b.steps > 0 ? std_sum / (static_cast<double>(b.steps) * policy.action_size()) : 0.0;
  r.grad_norm = b.grad.cast<double>().norm();
  return r;
}

// ---- 5. Checks, clipping, the AdamW step -----------------------------------------

// Checks J and the gradient, clips, steps a copy of the optimiser and the
// parameters, and checks them; fills r.failure instead of committing on a NaN/inf.
void step_parameters(const ReinforceOptions& options, UpdateResult& r, UpdateBuffers& b,
                     PolicyVector& params, AdamW<float>& optimiser) {
  if (!std::isfinite(r.objective)) {
    r.failure = "the objective J is " + std::to_string(r.objective);
    return;
  }
  const Eigen::Index bad_grad = first_non_finite(b.grad);
  if (bad_grad >= 0) {
    r.failure = "gradient entry " + std::to_string(bad_grad) + " is " + std::to_string(b.grad(bad_grad));
    return;
  }
  if (options.max_grad_norm > 0.0 && r.grad_norm > options.max_grad_norm)
    b.grad *= static_cast<float>(options.max_grad_norm / r.grad_norm);
  AdamW<float> next = optimiser;
  PolicyVector p = params;
  next.step(p, b.grad);
  const Eigen::Index bad_param = first_non_finite(p);
  if (bad_param >= 0) {
    r.failure = "parameter " + std::to_string(bad_param) + " became " + std::to_string(p(bad_param)) +
                " after the AdamW step";
    return;
  }
  params = std::move(p);
  optimiser = std::move(next);
}

// 3.-5. for one batch: returns-to-go, weights, gradient, the checked step
// (params and optimiser change only when every value is finite).
UpdateResult update_from_batch(const Policy& policy, const ReinforceOptions& options,
                               const RolloutBatch& batch, double& baseline, UpdateBuffers& b,
                               PolicyVector& params, AdamW<float>& optimiser) {
  UpdateResult r;
  r.failure = gather_batch(batch, options.gamma, b);
  if (!r.failure.empty()) return r;
  const int episodes = static_cast<int>(batch.results.size());
  compute_weights(options, episodes, baseline, b);
  r = compute_gradient(policy, options, params, episodes, b);
  step_parameters(options, r, b, params, optimiser);
  return r;
}

// ---- 6. The log row -------------------------------------------------------------

// The batch's row of curve.csv (counters and wall time filled by the caller).
ReinforceLogRow batch_row(const RolloutBatch& batch, const UpdateResult& r) {
  ReinforceLogRow row;
  assign_batch_means(row, batch_means(batch));
  row.grad_norm = r.grad_norm;
  row.objective = r.objective;
  row.mean_std = r.mean_std;
  return row;
}

// Records a good update in the state and the summary.
void commit_update(ReinforceState& state, ReinforceSummary& summary, const RolloutBatch& batch,
                   ReinforceLogRow row, double session_wall_s, double wall_at_start) {
  state.updates += 1;
  state.episodes += static_cast<long>(batch.results.size());
  state.env_steps += batch.env_steps;
  state.wall_s = wall_at_start + session_wall_s;
  row.update = state.updates;
  row.episodes = state.episodes;
  row.env_steps = state.env_steps;
  row.wall_s = state.wall_s;
  summary.updates += 1;
  summary.episodes += static_cast<long>(batch.results.size());
  summary.env_steps += batch.env_steps;
  summary.last_mean_return = row.mean_return;
  summary.last_success_rate = row.success_rate;
  state.log.push_back(row);
}

}  // namespace

// ---- 7. The loop ----------------------------------------------------------------

ReinforceSummary train_reinforce(const ReinforceOptions& options, const EnvParams& env,
                                 std::uint64_t seed, int threads, ReinforceState& state,
                                 const ReinforceHooks& hooks) {
  const auto t0 = std::chrono::steady_clock::now();
  const Policy policy(options.policy);
  check_preamble(options, env, policy, state);
  ReinforceSummary summary;
  summary.threads_given = threads;
  summary.threads_used = resolve_threads(threads);
  AdamW<float> optimiser(options.adamw, state.optimiser);
  UpdateBuffers buffers(policy);
  const double wall_at_start = state.wall_s;
  const auto session_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  RolloutOptions rollout;
  rollout.actions = ActionMode::sample;
  rollout.keep_trajectories = true;
  rollout.threads = threads;
  summary.termination = ReinforceTermination::budget_reached;
  summary.message = "trained for the budget of " + std::to_string(options.episodes) + " episodes";
  while (state.episodes < options.episodes) {
    if (options.env_steps_budget > 0 && state.env_steps >= options.env_steps_budget) {
      summary.message = "trained for the budget of " + std::to_string(options.env_steps_budget) + " env steps (" +
                        std::to_string(state.env_steps) + " done)";
      break;
    }
    if (hooks.stop_requested && hooks.stop_requested()) {
      summary.termination = ReinforceTermination::stop_requested;
      summary.message = "stopped on request after update " + std::to_string(state.updates);
      break;
    }
    // 2. Roll out the batch with the current parameters.
    const int count = static_cast<int>(std::min<long>(options.batch_episodes, options.episodes - state.episodes));
    const long first = state.episodes;
    const RolloutBatch batch = run_rollouts(
        policy, state.params, env, batch_specs(options, seed, first, count), rollout,
        hooks.on_episode ? std::function<void(int)>([&](int done) { hooks.on_episode(first + done); })
                         : std::function<void(int)>());
    summary.threads_used = batch.run.threads_used;
    summary.rollout_wall_s += batch.run.wall_s;
    // 3.-5. Returns, weights, gradient, checked step.
    const auto u0 = std::chrono::steady_clock::now();
    double baseline = state.baseline;
    const UpdateResult r = update_from_batch(policy, options, batch, baseline, buffers, state.params, optimiser);
    summary.update_wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - u0).count();
    if (!r.failure.empty()) {
      summary.termination = ReinforceTermination::non_finite;
      summary.message = update_label(state.updates + 1) + r.failure +
                        "; training stopped, the state keeps update " + std::to_string(state.updates);
      break;
    }
    // 6. Log and hand the state to the caller (checkpoints, progress).
    state.baseline = baseline;
    state.optimiser = optimiser.state();
    commit_update(state, summary, batch, batch_row(batch, r), session_s(), wall_at_start);
    if (hooks.on_update) hooks.on_update(state);
  }
  summary.total_episodes = state.episodes;
  summary.wall_s = session_s();
  return summary;
}

// ---- 8. The state file ------------------------------------------------------------

namespace {

constexpr char kStateMagic[8] = {'S', 'A', 'L', 'S', 'A', 'R', 'F', 'S'};
constexpr std::uint64_t kMaxLogRows = 1ull << 32;

// The doubles of a log row, in file order.
std::vector<double*> row_doubles(ReinforceLogRow& r) {
  RewardTotals& t = r.mean_rewards;
  return {&r.wall_s, &r.mean_return, &r.success_rate, &t.progress, &t.speed, &t.heading, &t.input,
          &t.input_change, &t.collision, &t.out_of_bounds, &t.finish, &t.timeout, &t.perceived_risk,
          &r.mean_steps, &r.mean_max_norm_risk, &r.mean_cei_risk, &r.grad_norm, &r.objective,
          &r.mean_std};
}

// Writes the counters and the log (BinaryWriter, hashed).
void write_header(BinaryWriter& w, std::uint64_t seed, const ReinforceState& s) {
  w.write_bytes(kStateMagic, sizeof kStateMagic);
  w.write_u32(kReinforceStateVersion);
  w.write_u64(seed);
  w.write_u64(static_cast<std::uint64_t>(s.updates));
  w.write_u64(static_cast<std::uint64_t>(s.episodes));
  w.write_u64(static_cast<std::uint64_t>(s.env_steps));
  w.write_f64(s.baseline);
  w.write_f64(s.wall_s);
  w.write_u64(s.log.size());
  for (ReinforceLogRow row : s.log) {
    w.write_u64(static_cast<std::uint64_t>(row.update));
    w.write_u64(static_cast<std::uint64_t>(row.episodes));
    w.write_u64(static_cast<std::uint64_t>(row.env_steps));
    w.write_u32(static_cast<std::uint32_t>(row.stage_first));
    w.write_u32(static_cast<std::uint32_t>(row.stage_last));
    for (double* v : row_doubles(row)) w.write_f64(*v);
  }
  w.write_checksum();
}

// Reads one opponent code of the log.
Opponent read_opponent(BinaryReader& r) {
  const std::uint32_t v = r.read_u32("log");
  if (v > static_cast<std::uint32_t>(Opponent::cei)) r.fail_corrupt("unknown stage code " + std::to_string(v));
  return static_cast<Opponent>(v);
}

// Reads what write_header wrote; checks magic, version and seed.
void read_header(BinaryReader& r, std::uint64_t seed, ReinforceState& s) {
  char magic[8];
  r.read_bytes(magic, sizeof magic, "header");
  if (!std::equal(magic, magic + 8, kStateMagic))
    throw std::runtime_error("'" + r.source() + "' is not a REINFORCE training state (wrong magic)");
  const std::uint32_t version = r.read_u32("header");
  if (version != kReinforceStateVersion)
    throw std::runtime_error("'" + r.source() + "' has training-state version " + std::to_string(version) +
                             "; this build reads version " + std::to_string(kReinforceStateVersion));
  const std::uint64_t saved_seed = r.read_u64("header");
  if (saved_seed != seed)
    throw std::runtime_error("'" + r.source() + "' belongs to a run with seed " + std::to_string(saved_seed) +
                             ", not " + std::to_string(seed) + "; resume with --seed " + std::to_string(saved_seed));
  s.updates = static_cast<long>(r.read_u64("header"));
  s.episodes = static_cast<long>(r.read_u64("header"));
  s.env_steps = static_cast<long>(r.read_u64("header"));
  s.baseline = r.read_f64("header");
  s.wall_s = r.read_f64("header");
  const std::uint64_t rows = r.read_u64("header");
  if (rows > kMaxLogRows || rows != static_cast<std::uint64_t>(s.updates))
    r.fail_corrupt("the log has " + std::to_string(rows) + " rows for " + std::to_string(s.updates) + " updates");
  s.log.resize(rows);
  for (ReinforceLogRow& row : s.log) {
    row.update = static_cast<long>(r.read_u64("log"));
    row.episodes = static_cast<long>(r.read_u64("log"));
    row.env_steps = static_cast<long>(r.read_u64("log"));
    row.stage_first = read_opponent(r);
    row.stage_last = read_opponent(r);
    for (double* v : row_doubles(row)) *v = r.read_f64("log");
  }
  r.verify_checksum();
}

// "" when the saved optimiser options equal `expected`; else the first difference.
std::string adamw_mismatch(const AdamWOptions& saved, const AdamWOptions& expected) {
  const std::pair<const char*, std::pair<double, double>> fields[] = {
      {"lr", {saved.lr, expected.lr}},           {"beta1", {saved.beta1, expected.beta1}},
      {"beta2", {saved.beta2, expected.beta2}},  {"eps", {saved.eps, expected.eps}},
      {"weight_decay", {saved.weight_decay, expected.weight_decay}},
      {"maximize", {saved.maximize ? 1.0 : 0.0, expected.maximize ? 1.0 : 0.0}}};
  for (const auto& [name, v] : fields) {
    if (v.first == v.second) continue;
    // Shortest text that reads back to the same double (3e-4 prints as 0.0003).
    auto shortest = [](double x) {
      char buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, x);
      return std::string(buf, r.ptr);
    };
    std::ostringstream m;
    m << "AdamW " << name << " is " << shortest(v.first) << " in the file but " << shortest(v.second)
      << " in the options";
    return m.str();
  }
  return "";
}

}  // namespace

void save_reinforce_state(const std::string& path, const ReinforceOptions& options,
                          std::uint64_t seed, const ReinforceState& state) {
  const Policy policy(options.policy);
  const AdamW<float> optimiser(options.adamw, state.optimiser);
  write_file_atomically(path, [&](std::ostream& out) {
    BinaryWriter w(out);
    write_header(w, seed, state);
    write_policy(out, policy, state.params);
    write_adamw(out, optimiser);
  });
}

ReinforceState load_reinforce_state(const std::string& path, const ReinforceOptions& options,
                                    std::uint64_t seed) {
  std::ifstream in = open_for_reading(path);
  BinaryReader r(in, path);
  ReinforceState s;
  read_header(r, seed, s);
  PolicyCheckpoint<float> ckpt = read_policy<float>(in, path);
  const std::string shape = architecture_mismatch(ckpt.options, options.policy);
  if (!shape.empty()) throw std::runtime_error("'" + path + "': " + shape);
  s.params = std::move(ckpt.params);
  const AdamW<float> optimiser = read_adamw<float>(in, path);
  const std::string opt = adamw_mismatch(optimiser.options(), options.adamw);
  if (!opt.empty()) throw std::runtime_error("'" + path + "': " + opt);
  s.optimiser = optimiser.state();
  BinaryReader tail(in, path);
  tail.expect_end();
  if (s.optimiser.m.size() != s.params.size())
    throw std::runtime_error("'" + path + "' is corrupt: the optimiser holds " +
                             std::to_string(s.optimiser.m.size()) + " moments for " +
                             std::to_string(s.params.size()) + " parameters");
  return s;
}

}  // namespace salsa
