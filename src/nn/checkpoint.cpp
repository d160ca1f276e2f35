#include "salsa/nn/checkpoint.hpp"

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "salsa/core/binary_io.hpp"

namespace salsa {

namespace {

constexpr char kMagic[8] = {'S', 'A', 'L', 'S', 'A', 'P', 'O', 'L'};
// Bounds on header sizes, so that a damaged header cannot ask for gigabytes:
// the limits PolicyOptions::is_valid holds every network to (nn/options.hpp).
constexpr std::uint32_t kMaxHidden = kMaxHiddenLayers;
constexpr std::uint32_t kMaxWidth = kMaxLayerWidth;

// Throws std::invalid_argument naming the first non-finite entry, if any.
template <typename S>
void require_finite(ConstVecRef<S> params) {
  for (Eigen::Index i = 0; i < params.size(); ++i) {
    if (!std::isfinite(static_cast<double>(params(i)))) {
      std::ostringstream msg;
      msg << "parameter " << i << " is " << params(i)
          << ": refusing to save a non-finite policy (NaN in training: lower the learning rate)";
      throw std::invalid_argument(msg.str());
    }
  }
}

// The header after magic and version: sizes, squashings, numeric options.
void write_options(BinaryWriter& w, const PolicyOptions& o) {
  w.write_u32(static_cast<std::uint32_t>(o.obs_size));
  w.write_u32(static_cast<std::uint32_t>(o.action_size));
  w.write_u32(static_cast<std::uint32_t>(o.hidden_sizes.size()));
  w.write_u32(o.mean_squash == MeanSquash::tanh ? 0u : 1u);
  w.write_u32(o.std_squash == StdSquash::softplus ? 0u : 1u);
  for (const double v : {o.leaky_slope, o.layer_norm_eps, o.min_std, o.log_std_min, o.log_std_max, o.init_std,
                         o.hidden_init_gain, o.head_init_gain})
    w.write_f64(v);
  for (const int h : o.hidden_sizes) w.write_u32(static_cast<std::uint32_t>(h));
}

// A header size field, refused when implausibly large (a damaged header).
std::uint32_t read_size(BinaryReader& r, const char* name, std::uint32_t max) {
  const std::uint32_t v = r.read_u32("header");
  if (v > max) {
    r.fail_corrupt(std::string("header field ") + name + " = " + std::to_string(v) + " exceeds " +
                   std::to_string(max));
  }
  return v;
}

// Reads what write_options wrote and validates it.
PolicyOptions read_options(BinaryReader& r) {
  PolicyOptions o;
  o.obs_size = static_cast<int>(read_size(r, "obs_size", kMaxWidth));
  o.action_size = static_cast<int>(read_size(r, "action_size", kMaxWidth));
  const std::uint32_t hidden = read_size(r, "hidden layer count", kMaxHidden);
  const std::uint32_t mean = read_size(r, "mean squashing", 1);
  const std::uint32_t std_code = read_size(r, "std squashing", 1);
  o.mean_squash = mean == 0 ? MeanSquash::tanh : MeanSquash::linear;
  o.std_squash = std_code == 0 ? StdSquash::softplus : StdSquash::exp_clamped;
  for (double* v : {&o.leaky_slope, &o.layer_norm_eps, &o.min_std, &o.log_std_min, &o.log_std_max,
                    &o.init_std, &o.hidden_init_gain, &o.head_init_gain})
    *v = r.read_f64("header");
  o.hidden_sizes.resize(hidden);
  for (int& h : o.hidden_sizes) h = static_cast<int>(read_size(r, "hidden size", kMaxWidth));
  std::string error;
  if (!o.is_valid(&error)) r.fail_corrupt("invalid options in the header: " + error);
  return o;
}

// Reads `count` stored values of type T into `out` as S.
template <typename T, typename S>
void read_values(BinaryReader& r, Eigen::VectorX<S>& out, Eigen::Index count) {
  Eigen::VectorX<T> stored(count);
  r.read_bytes(stored.data(), static_cast<std::size_t>(count) * sizeof(T), "parameters");
  out = stored.template cast<S>();
}

// One numeric option compared; appends "name saved X, network Y" when different.
void compare_option(std::ostringstream& diff, const char* name, double saved, double expected) {
  if (saved != expected) diff << "; " << name << " saved " << saved << ", network " << expected;
}

}  // namespace

std::string architecture_mismatch(const PolicyOptions& saved, const PolicyOptions& expected) {
  const std::string a = policy_shape(saved), b = policy_shape(expected);
  if (a != b) return "the file holds a " + a + " network but the network is " + b;
  std::ostringstream diff;
  compare_option(diff, "leaky_slope", saved.leaky_slope, expected.leaky_slope);
  compare_option(diff, "layer_norm_eps", saved.layer_norm_eps, expected.layer_norm_eps);
  if (saved.std_squash == StdSquash::softplus) {
    compare_option(diff, "min_std", saved.min_std, expected.min_std);
  } else {
    compare_option(diff, "log_std_min", saved.log_std_min, expected.log_std_min);
    compare_option(diff, "log_std_max", saved.log_std_max, expected.log_std_max);
  }
  if (diff.str().empty()) return "";
  return "the file's " + a + " network computes differently" + diff.str();
}

template <typename S>
void write_policy_as(std::ostream& out, const Policy& policy, ConstVecRef<S> params) {
  if (params.size() != policy.num_params()) {
    throw std::invalid_argument("parameter vector has size " + std::to_string(params.size()) +
                                " but the policy " + policy.shape() + " needs " +
                                std::to_string(policy.num_params()));
  }
  require_finite<S>(params);
  BinaryWriter w(out);
  w.write_bytes(kMagic, sizeof kMagic);
  w.write_u32(kPolicyFileVersion);
  w.write_u32(sizeof(S));
  write_options(w, policy.options());
  w.write_u64(static_cast<std::uint64_t>(params.size()));
  w.write_bytes(params.data(), static_cast<std::size_t>(params.size()) * sizeof(S));
  w.write_checksum();
}

template <typename S>
PolicyCheckpoint<S> read_policy(std::istream& in, const std::string& source) {
  BinaryReader r(in, source);
  char magic[8];
  r.read_bytes(magic, sizeof magic, "header");
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw std::runtime_error("'" + source + "' is not a salsa policy file (no SALSAPOL magic)");
  const std::uint32_t version = r.read_u32("header");
  if (version != kPolicyFileVersion) {
    throw std::runtime_error("'" + source + "' has policy format version " + std::to_string(version) +
                             "; this build reads version " + std::to_string(kPolicyFileVersion));
  }
  PolicyCheckpoint<S> c;
  c.file_scalar_bytes = r.read_u32("header");
  if (c.file_scalar_bytes != 4 && c.file_scalar_bytes != 8)
    r.fail_corrupt("scalar size " + std::to_string(c.file_scalar_bytes) + " is neither 4 nor 8");
  c.options = read_options(r);
  const Policy policy(c.options);
  const std::uint64_t count = r.read_u64("header");
  if (count != static_cast<std::uint64_t>(policy.num_params())) {
    r.fail_corrupt("header says " + std::to_string(count) + " parameters but a " + policy.shape() +
                   " network has " + std::to_string(policy.num_params()));
  }
  if (c.file_scalar_bytes == 4) {
    read_values<float>(r, c.params, policy.num_params());
  } else {
    read_values<double>(r, c.params, policy.num_params());
  }
  r.verify_checksum();
  return c;
}

template <typename S>
void save_policy_as(const std::string& path, const Policy& policy, ConstVecRef<S> params) {
  require_finite<S>(params);  // before the temporary file exists
  write_file_atomically(path, [&](std::ostream& out) { write_policy_as<S>(out, policy, params); });
}

template <typename S>
PolicyCheckpoint<S> load_policy(const std::string& path) {
  std::ifstream in = open_for_reading(path);
  PolicyCheckpoint<S> c = read_policy<S>(in, path);
  BinaryReader(in, path).expect_end();
  return c;
}

template <typename S>
Eigen::VectorX<S> load_policy_params(const std::string& path, const Policy& expected) {
  PolicyCheckpoint<S> c = load_policy<S>(path);
  const std::string mismatch = architecture_mismatch(c.options, expected.options());
  if (!mismatch.empty()) {
    throw std::runtime_error("cannot load '" + path + "': " + mismatch +
                             " (build the network from the file's options, or pick a file of this shape)");
  }
  return std::move(c.params);
}

#define SALSA_NN_INSTANTIATE_CHECKPOINT(S)                                            \
  template void write_policy_as<S>(std::ostream&, const Policy&, ConstVecRef<S>);     \
  template PolicyCheckpoint<S> read_policy<S>(std::istream&, const std::string&);     \
  template void save_policy_as<S>(const std::string&, const Policy&, ConstVecRef<S>); \
  template PolicyCheckpoint<S> load_policy<S>(const std::string&);                    \
  template Eigen::VectorX<S> load_policy_params<S>(const std::string&, const Policy&);

SALSA_NN_INSTANTIATE_CHECKPOINT(float)
SALSA_NN_INSTANTIATE_CHECKPOINT(double)

}  // namespace salsa
