// REINFORCE, top to bottom (CleanRL style): 0. options, 2. one batch of
// episodes, 3. returns-to-go and advantages, 4. gradient, 5. checks, clipping
// and the AdamW step, 6. the trainer, 7. one step (batch, then update), 8. its
// part of the state file, 9. the registry entry. The loop, the log and
// train_state.bin are the shared ones (trainer.cpp).
#include "salsa/train/reinforce.hpp"
#include "salsa/core/clock.hpp"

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
#include "salsa/rl/distributed.hpp"
#include "salsa/rl/parallel.hpp"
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

std::string_view to_string(LrSchedule s) { return s == LrSchedule::constant ? "constant" : "linear"; }

LrSchedule parse_lr_schedule(std::string_view name) {
  if (name == "constant") return LrSchedule::constant;
  if (name == "linear") return LrSchedule::linear;
  throw std::invalid_argument("--lr-schedule '" + std::string(name) + "': unknown; valid: constant, linear");
}

AdamWOptions reinforce_adamw_defaults() {
  AdamWOptions o;
  o.lr = 1e-4;  // MODEL 7 says 1e-3; 1e-4 chosen by measurement over seeds (docs/training.md): at 1e-3
                // and 3e-4 training collapsed late in some seeds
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
  SALSA_OPTION_GE(ReinforceOptions, wall_s_budget, 0.0);
  SALSA_OPTION_GE(ReinforceOptions, batch_episodes, 1);
  SALSA_OPTION_GE(ReinforceOptions, gamma, 0.0);
  SALSA_OPTION_LE(ReinforceOptions, gamma, 1.0);
  SALSA_OPTION_GT(ReinforceOptions, normalisation_eps, 0.0);
  SALSA_OPTION_GE(ReinforceOptions, baseline_decay, 0.0);
  if (!(baseline_decay < 1.0))
    return detail::option_fails(error, "ReinforceOptions::baseline_decay", baseline_decay, "< 1");
  SALSA_OPTION_GE(ReinforceOptions, max_grad_norm, 0.0);
  SALSA_OPTION_GE(ReinforceOptions, entropy_coef, 0.0);
  SALSA_OPTION_GE(ReinforceOptions, gradient_chunk, 1);
  SALSA_OPTION_GE(ReinforceOptions, eval_every, 0);
  SALSA_OPTION_GE(ReinforceOptions, eval_size, 1);
  return true;
}

std::uint64_t reinforce_init_seed(const ReinforceOptions& options, std::uint64_t seed) {
  return options.init_seed != 0 ? options.init_seed : mix_seed(seed ^ 0x5EEDF00DC0FFEEULL);
}

Eigen::VectorXd returns_to_go(const Eigen::Ref<const Eigen::VectorXd>& rewards, double gamma) {
  Eigen::VectorXd g(rewards.size());
  double next = 0.0;
  for (Eigen::Index t = rewards.size(); t-- > 0;) next = g(t) = rewards(t) + gamma * next;
  return g;
}

