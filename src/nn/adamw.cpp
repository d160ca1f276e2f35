#include "salsa/nn/adamw.hpp"

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "salsa/core/binary_io.hpp"
#include "salsa/core/validate.hpp"

namespace salsa {

namespace {

constexpr char kMagic[8] = {'S', 'A', 'L', 'S', 'A', 'A', 'D', 'W'};

// Throws std::invalid_argument with is_valid's message.
void require_valid(const AdamWOptions& options) {
  std::string error;
  if (!options.is_valid(&error)) throw std::invalid_argument("invalid AdamWOptions: " + error);
}

}  // namespace

bool AdamWOptions::is_valid(std::string* error) const {
  SALSA_OPTION_GT(AdamWOptions, lr, 0.0);
  SALSA_OPTION_GE(AdamWOptions, beta1, 0.0);
  if (!(beta1 < 1.0)) return detail::option_fails(error, "AdamWOptions::beta1", beta1, "< 1");
  SALSA_OPTION_GE(AdamWOptions, beta2, 0.0);
  if (!(beta2 < 1.0)) return detail::option_fails(error, "AdamWOptions::beta2", beta2, "< 1");
  SALSA_OPTION_GT(AdamWOptions, eps, 0.0);
  SALSA_OPTION_GE(AdamWOptions, weight_decay, 0.0);
  const double decay_per_step = lr * weight_decay;
  if (!(decay_per_step < 1.0) && lr > 1.0)  // an absurd lr: name it, not the decay
    return detail::option_fails(error, "AdamWOptions::lr", lr,
                                "< 1 / weight_decay (lr * weight_decay is the per-step shrink factor); "
                                "lower lr");
  if (!(decay_per_step < 1.0)) {
    return detail::option_fails(error, "AdamWOptions::weight_decay", weight_decay,
                                "< 1 / lr (lr * weight_decay is the per-step shrink factor)");
  }
  return true;
}

template <typename S>
AdamW<S>::AdamW(const AdamWOptions& options, Eigen::Index num_params) : options_(options) {
  require_valid(options_);
  if (num_params < 0) throw std::invalid_argument("AdamW: negative parameter count");
  state_.m = Eigen::VectorX<S>::Zero(num_params);
  state_.v = Eigen::VectorX<S>::Zero(num_params);
}

template <typename S>
AdamW<S>::AdamW(const AdamWOptions& options, AdamWState<S> state)
    : options_(options), state_(std::move(state)) {
  require_valid(options_);
  if (state_.m.size() != state_.v.size() || state_.steps < 0) {
    throw std::invalid_argument("AdamW: inconsistent state (m has " + std::to_string(state_.m.size()) +
                                " entries, v " + std::to_string(state_.v.size()) + ", steps " +
                                std::to_string(state_.steps) + ")");
  }
}

template <typename S>
void AdamW<S>::step(VecRef<S> params, ConstVecRef<S> grad) {
  step(params, grad, options_.lr);
}

template <typename S>
void AdamW<S>::step(VecRef<S> params, ConstVecRef<S> grad, double lr) {
  const Eigen::Index n = state_.m.size();
  if (params.size() != n || grad.size() != n) {
    throw std::invalid_argument("AdamW::step: params has " + std::to_string(params.size()) +
                                " entries and grad " + std::to_string(grad.size()) +
                                ", the optimiser was made for " + std::to_string(n));
  }
  if (!grad.allFinite()) {
    Eigen::Index bad = 0;
    while (std::isfinite(static_cast<double>(grad(bad)))) ++bad;
    std::ostringstream msg;
    msg << "AdamW::step: gradient entry " << bad << " is " << grad(bad)
        << " (NaN in training: lower AdamWOptions::lr or check the rewards); parameters unchanged";
    throw std::runtime_error(msg.str());
  }
  AdamWOptions o = options_;
  o.lr = lr;
  state_.steps += 1;
  const double t = static_cast<double>(state_.steps);
  const S step_size = static_cast<S>(o.lr / (1.0 - std::pow(o.beta1, t)));
  const S inv_sqrt_bc2 = static_cast<S>(1.0 / std::sqrt(1.0 - std::pow(o.beta2, t)));
  const S b1 = static_cast<S>(o.beta1), b2 = static_cast<S>(o.beta2);
  const S sign = o.maximize ? S(-1) : S(1);
  params *= static_cast<S>(1.0 - o.lr * o.weight_decay);
  state_.m = b1 * state_.m + ((S(1) - b1) * sign) * grad;
  state_.v = b2 * state_.v + (S(1) - b2) * grad.cwiseAbs2();
  params.array() -=
      step_size * state_.m.array() / (state_.v.array().sqrt() * inv_sqrt_bc2 + static_cast<S>(o.eps));
}

template <typename S>
void write_adamw(std::ostream& out, const AdamW<S>& optimiser) {
  const AdamWOptions& o = optimiser.options();
  const AdamWState<S>& s = optimiser.state();
  BinaryWriter w(out);
  w.write_bytes(kMagic, sizeof kMagic);
  w.write_u32(kAdamWFileVersion);
  w.write_u32(sizeof(S));
  for (const double v : {o.lr, o.beta1, o.beta2, o.eps, o.weight_decay}) w.write_f64(v);
  w.write_u32(o.maximize ? 1u : 0u);
  w.write_u64(static_cast<std::uint64_t>(s.steps));
  w.write_u64(static_cast<std::uint64_t>(s.m.size()));
  w.write_bytes(s.m.data(), static_cast<std::size_t>(s.m.size()) * sizeof(S));
  w.write_bytes(s.v.data(), static_cast<std::size_t>(s.v.size()) * sizeof(S));
  w.write_checksum();
}

template <typename S>
AdamW<S> read_adamw(std::istream& in, const std::string& source) {
  BinaryReader r(in, source);
  char magic[8];
  r.read_bytes(magic, sizeof magic, "header");
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw std::runtime_error("'" + source + "' is not a salsa AdamW state file (no SALSAADW magic)");
  const std::uint32_t version = r.read_u32("header");
  if (version != kAdamWFileVersion) {
    throw std::runtime_error("'" + source + "' has AdamW format version " + std::to_string(version) +
                             "; this build reads version " + std::to_string(kAdamWFileVersion));
  }
  const std::uint32_t scalar = r.read_u32("header");
  if (scalar != sizeof(S)) {
    throw std::runtime_error("'" + source + "' holds " + std::to_string(scalar) +
                             "-byte moments but this optimiser uses " + std::to_string(sizeof(S)) +
                             "-byte scalars: resume with the same scalar type");
  }
  AdamWOptions o;
  for (double* v : {&o.lr, &o.beta1, &o.beta2, &o.eps, &o.weight_decay}) *v = r.read_f64("header");
  const std::uint32_t maximize = r.read_u32("header");
  if (maximize > 1) r.fail_corrupt("maximize flag " + std::to_string(maximize) + " is neither 0 nor 1");
  o.maximize = maximize == 1;
  std::string error;
  if (!o.is_valid(&error)) r.fail_corrupt("invalid options in the header: " + error);
  AdamWState<S> s;
  s.steps = static_cast<std::int64_t>(r.read_u64("header"));
  const std::uint64_t n = r.read_u64("header");
  if ((s.steps < 0) || n > (1ull << 32)) r.fail_corrupt("implausible step count or size in the header");
  s.m.resize(static_cast<Eigen::Index>(n));
  s.v.resize(static_cast<Eigen::Index>(n));
  r.read_bytes(s.m.data(), n * sizeof(S), "first moments");
  r.read_bytes(s.v.data(), n * sizeof(S), "second moments");
  r.verify_checksum();
  return AdamW<S>(o, std::move(s));
}

template <typename S>
void save_adamw(const std::string& path, const AdamW<S>& optimiser) {
  write_file_atomically(path, [&](std::ostream& out) { write_adamw<S>(out, optimiser); });
}

template <typename S>
AdamW<S> load_adamw(const std::string& path) {
  std::ifstream in = open_for_reading(path);
  AdamW<S> optimiser = read_adamw<S>(in, path);
  BinaryReader(in, path).expect_end();
  return optimiser;
}

#define SALSA_NN_INSTANTIATE_ADAMW(S)                                 \
  template class AdamW<S>;                                            \
  template void write_adamw<S>(std::ostream&, const AdamW<S>&);       \
  template AdamW<S> read_adamw<S>(std::istream&, const std::string&); \
  template void save_adamw<S>(const std::string&, const AdamW<S>&);   \
  template AdamW<S> load_adamw<S>(const std::string&);

SALSA_NN_INSTANTIATE_ADAMW(float)
SALSA_NN_INSTANTIATE_ADAMW(double)

}  // namespace salsa
