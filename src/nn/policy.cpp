// GCC 12 reports false -Wmaybe-uninitialized warnings inside Eigen's AVX-512
// packet code (GCC bug 105593); they are not about this file.
#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "salsa/nn/policy.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include <Eigen/QR>

namespace salsa {

namespace {

// Standard normal draws from mt19937_64 by Box-Muller: the same numbers on
// every standard library (std::normal_distribution is implementation-defined).
class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed) : rng_(seed) {}
  // Next N(0, 1) draw.
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log(u1) finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// gain * a random (out x in) matrix with orthonormal rows or columns (QR of a
// Gaussian matrix, signs fixed by diag(R) as in Saxe et al. 2014).
Eigen::MatrixXd orthogonal(Eigen::Index out, Eigen::Index in, double gain, NormalStream& normal) {
  const Eigen::Index rows = std::max(out, in), cols = std::min(out, in);
  Eigen::MatrixXd a(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) a(i, j) = normal.next();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(rows, cols);
  const Eigen::MatrixXd r = qr.matrixQR().topRows(cols).triangularView<Eigen::Upper>();
  for (Eigen::Index j = 0; j < cols; ++j)
    if (r(j, j) < 0.0) q.col(j) = -q.col(j);
  if (out < in) q.transposeInPlace();
  return gain * q;
}

// Throws std::invalid_argument unless `actual` == `expected`, naming both.
void require_size(Eigen::Index actual, Eigen::Index expected, const char* what, const Policy& policy) {
  if (actual != expected) {
    std::ostringstream msg;
    msg << what << " has size " << actual << " but the policy " << policy.shape() << " needs " << expected;
    throw std::invalid_argument(msg.str());
  }
}

// The checks every entry point runs before any work (parameter length, batch shape).
template <typename S>
void check_inputs(const Policy& policy, ConstVecRef<S> params, ConstMatRef<S> obs,
                  const PolicyWorkspace<S>& ws) {
  require_size(params.size(), policy.num_params(), "parameter vector", policy);
  require_size(obs.rows(), policy.obs_size(), "observation (rows of the batch)", policy);
  if (!ws.fits(policy)) {
    throw std::invalid_argument("workspace was made for another network than " + policy.shape() +
                                ": build one with PolicyWorkspace(policy)");
  }
}

// Read-only matrix view of W in the flat vector.
template <typename S>
Eigen::Map<const Eigen::MatrixX<S>> weight_of(const S* p, const LayerSlices& s) {
  return Eigen::Map<const Eigen::MatrixX<S>>(p + s.weight, s.out, s.in);
}

// Read-only view of a vector of length s.out at `offset`.
template <typename S>
Eigen::Map<const Eigen::VectorX<S>> vector_at(const S* p, Eigen::Index offset, const LayerSlices& s) {
  return Eigen::Map<const Eigen::VectorX<S>>(p + offset, s.out);
}

// Linear -> LayerNorm -> LeakyReLU of hidden layer l on input x (in x n).
template <typename S>
void forward_hidden(const Policy& policy, const S* p, std::size_t l, ConstMatRef<S> x,
                    PolicyWorkspace<S>& ws) {
  const LayerSlices& s = policy.hidden()[l];
  const Eigen::Index n = x.cols();
  auto xhat = ws.xhat[l].leftCols(n);
  auto act = ws.act[l].leftCols(n);
  linear_forward<S>(weight_of(p, s), vector_at(p, s.bias, s), x, xhat);
  layer_norm_forward<S>(xhat, vector_at(p, s.gain, s), vector_at(p, s.shift, s),
                        static_cast<S>(policy.options().layer_norm_eps), ws.rstd[l].head(n), act);
  leaky_relu_forward<S>(act, static_cast<S>(policy.options().leaky_slope));
}

// Head Linear and squashings on input x (in x n).
template <typename S>
void forward_head(const Policy& policy, const S* p, ConstMatRef<S> x, PolicyWorkspace<S>& ws) {
  const LayerSlices& s = policy.head();
  const Eigen::Index n = x.cols(), a = policy.action_size();
  auto pre = ws.head_pre.leftCols(n);
  linear_forward<S>(weight_of(p, s), vector_at(p, s.bias, s), x, pre);
  squash_mean_forward<S>(policy.options(), pre.topRows(a), ws.mean.leftCols(n));
  squash_std_forward<S>(policy.options(), pre.bottomRows(a), ws.stddev.leftCols(n));
}

// Input of layer l (l == number of hidden layers: the head) for batch width n.
template <typename S>
ConstMatRef<S> input_of(std::size_t l, ConstMatRef<S> obs, const PolicyWorkspace<S>& ws) {
  if (l == 0) return obs;
  return ws.act[l - 1].leftCols(obs.cols());
}

// Where a Linear layer writes dL/dx (rows x n); rows 0 (the observation's
// gradient) gives an empty view, which linear_backward skips.
template <typename S>
Eigen::Block<Eigen::MatrixX<S>> input_gradient(PolicyWorkspace<S>& ws, Eigen::Index rows, Eigen::Index n) {
  return ws.grad_a.block(0, 0, rows, rows > 0 ? n : 0);
}

// Backward through hidden layer l: ws.grad_a holds dL/dh_l on entry and
// dL/dh_{l-1} on exit (unless l == 0); writes the layer's parameter gradient.
template <typename S>
void backward_hidden(const Policy& policy, const S* p, std::size_t l, ConstMatRef<S> obs,
                     PolicyWorkspace<S>& ws, S* g) {
  const LayerSlices& s = policy.hidden()[l];
  const Eigen::Index n = obs.cols();
  auto dh = ws.grad_a.topRows(s.out).leftCols(n);
  auto dz = ws.grad_b.topRows(s.out).leftCols(n);
  leaky_relu_backward<S>(ws.act[l].leftCols(n), static_cast<S>(policy.options().leaky_slope), dh);
  Eigen::Map<Eigen::VectorX<S>> dgain(g + s.gain, s.out), dshift(g + s.shift, s.out);
  layer_norm_backward<S>(dh, ws.xhat[l].leftCols(n), ws.rstd[l].head(n), vector_at(p, s.gain, s), dz, dgain,
                         dshift);
  Eigen::Map<Eigen::MatrixX<S>> dw(g + s.weight, s.out, s.in);
  Eigen::Map<Eigen::VectorX<S>> db(g + s.bias, s.out);
  linear_backward<S>(weight_of(p, s), input_of<S>(l, obs, ws), dz, dw, db,
                     input_gradient(ws, l > 0 ? s.in : 0, n));
}

}  // namespace

