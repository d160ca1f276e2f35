// AdamW (Loshchilov & Hutter 2019) on flat parameter vectors, with the exact
// update of PyTorch's torch.optim.AdamW, and a state file that resumes a run
// bit for bit (MODEL 7: REINFORCE with AdamW, lr 1e-3).
//
// One step, t = number of steps including this one, g = grad (or -grad when maximize):
//   p <- p * (1 - lr * weight_decay)                        (decoupled decay)
//   m <- beta1 m + (1 - beta1) g,  v <- beta2 v + (1 - beta2) g^2
//   p <- p - (lr / (1 - beta1^t)) * m / (sqrt(v) / sqrt(1 - beta2^t) + eps)
//
// State file, format version 1 (little-endian): char[8] "SALSAADW", u32 version,
// u32 scalar size (4/8), f64 lr, beta1, beta2, eps, weight_decay, u32 maximize,
// u64 steps, u64 n, n values m, n values v, u64 FNV-1a 64 checksum.
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <string>

#include <Eigen/Core>

#include "salsa/nn/layers.hpp"

namespace salsa {

inline constexpr std::uint32_t kAdamWFileVersion = 1;  // [-] the version this build writes and reads

// Hyperparameters of AdamW; defaults: MODEL 7 (lr) and PyTorch (the rest).
struct AdamWOptions {
  double lr = 1e-3;            // [-] learning rate (MODEL 7)
  double beta1 = 0.9;          // [-] decay of the first-moment average, in [0, 1)
  double beta2 = 0.999;        // [-] decay of the second-moment average, in [0, 1)
  double eps = 1e-8;           // [-] added to the bias-corrected sqrt(v) in the denominator
  double weight_decay = 0.01;  // [-] decoupled decay rate: p *= 1 - lr * weight_decay per step
  bool maximize = false;       // [-] true: ascend (REINFORCE maximises sum w log pi)

  // Ceres-style validation: false and a message naming field, value and rule.
  bool is_valid(std::string* error) const;
};

// What changes from step to step: everything needed to resume exactly.
template <typename S>
struct AdamWState {
  std::int64_t steps = 0;  // [-] steps taken
  Eigen::VectorX<S> m;     // first-moment average (n)
  Eigen::VectorX<S> v;     // second-moment average (n)
};

// The optimiser: immutable options plus the state of one parameter vector.
template <typename S>
class AdamW {
 public:
  // Fresh state for `num_params` parameters; throws std::invalid_argument for bad options.
  AdamW(const AdamWOptions& options, Eigen::Index num_params);
  // Resumes from a saved state; throws std::invalid_argument for bad options or sizes.
  AdamW(const AdamWOptions& options, AdamWState<S> state);

  // One update of `params` in place; throws std::invalid_argument for a size
  // mismatch and std::runtime_error for a non-finite gradient (params untouched).
  void step(VecRef<S> params, ConstVecRef<S> grad);
  // The same step with learning rate `lr` in place of options().lr (a schedule); step(p, g) is step(p, g,
  // options().lr).
  void step(VecRef<S> params, ConstVecRef<S> grad, double lr);

  // The options.
  const AdamWOptions& options() const { return options_; }
  // The state (steps, m, v).
  const AdamWState<S>& state() const { return state_; }

 private:
  AdamWOptions options_;
  AdamWState<S> state_;
};

// Writes the options and state as one record.
template <typename S>
void write_adamw(std::ostream& out, const AdamW<S>& optimiser);

// Reads a record of the same scalar type; `source` names the stream in messages.
// Throws std::runtime_error for a wrong magic, version or scalar type, a truncated or corrupt record.
template <typename S>
AdamW<S> read_adamw(std::istream& in, const std::string& source);

// Saves to `path` (through path.tmp, then rename).
template <typename S>
void save_adamw(const std::string& path, const AdamW<S>& optimiser);

// Loads a file written by save_adamw (nothing may follow the record).
template <typename S>
AdamW<S> load_adamw(const std::string& path);

}  // namespace salsa