namespace {

// One chunk's share of the gradient: its own workspace, gradient and sums, so
// that chunks run on any thread and are reduced in chunk order afterwards.
struct ChunkBuffers {
  explicit ChunkBuffers(const Policy& policy) : ws(policy), grad(policy.num_params()) {}
  PolicyWorkspace<float> ws;
  Eigen::VectorXf grad;    // (num_params) the chunk's gradient
  float objective = 0.0f;  // [-] the chunk's J
  double std_sum = 0.0;    // [-] sum of the policy's std over the chunk's columns and actions
};

// Buffers of the update, reused from batch to batch (they only grow).
struct UpdateBuffers {
  explicit UpdateBuffers(const Policy& policy) : grad(policy.num_params()) {}
  Eigen::MatrixXf obs, actions;      // (13 x steps), (2 x steps) of the whole batch
  Eigen::VectorXd returns;           // (steps) G_t, then A_t
  Eigen::VectorXf weights;           // (steps) A_t / B
  Eigen::VectorXf grad;              // (num_params) the reduced gradient
  std::vector<ChunkBuffers> chunks;  // one per gradient chunk of the largest batch so far
  Eigen::Index steps = 0;            // [-] filled columns
};

// What one update computed before it is accepted.
struct UpdateResult {
  std::string failure;  // "" when every value is finite; else what is not
  double objective = 0.0, grad_norm = 0.0, mean_std = 0.0;
};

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
// batch, in chunks of options.gradient_chunk columns. The chunks run on up to
// `threads` threads (parallel_for), each into its own buffers, and are summed
// in chunk order afterwards: the bytes are those of a serial loop over the
// chunks, whatever the thread count.
UpdateResult compute_gradient(const Policy& policy, const ReinforceOptions& options,
                              const PolicyVector& params, int episodes, int threads, UpdateBuffers& b) {
  EigenThreadsGuard one_thread;
  UpdateResult r;
  const float entropy = static_cast<float>(options.entropy_coef / episodes);
  const Eigen::Index chunk = options.gradient_chunk;
  const int chunks = static_cast<int>((b.steps + chunk - 1) / chunk);
  while (static_cast<int>(b.chunks.size()) < chunks) b.chunks.emplace_back(policy);
  // Under MPI each rank computes its chunks (rl/distributed.hpp) and receives the others': the
  // sum below runs over the same chunks in the same order on every rank, whatever R.
  distributed_for(
      chunks, std::min(resolve_threads(threads), std::max(chunks, 1)),
      [&](int k) {
        const Eigen::Index c0 = k * chunk, n = std::min(chunk, b.steps - c0);
        ChunkBuffers& c = b.chunks[k];
        c.objective =
            policy_gradient<float>(policy, params, b.obs.middleCols(c0, n), b.actions.middleCols(c0, n),
                                   b.weights.segment(c0, n), entropy, c.ws, c.grad);
        c.std_sum = c.ws.stddev.leftCols(n).cast<double>().sum();
      },
      [&](int k, mpi::ByteWriter& w) {
        w.put(b.chunks[k].objective);
        w.put(b.chunks[k].std_sum);
        w.put_array(b.chunks[k].grad.data(), static_cast<std::size_t>(b.chunks[k].grad.size()));
      },
      [&](int k, mpi::ByteReader& r) {
        b.chunks[k].objective = r.get<float>();
        b.chunks[k].std_sum = r.get<double>();
        r.get_array(b.chunks[k].grad.data(), static_cast<std::size_t>(b.chunks[k].grad.size()));
      });
  b.grad.setZero();
  double std_sum = 0.0;
  for (int k = 0; k < chunks; ++k) {  // the fixed-order reduction
    r.objective += b.chunks[k].objective;
    std_sum += b.chunks[k].std_sum;
    b.grad += b.chunks[k].grad;
  }
  r.mean_std = b.steps > 0 ? std_sum / (static_cast<double>(b.steps) * policy.action_size()) : 0.0;
  r.grad_norm = b.grad.cast<double>().norm();
  return r;
}

// ---- 5. Checks, clipping, the AdamW step -----------------------------------------

// Checks J and the gradient, clips, steps a copy of the optimiser and the
// parameters, and checks them; fills r.failure instead of committing on a NaN/inf.
void step_parameters(const ReinforceOptions& options, double lr, UpdateResult& r, UpdateBuffers& b,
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
  next.step(p, b.grad, lr);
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
                               const RolloutBatch& batch, int threads, double lr, double& baseline,
                               UpdateBuffers& b, PolicyVector& params, AdamW<float>& optimiser) {
  UpdateResult r;
  r.failure = gather_batch(batch, options.gamma, b);
  if (!r.failure.empty()) return r;
  const int episodes = static_cast<int>(batch.results.size());
  compute_weights(options, episodes, baseline, b);
  r = compute_gradient(policy, options, params, episodes, threads, b);
  step_parameters(options, lr, r, b, params, optimiser);
  return r;
}

}  // namespace

// ---- 6. The trainer ----------------------------------------------------------------

struct ReinforceTrainer::Buffers : UpdateBuffers {
  using UpdateBuffers::UpdateBuffers;
};

namespace {

// The options, validated, with init_seed resolved.
ReinforceOptions resolved_options(ReinforceOptions o, std::uint64_t seed) {
  std::string error;
  if (!o.is_valid(&error)) throw std::invalid_argument("invalid ReinforceOptions: " + error);
  o.init_seed = reinforce_init_seed(o, seed);
  return o;
}

}  // namespace