Policy::Policy(const PolicyOptions& options) : options_(options) {
  std::string error;
  if (!options_.is_valid(&error)) throw std::invalid_argument("invalid PolicyOptions: " + error);
  Eigen::Index offset = 0, in = options_.obs_size;
  for (const int h : options_.hidden_sizes) {
    LayerSlices s{in, h, offset, offset + h * in, offset + h * in + h, offset + h * in + 2 * h};
    hidden_.push_back(s);
    offset += h * in + 3 * h;
    in = h;
    max_width_ = std::max<Eigen::Index>(max_width_, h);
  }
  const Eigen::Index out = 2 * Eigen::Index{options_.action_size};
  head_ = LayerSlices{in, out, offset, offset + out * in, -1, -1};
  num_params_ = offset + out * in + out;
  max_width_ = std::max(max_width_, out);
}

std::string Policy::shape() const { return policy_shape(options_); }

std::string policy_shape(const PolicyOptions& options) {
  std::ostringstream out;
  out << options.obs_size << "-[";
  for (std::size_t i = 0; i < options.hidden_sizes.size(); ++i)
    out << (i ? "," : "") << options.hidden_sizes[i];
  out << "]-" << options.action_size << " (" << to_string(options.mean_squash) << " mean, "
      << to_string(options.std_squash) << " std)";
  return out.str();
}

template <typename S>
Eigen::VectorX<S> init_params(const Policy& policy, std::uint64_t seed) {
  NormalStream normal(seed);
  const PolicyOptions& o = policy.options();
  Eigen::VectorXd p = Eigen::VectorXd::Zero(policy.num_params());
  for (const LayerSlices& s : policy.hidden()) {
    Eigen::Map<Eigen::MatrixXd>(p.data() + s.weight, s.out, s.in) =
        orthogonal(s.out, s.in, o.hidden_init_gain, normal);
    p.segment(s.gain, s.out).setOnes();
  }
  const LayerSlices& h = policy.head();
  Eigen::Map<Eigen::MatrixXd>(p.data() + h.weight, h.out, h.in) =
      orthogonal(h.out, h.in, o.head_init_gain, normal);
  p.segment(h.bias + policy.action_size(), policy.action_size()).setConstant(unsquash_std(o, o.init_std));
  return p.cast<S>();
}

