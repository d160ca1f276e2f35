// The MLP policy (MODEL 7), split as in MuJoCo: an immutable architecture
// (`Policy`, shared by all threads), a flat parameter vector (one Eigen vector
// that every trainer reads and writes) and a per-thread `PolicyWorkspace`
// holding the forward/backward buffers. Batches hold one sample per column.
//
// Flat layout, in this order, every matrix column-major (out x in):
//   for each hidden layer l: W_l (h_l x h_{l-1}), b_l (h_l), gain_l (h_l), shift_l (h_l)
//   head: W (2A x h_last), b (2A); rows 0..A-1 give the mean, rows A..2A-1 the std.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "salsa/nn/layers.hpp"
#include "salsa/nn/options.hpp"

namespace salsa {

// The scalar type trainers and rollouts use (chosen by measurement, docs/nn.md).
using PolicyScalar = float;
// The flat parameter vector of the chosen scalar type.
using PolicyVector = Eigen::VectorX<PolicyScalar>;

// Where one Linear (+ LayerNorm) layer's tensors start in the flat vector.
struct LayerSlices {
  Eigen::Index in = 0;      // [-] input width
  Eigen::Index out = 0;     // [-] output width
  Eigen::Index weight = 0;  // [-] offset of W (out x in, column-major)
  Eigen::Index bias = 0;    // [-] offset of b (out)
  Eigen::Index gain = -1;   // [-] offset of the LayerNorm gain (out); -1: none (head)
  Eigen::Index shift = -1;  // [-] offset of the LayerNorm shift (out); -1: none (head)
};

// Immutable architecture: the validated options and the flat-vector layout.
class Policy {
 public:
  // Validates the options; throws std::invalid_argument with is_valid's message.
  explicit Policy(const PolicyOptions& options);

  // The options this network was built from.
  const PolicyOptions& options() const { return options_; }
  // Length of the flat parameter vector [-].
  Eigen::Index num_params() const { return num_params_; }
  // Observation length [-].
  Eigen::Index obs_size() const { return options_.obs_size; }
  // Action count A [-].
  Eigen::Index action_size() const { return options_.action_size; }
  // The hidden layers, input side first.
  const std::vector<LayerSlices>& hidden() const { return hidden_; }
  // The head layer (out = 2A).
  const LayerSlices& head() const { return head_; }
  // Widest layer output, 2A included [-].
  Eigen::Index max_width() const { return max_width_; }
  // "13-[256,256,256]-2 (tanh mean, softplus std)": names the shape in messages.
  std::string shape() const;

 private:
  PolicyOptions options_;
  std::vector<LayerSlices> hidden_;
  LayerSlices head_;
  Eigen::Index num_params_ = 0;
  Eigen::Index max_width_ = 0;
};

// Shape string of any options (as Policy::shape, without validating).
std::string policy_shape(const PolicyOptions& options);

// Fresh parameters, deterministic in `seed` on every platform (own Box-Muller
// on mt19937_64, computed in double): hidden W orthogonal * hidden_init_gain,
// b = 0, gain = 1, shift = 0; head W orthogonal * head_init_gain, mean bias 0,
// std bias = unsquash_std(init_std).
template <typename S>
Eigen::VectorX<S> init_params(const Policy& policy, std::uint64_t seed);

// Per-thread buffers of forward and backward (one sample per column). Reusing
// a workspace never allocates unless a batch is wider than `capacity`.
template <typename S>
struct PolicyWorkspace {
  // Buffers for `policy` and batches of up to `capacity` samples.
  explicit PolicyWorkspace(const Policy& policy, Eigen::Index capacity = 1);
  // Grows the buffers to hold `batch` samples (allocates; never shrinks).
  // The forward and backward calls grow it themselves when a batch is wider.
  void reserve(Eigen::Index batch);