ReinforceTrainer::ReinforceTrainer(const ReinforceOptions& options, std::uint64_t seed)
    : options_(resolved_options(options, seed)),
      seed_(seed),
      policy_(options_.policy),
      params_(init_params<float>(policy_, options_.init_seed)),
      optimiser_(options_.adamw, policy_.num_params()),
      buffers_(std::make_unique<Buffers>(policy_)) {
  layout_.counter = "update";
  layout_.extra_columns = {"grad_norm", "objective", "mean_std"};
  if (options_.eval_every > 0)
    layout_.extra_columns.insert(layout_.extra_columns.end(), periodic_eval_columns().begin(),
                                 periodic_eval_columns().end());
}

double ReinforceTrainer::learning_rate(long episodes_done) const {
  if (options_.lr_schedule == LrSchedule::constant) return options_.adamw.lr;
  const double left = 1.0 - static_cast<double>(episodes_done) / static_cast<double>(options_.episodes);
  return options_.adamw.lr * std::max(0.0, left);
}

std::optional<PolicyVector> ReinforceTrainer::best_params() const {
  if (best_.step == 0) return std::nullopt;
  return best_.params;
}

void ReinforceTrainer::evaluate_periodically(const EnvParams& env, int threads, long update,
                                             StepResult& out) {
  if (options_.eval_every == 0) return;
  if (update % options_.eval_every != 0) {
    const std::vector<double> none = periodic_eval_values(nullptr);
    out.extra.insert(out.extra.end(), none.begin(), none.end());
    return;
  }
  const PeriodicEval e = run_periodic_eval(policy_, params_, env, options_.eval_size, seed_, threads);
  const std::vector<double> values = periodic_eval_values(&e);
  out.extra.insert(out.extra.end(), values.begin(), values.end());
  out.overhead_wall_s += e.wall_s;
  best_.offer(update, e.means, params_, options_.best_tie_break);
}

ReinforceTrainer::~ReinforceTrainer() = default;

long ReinforceTrainer::next_step_episodes(const TrainState&, long remaining) const {
  return std::min<long>(options_.batch_episodes, remaining);
}

// ---- 7. One step: the batch, then the update ----------------------------------------

StepResult ReinforceTrainer::step(const EnvParams& env, int threads, const TrainState& state,
                                  const std::function<void(int)>& on_episode) {
  StepResult out;
  // 2. Roll out the batch with the current parameters.
  RolloutOptions rollout;
  rollout.actions = ActionMode::sample;
  rollout.keep_trajectories = true;
  rollout.threads = threads;
  const int count = static_cast<int>(next_step_episodes(state, options_.episodes - state.episodes));
  const RolloutBatch batch = run_rollouts(
      policy_, params_, env, batch_specs(options_, seed_, state.episodes, count), rollout, on_episode);
  out.threads_used = batch.run.threads_used;
  out.rollout_wall_s = batch.run.wall_s;
  // 3.-5. Returns, weights, gradient, checked step.
  const auto u0 = std::chrono::steady_clock::now();
  double baseline = baseline_;
  const UpdateResult r = update_from_batch(policy_, options_, batch, threads, learning_rate(state.episodes),
                                           baseline, *buffers_, params_, optimiser_);
  out.overhead_wall_s = seconds_since(u0);
  if (!r.failure.empty()) {
    out.failure = update_label(state.steps + 1) + r.failure + "; training stopped, the state keeps update " +
                  std::to_string(state.steps);
    return out;
  }
  baseline_ = baseline;
  out.means = batch_means(batch);
  out.extra = {r.grad_norm, r.objective, r.mean_std};
  out.episodes = static_cast<long>(batch.results.size());
  out.env_steps = batch.env_steps;
  evaluate_periodically(env, threads, state.steps + 1, out);  // not in the budget: episodes, env_steps above
  return out;
}

std::string ReinforceTrainer::termination_name(TrainTermination t) const {
  if (t == TrainTermination::budget_episodes || t == TrainTermination::budget_env_steps)
    return "budget_reached";
  return Trainer::termination_name(t);
}