template <typename S>
PolicyWorkspace<S>::PolicyWorkspace(const Policy& policy, Eigen::Index capacity_) {
  for (const LayerSlices& s : policy.hidden()) widths_.push_back(s.out);
  widths_.push_back(policy.head().out);
  action_size_ = policy.action_size();
  xhat.resize(policy.hidden().size());
  rstd.resize(policy.hidden().size());
  act.resize(policy.hidden().size());
  reserve(std::max<Eigen::Index>(capacity_, 1));
}

template <typename S>
void PolicyWorkspace<S>::reserve(Eigen::Index batch_) {
  if (batch_ <= capacity) return;
  capacity = batch_;
  Eigen::Index widest = 1;
  for (std::size_t l = 0; l < xhat.size(); ++l) {
    xhat[l].resize(widths_[l], capacity);
    rstd[l].resize(capacity);
    act[l].resize(widths_[l], capacity);
    widest = std::max(widest, widths_[l]);
  }
  head_pre.resize(2 * action_size_, capacity);
  mean.resize(action_size_, capacity);
  stddev.resize(action_size_, capacity);
  log_prob.resize(capacity);
  d_head.resize(2 * action_size_, capacity);
  grad_a.resize(widest, capacity);
  grad_b.resize(widest, capacity);
}

template <typename S>
bool PolicyWorkspace<S>::fits(const Policy& policy) const {
  if (widths_.size() != policy.hidden().size() + 1) return false;
  for (std::size_t l = 0; l < policy.hidden().size(); ++l)
    if (widths_[l] != policy.hidden()[l].out) return false;
  return widths_.back() == policy.head().out && action_size_ == policy.action_size();
}

template <typename S>
void forward_policy_batch(const Policy& policy, ConstVecRef<S> params, ConstMatRef<S> obs,
                          PolicyWorkspace<S>& ws) {
  check_inputs<S>(policy, params, obs, ws);
  ws.reserve(obs.cols());
  ws.batch = obs.cols();
  const S* p = params.data();
  const std::size_t layers = policy.hidden().size();
  for (std::size_t l = 0; l < layers; ++l) forward_hidden<S>(policy, p, l, input_of<S>(l, obs, ws), ws);
  forward_head<S>(policy, p, input_of<S>(layers, obs, ws), ws);
}

template <typename S>
void forward_policy(const Policy& policy, ConstVecRef<S> params, ConstVecRef<S> obs, PolicyWorkspace<S>& ws) {
  forward_policy_batch<S>(policy, params, obs, ws);
}

template <typename S>
void mean_action(const Policy& policy, ConstVecRef<S> params, ConstVecRef<S> obs, PolicyWorkspace<S>& ws,
                 VecRef<S> action) {
  require_size(action.size(), policy.action_size(), "action vector", policy);
  forward_policy<S>(policy, params, obs, ws);
  action = ws.mean.col(0);
}

template <typename S>
void sample_action(const Policy& policy, ConstVecRef<S> params, ConstVecRef<S> obs, ConstVecRef<S> noise,
                   PolicyWorkspace<S>& ws, VecRef<S> action) {
  require_size(noise.size(), policy.action_size(), "noise vector", policy);
  require_size(action.size(), policy.action_size(), "action vector", policy);
  forward_policy<S>(policy, params, obs, ws);
  action = ws.mean.col(0) + ws.stddev.col(0).cwiseProduct(noise);
}

template <typename S>
void log_prob_batch(const Policy& policy, ConstVecRef<S> params, ConstMatRef<S> obs, ConstMatRef<S> actions,
                    PolicyWorkspace<S>& ws, VecRef<S> logp) {
  require_size(actions.rows(), policy.action_size(), "actions (rows of the batch)", policy);
  require_size(actions.cols(), obs.cols(), "actions (columns: one per observation)", policy);
  require_size(logp.size(), obs.cols(), "log-probability output", policy);
  forward_policy_batch<S>(policy, params, obs, ws);
  const Eigen::Index n = obs.cols();
  gaussian_log_prob<S>(ws.mean.leftCols(n), ws.stddev.leftCols(n), actions, ws.log_prob.head(n));
  logp = ws.log_prob.head(n);
}

template <typename S>
S log_prob(const Policy& policy, ConstVecRef<S> params, ConstVecRef<S> obs, ConstVecRef<S> action,
           PolicyWorkspace<S>& ws) {
  require_size(action.size(), policy.action_size(), "action vector", policy);
  forward_policy<S>(policy, params, obs, ws);
  gaussian_log_prob<S>(ws.mean.leftCols(1), ws.stddev.leftCols(1), action, ws.log_prob.head(1));
  return ws.log_prob(0);
}