  Eigen::Index capacity = 0;            // [-] columns allocated
  Eigen::Index batch = 0;               // [-] columns filled by the last forward
  std::vector<Eigen::MatrixX<S>> xhat;  // per hidden layer: normalised pre-activation (h_l x capacity)
  std::vector<Eigen::VectorX<S>> rstd;  // per hidden layer: 1 / sqrt(var + eps) per column (capacity)
  std::vector<Eigen::MatrixX<S>> act;   // per hidden layer: LeakyReLU output (h_l x capacity)
  Eigen::MatrixX<S> head_pre;           // head output before squashing (2A x capacity)
  Eigen::MatrixX<S> mean;               // Gaussian mean (A x capacity)
  Eigen::MatrixX<S> stddev;             // Gaussian standard deviation (A x capacity)
  Eigen::VectorX<S> log_prob;           // log pi(a | o) per column (capacity)
  Eigen::MatrixX<S> d_head;             // backward: gradient at head_pre (2A x capacity)
  Eigen::MatrixX<S> grad_a, grad_b;     // backward scratch (max hidden width x capacity)

  // True when the buffers were made for this architecture's widths.
  bool fits(const Policy& policy) const;

 private:
  std::vector<Eigen::Index> widths_;  // hidden widths, then 2A
  Eigen::Index action_size_ = 0;
};

// Forward for one observation (obs_size); the result is ws.mean.col(0), ws.stddev.col(0).
template <typename S>
void forward_policy(const Policy& policy, ConstVecRef<S> params, ConstVecRef<S> obs, PolicyWorkspace<S>& ws);

// Forward for a batch (obs_size x n, one observation per column); the result
// is ws.mean.leftCols(n), ws.stddev.leftCols(n).
template <typename S>
void forward_policy_batch(const Policy& policy, ConstVecRef<S> params, ConstMatRef<S> obs,
                          PolicyWorkspace<S>& ws);

// Forward, then action = mean (the evaluation action, MODEL 7).
template <typename S>
void mean_action(const Policy& policy, ConstVecRef<S> params, ConstVecRef<S> obs, PolicyWorkspace<S>& ws,
                 VecRef<S> action);

// Forward, then action = mean + std .* noise (noise: A standard normal draws).
template <typename S>
void sample_action(const Policy& policy, ConstVecRef<S> params, ConstVecRef<S> obs, ConstVecRef<S> noise,
                   PolicyWorkspace<S>& ws, VecRef<S> action);

// log pi(action | obs) for one observation (runs the forward).
template <typename S>
S log_prob(const Policy& policy, ConstVecRef<S> params, ConstVecRef<S> obs, ConstVecRef<S> action,
           PolicyWorkspace<S>& ws);

// log pi(actions_i | obs_i) for a batch (runs the forward); also left in ws.log_prob.head(n).
template <typename S>
void log_prob_batch(const Policy& policy, ConstVecRef<S> params, ConstMatRef<S> obs, ConstMatRef<S> actions,
                    PolicyWorkspace<S>& ws, VecRef<S> logp);

// grad (overwritten, num_params) of J = sum_i w_i log pi(a_i | o_i)
// + entropy_coef * sum_i H(pi(. | o_i)) over the batch (obs: obs_size x n,
// actions: A x n, weights: n, e.g. advantages); returns J. Runs its own forward.
template <typename S>
S policy_gradient(const Policy& policy, ConstVecRef<S> params, ConstMatRef<S> obs, ConstMatRef<S> actions,
                  ConstVecRef<S> weights, S entropy_coef, PolicyWorkspace<S>& ws, VecRef<S> grad);

// The backward half of policy_gradient: the same gradient and J, from the
// forward pass that `ws` holds, which must be forward_policy_batch(obs) with
// the same params (policy_gradient = that forward, then this). Lets a
// benchmark time the backward pass on its own.
template <typename S>
S policy_backward(const Policy& policy, ConstVecRef<S> params, ConstMatRef<S> obs, ConstMatRef<S> actions,
                  ConstVecRef<S> weights, S entropy_coef, PolicyWorkspace<S>& ws, VecRef<S> grad);

}  // namespace salsa
