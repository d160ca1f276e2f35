// Options of the policy network: architecture, head squashing, initialisation (MODEL 7).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace salsa {

// How the head turns its first `action_size` outputs into the Gaussian mean.
enum class MeanSquash {
  tanh,    // mean = tanh(pre): always inside the action box [-1, 1] (MODEL 6)
  linear,  // mean = pre: unbounded; the environment clips the action
};

// How the head turns its last `action_size` outputs into the standard deviation.
enum class StdSquash {
  softplus,     // std = softplus(pre) + min_std: smooth, never below min_std
  exp_clamped,  // std = exp(clamp(pre, log_std_min, log_std_max)): zero gradient outside
};

// "tanh" / "linear".
std::string_view to_string(MeanSquash s);
// "softplus" / "exp_clamped".
std::string_view to_string(StdSquash s);
// Parses to_string's names; throws std::invalid_argument listing the valid names.
MeanSquash parse_mean_squash(std::string_view name);
// Parses to_string's names; throws std::invalid_argument listing the valid names.
StdSquash parse_std_squash(std::string_view name);

// The size limits of a network, shared by everything that makes one (salsa
// train, the trainers) and everything that reads one (policy.bin,
// train_state.bin): whatever train accepts, evaluate and --resume read.
inline constexpr int kMaxHiddenLayers = 64;     // [-] most hidden layers
inline constexpr int kMaxLayerWidth = 1 << 20;  // [-] widest layer (observations, hidden, actions)
inline constexpr double kMaxInitStd = 100.0;    // [-] largest init_std (actions lie in [-1, 1])

// Immutable description of the MLP policy: obs -> [Linear -> LayerNorm ->
// LeakyReLU] x hidden -> Linear head -> (mean, std) of a diagonal Gaussian (MODEL 7).
struct PolicyOptions {
  int obs_size = 13;  // [-] observation length, at most kMaxLayerWidth (MODEL 6: 5 robot + 6 pedestrian + 2
                      // previous action)
  std::vector<int> hidden_sizes = {256, 256,
                                   256};  // [-] width of each hidden layer; empty: linear policy (MODEL 7)
  int action_size = 2;                    // [-] actions (u_a, u_delta) (MODEL 6)
  double leaky_slope = 0.01;              // [-] LeakyReLU slope for negative inputs, in [0, 1] (MODEL 7)
  double layer_norm_eps = 1e-5;           // [-] added to the variance inside LayerNorm's square root
  MeanSquash mean_squash = MeanSquash::tanh;   // [-] mean squashing of the head
  StdSquash std_squash = StdSquash::softplus;  // [-] std squashing of the head
  double min_std = 0.01;                       // [-] softplus only: floor added to the std
  double log_std_min = -5.0;                   // [-] exp_clamped only: lower clamp of log std
  double log_std_max = 1.0;                    // [-] exp_clamped only: upper clamp of log std
  double init_std = 0.55;  // [-] std of every action at init (head std bias), <= kMaxInitStd
  double hidden_init_gain =
      1.4142135623730951;  // [-] gain of the orthogonal init of hidden Linear weights (sqrt 2)
  double head_init_gain =
      0.01;  // [-] gain of the orthogonal init of head weights (small: mean ~ 0, std ~ init_std)

  // Ceres-style validation: false and a message naming field, value and rule.
  bool is_valid(std::string* error) const;
};

}  // namespace salsa