void ReinforceTrainer::describe(nlohmann::json& config) const {
  const ReinforceOptions& r = options_;
  const AdamWOptions& o = r.adamw;
  config["run"]["reinforce"] = {{"gamma", r.gamma},
                                {"batch_episodes", r.batch_episodes},
                                {"variance_reduction", to_string(r.variance_reduction)},
                                {"normalisation_eps", r.normalisation_eps},
                                {"baseline_decay", r.baseline_decay},
                                {"max_grad_norm", r.max_grad_norm},
                                {"entropy_coef", r.entropy_coef},
                                {"init_seed", r.init_seed},
                                {"gradient_chunk", r.gradient_chunk},
                                {"adamw",
                                 {{"lr", o.lr},
                                  {"beta1", o.beta1},
                                  {"beta2", o.beta2},
                                  {"eps", o.eps},
                                  {"weight_decay", o.weight_decay},
                                  {"maximize", o.maximize}}},
                                {"curriculum",
                                 {{"none_episodes", r.curriculum.none_episodes},
                                  {"stationary_episodes", r.curriculum.stationary_episodes}}}};
  // The options of issue 12, only when on (the configs of runs without them keep their bytes).
  nlohmann::json& j = config["run"]["reinforce"];
  if (r.lr_schedule != LrSchedule::constant)
    j["lr_schedule"] = {{"kind", to_string(r.lr_schedule)}, {"episodes", r.episodes}};
  if (r.eval_every > 0)
    j["eval"] = periodic_eval_json(r.eval_every, "updates", r.eval_size, seed_, r.best_tie_break);
}

// ---- 8. The trainer's part of the state file -------------------------------------------