template <typename S>
S policy_gradient(const Policy& policy, ConstVecRef<S> params, ConstMatRef<S> obs, ConstMatRef<S> actions,
                  ConstVecRef<S> weights, S entropy_coef, PolicyWorkspace<S>& ws, VecRef<S> grad) {
  forward_policy_batch<S>(policy, params, obs, ws);  // policy_backward checks the other sizes
  return policy_backward<S>(policy, params, obs, actions, weights, entropy_coef, ws, grad);
}

template <typename S>
S policy_backward(const Policy& policy, ConstVecRef<S> params, ConstMatRef<S> obs, ConstMatRef<S> actions,
                  ConstVecRef<S> weights, S entropy_coef, PolicyWorkspace<S>& ws, VecRef<S> grad) {
  require_size(actions.rows(), policy.action_size(), "actions (rows of the batch)", policy);
  require_size(actions.cols(), obs.cols(), "actions (columns: one per observation)", policy);
  require_size(weights.size(), obs.cols(), "weights (one per observation)", policy);
  require_size(grad.size(), policy.num_params(), "gradient vector", policy);
  const Eigen::Index n = obs.cols(), a = policy.action_size();
  auto mean = ws.mean.leftCols(n), stddev = ws.stddev.leftCols(n);
  auto dmean = ws.d_head.topRows(a).leftCols(n), dstd = ws.d_head.bottomRows(a).leftCols(n);
  const S objective = gaussian_backward<S>(mean, stddev, actions, weights, entropy_coef, dmean, dstd);
  squash_mean_backward<S>(policy.options(), mean, dmean);
  squash_std_backward<S>(policy.options(), ws.head_pre.bottomRows(a).leftCols(n), stddev, dstd);
  const LayerSlices& h = policy.head();
  const S* p = params.data();
  S* g = grad.data();
  Eigen::Map<Eigen::MatrixX<S>> dw(g + h.weight, h.out, h.in);
  Eigen::Map<Eigen::VectorX<S>> db(g + h.bias, h.out);
  const std::size_t layers = policy.hidden().size();
  linear_backward<S>(weight_of(p, h), input_of<S>(layers, obs, ws), ws.d_head.leftCols(n), dw, db,
                     input_gradient(ws, layers > 0 ? h.in : 0, n));
  for (std::size_t l = layers; l-- > 0;) backward_hidden<S>(policy, p, l, obs, ws, g);
  return objective;
}

#define SALSA_NN_INSTANTIATE_POLICY(S)                                                                       \
  template Eigen::VectorX<S> init_params<S>(const Policy&, std::uint64_t);                                   \
  template struct PolicyWorkspace<S>;                                                                        \
  template void forward_policy<S>(const Policy&, ConstVecRef<S>, ConstVecRef<S>, PolicyWorkspace<S>&);       \
  template void forward_policy_batch<S>(const Policy&, ConstVecRef<S>, ConstMatRef<S>, PolicyWorkspace<S>&); \
  template void mean_action<S>(const Policy&, ConstVecRef<S>, ConstVecRef<S>, PolicyWorkspace<S>&,           \
                               VecRef<S>);                                                                   \
  template void sample_action<S>(const Policy&, ConstVecRef<S>, ConstVecRef<S>, ConstVecRef<S>,              \
                                 PolicyWorkspace<S>&, VecRef<S>);                                            \
  template S log_prob<S>(const Policy&, ConstVecRef<S>, ConstVecRef<S>, ConstVecRef<S>,                      \
                         PolicyWorkspace<S>&);                                                               \
  template void log_prob_batch<S>(const Policy&, ConstVecRef<S>, ConstMatRef<S>, ConstMatRef<S>,             \
                                  PolicyWorkspace<S>&, VecRef<S>);                                           \
  template S policy_gradient<S>(const Policy&, ConstVecRef<S>, ConstMatRef<S>, ConstMatRef<S>,               \
                                ConstVecRef<S>, S, PolicyWorkspace<S>&, VecRef<S>);                          \
  template S policy_backward<S>(const Policy&, ConstVecRef<S>, ConstMatRef<S>, ConstMatRef<S>,               \
                                ConstVecRef<S>, S, PolicyWorkspace<S>&, VecRef<S>);

SALSA_NN_INSTANTIATE_POLICY(float)
SALSA_NN_INSTANTIATE_POLICY(double)

}  // namespace salsa
