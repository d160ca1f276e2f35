// Policy files: a versioned little-endian binary record of the architecture and
// the flat parameter vector.
//
// Format version 1 (all integers unsigned, little-endian):
//   char[8]  magic "SALSAPOL"
//   u32      version (1)
//   u32      scalar size in bytes of the stored parameters: 4 float, 8 double
//   u32      obs_size, u32 action_size, u32 number of hidden layers H
//   u32      mean squashing (0 tanh, 1 linear), u32 std squashing (0 softplus, 1 exp_clamped)
//   f64 x 8  leaky_slope, layer_norm_eps, min_std, log_std_min, log_std_max,
//            init_std, hidden_init_gain, head_init_gain
//   u32 x H  hidden_sizes
//   u64      number of parameters P (must equal the architecture's)
//   P values of the scalar type: the flat vector (layout in policy.hpp)
//   u64      FNV-1a 64 checksum of every byte above
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <string>

#include <Eigen/Core>

#include "salsa/nn/layers.hpp"
#include "salsa/nn/options.hpp"
#include "salsa/nn/policy.hpp"

namespace salsa {

inline constexpr std::uint32_t kPolicyFileVersion = 1;  // [-] the version this build writes and reads

// What a policy file holds: the options that rebuild the network, and its parameters.
template <typename S>
struct PolicyCheckpoint {
  PolicyOptions options;                // every option, as saved
  Eigen::VectorX<S> params;             // the flat vector, converted to S
  std::uint32_t file_scalar_bytes = 0;  // [-] 4: saved as float, 8: saved as double
};

// Writes one policy record of scalar S to `out`; throws std::invalid_argument
// (wrong length, non-finite entry) before writing anything.
template <typename S>
void write_policy_as(std::ostream& out, const Policy& policy, ConstVecRef<S> params);

// write_policy_as with S taken from the vector (VectorXf, VectorXd, a matrix column).
template <typename Derived>
void write_policy(std::ostream& out, const Policy& policy, const Eigen::MatrixBase<Derived>& params) {
  write_policy_as<typename Derived::Scalar>(out, policy, params);
}

// Reads one policy record from `in` (a float record may be read as double and
// the reverse); `source` names the stream in messages. Throws std::runtime_error
// for a wrong magic, an unsupported version, a truncated or corrupt record.
template <typename S>
PolicyCheckpoint<S> read_policy(std::istream& in, const std::string& source);

// Saves one policy record of scalar S to `path` (through path.tmp, then rename).
template <typename S>
void save_policy_as(const std::string& path, const Policy& policy, ConstVecRef<S> params);

// save_policy_as with S taken from the vector (VectorXf, VectorXd, a matrix column).
template <typename Derived>
void save_policy(const std::string& path, const Policy& policy, const Eigen::MatrixBase<Derived>& params) {
  save_policy_as<typename Derived::Scalar>(path, policy, params);
}

// Loads a policy file of any shape (nothing may follow the record).
template <typename S>
PolicyCheckpoint<S> load_policy(const std::string& path);

// Loads a policy file into `expected`'s shape; throws std::runtime_error naming
// both shapes (or the differing option) when the file holds another network.
template <typename S>
Eigen::VectorX<S> load_policy_params(const std::string& path, const Policy& expected);

// Empty when `saved` builds the same network as `expected` (sizes, squashings,
// options that change the forward pass); else a message naming both.
std::string architecture_mismatch(const PolicyOptions& saved, const PolicyOptions& expected);

}  // namespace salsa