namespace {

// "" when the saved optimiser options equal `expected`; else the first difference.
std::string adamw_mismatch(const AdamWOptions& saved, const AdamWOptions& expected) {
  const std::pair<const char*, std::pair<double, double>> fields[] = {
      {"lr", {saved.lr, expected.lr}},
      {"beta1", {saved.beta1, expected.beta1}},
      {"beta2", {saved.beta2, expected.beta2}},
      {"eps", {saved.eps, expected.eps}},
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

void ReinforceTrainer::write_state(std::ostream& out) const {
  BinaryWriter w(out);
  w.write_f64(baseline_);
  write_policy(out, policy_, params_);
  write_adamw(out, optimiser_);
  if (options_.eval_every > 0) best_.write(out, policy_);  // absent when off: earlier runs' bytes unchanged
}

void ReinforceTrainer::read_state(std::istream& in, const std::string& source, const TrainState&) {
  BinaryReader r(in, source);
  const double baseline = r.read_f64("REINFORCE state");
  PolicyCheckpoint<float> ckpt = read_policy<float>(in, source);
  const std::string shape = architecture_mismatch(ckpt.options, options_.policy);
  if (!shape.empty()) throw std::runtime_error("'" + source + "': " + shape);
  const Eigen::Index bad = first_non_finite(ckpt.params);
  if (bad >= 0)
    throw std::runtime_error("'" + source + "': parameter " + std::to_string(bad) + " is not finite");
  AdamW<float> optimiser = read_adamw<float>(in, source);
  const std::string opt = adamw_mismatch(optimiser.options(), options_.adamw);
  if (!opt.empty()) throw std::runtime_error("'" + source + "': " + opt);
  if (optimiser.state().m.size() != ckpt.params.size())
    throw std::runtime_error("'" + source + "' is corrupt: the optimiser holds " +
                             std::to_string(optimiser.state().m.size()) + " moments for " +
                             std::to_string(ckpt.params.size()) + " parameters");
  BestCheckpoint best;
  BinaryReader tail(in, source);
  if (options_.eval_every > 0) {
    best.read(in, source, ckpt.params.size());
  } else if (in.peek() != std::char_traits<char>::eof()) {
    throw std::runtime_error("'" + source +
                             "' holds a best checkpoint: the run was made with --eval-every; pass the "
                             "options of the original run");
  }
  tail.expect_end();
  baseline_ = baseline;
  params_ = std::move(ckpt.params);
  optimiser_ = std::move(optimiser);
  best_ = std::move(best);
}

// ---- 9. The registry entry ---------------------------------------------------------------

ReinforceOptions reinforce_options(const TrainerConfig& c) {
  ReinforceOptions r;
  r.policy = c.policy;
  r.curriculum = c.curriculum;
  r.episodes = c.episodes;
  r.env_steps_budget = c.env_steps_budget;
  r.wall_s_budget = c.wall_s_budget;
  r.batch_episodes = static_cast<int>(c.integer("batch", r.batch_episodes));
  r.adamw.lr = c.real("lr", r.adamw.lr);
  r.adamw.weight_decay = c.real("weight-decay", r.adamw.weight_decay);
  r.gamma = c.real("gamma", r.gamma);
  if (c.has("variance-reduction"))
    r.variance_reduction = parse_variance_reduction(c.text("variance-reduction", ""));
  r.baseline_decay = c.real("baseline-decay", r.baseline_decay);
  r.max_grad_norm = c.real("max-grad-norm", r.max_grad_norm);
  r.entropy_coef = c.real("entropy-coef", r.entropy_coef);
  if (c.has("lr-schedule")) r.lr_schedule = parse_lr_schedule(c.text("lr-schedule", ""));
  r.eval_every = static_cast<int>(c.integer("eval-every", r.eval_every));
  r.eval_size = static_cast<int>(c.integer("eval-size", r.eval_size));
  if (c.has("best-tie-break")) r.best_tie_break = parse_best_tie_break(c.text("best-tie-break", ""));
  r.gradient_chunk = c.integer("gradient-chunk", r.gradient_chunk);
  r.init_seed = reinforce_init_seed(r, c.seed);
  return r;
}

TrainerEntry reinforce_trainer_entry() {
  TrainerEntry e;
  e.name = "reinforce";
  e.family = "reinforce";
  e.description = "REINFORCE (Williams 1992): batches of sampled episodes, AdamW ascent (MODEL 7)";
  using K = OptionKind;
  e.options = {
      {"batch", K::integer, "20", "reinforce: episodes per update (MODEL 7: 20)"},
      {"lr", K::real, "",
       "reinforce: AdamW learning rate (MODEL 7: 1e-3; default 1e-4, see docs/training.md)"},
      {"weight-decay", K::real, "", "reinforce: AdamW decoupled weight decay (default 0.01)"},
      {"gamma", K::real, "0.99", "reinforce: discount of the returns-to-go (MODEL 7: 0.99)"},
      {"variance-reduction", K::text, "normalise",
       "reinforce: normalise (batch return normalisation) or baseline (running average)"},
      {"baseline-decay", K::real, "0.9", "reinforce: running baseline: b <- decay b + (1 - decay) mean G"},
      {"max-grad-norm", K::real, "0", "reinforce: clip the gradient to this L2 norm (0: no clipping)"},
      {"entropy-coef", K::real, "0", "reinforce: weight of the per-step entropy bonus"},
      {"lr-schedule", K::text, "constant",
       "reinforce: learning rate: constant, or linear (decays to 0 over --episodes)"},
      {"eval-every", K::integer, "0",
       "reinforce: every K updates, evaluate the policy (mean action, --eval-size CEI episodes of their own "
       "seed stream, not in the budget; curve.csv's eval_* columns) and keep the best as policy_best.bin "
       "(0: off)"},
      {"eval-size", K::integer, "20", "reinforce: episodes of each --eval-every evaluation"},
      {"best-tie-break", K::text, "return",
       "reinforce: policy_best.bin among evaluations of equal success: return (the highest eval_return) "
       "or latest (the most-trained)"},
      {"gradient-chunk", K::integer, "512",
       "reinforce: batch steps per gradient chunk, the unit the update's threads share; the result's bytes "
       "depend on it, never on the thread count"}};
  e.is_valid = [](const TrainerConfig& c) -> std::string {
    try {
      std::string error;
      return reinforce_options(c).is_valid(&error) ? "" : error;
    } catch (const std::invalid_argument& x) {
      return x.what();
    }
  };
  e.feasibility = [](const TrainerConfig&) { return std::string(); };
  e.make = [](const TrainerConfig& c) -> std::unique_ptr<Trainer> {
    return std::make_unique<ReinforceTrainer>(reinforce_options(c), c.seed);
  };
  return e;
}

}  // namespace salsa
