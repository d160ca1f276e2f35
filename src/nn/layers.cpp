// GCC 12 reports false -Wmaybe-uninitialized warnings inside Eigen's AVX-512
// packet code (GCC bug 105593); they are not about this file.
#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "salsa/nn/layers.hpp"

#include <cmath>
#include <numbers>

namespace salsa {

template <typename S>
void linear_forward(ConstMatRef<S> w, ConstVecRef<S> b, ConstMatRef<S> x, MatRef<S> z) {
  z.colwise() = b;  // then accumulate: saves Eigen's zero fill and a second pass
  z.noalias() += w * x;
}

template <typename S>
void linear_backward(ConstMatRef<S> w, ConstMatRef<S> x, ConstMatRef<S> dz, MatRef<S> dw, VecRef<S> db,
                     MatRef<S> dx) {
  if (dz.cols() == 1) {
    dw.noalias() = dz.col(0) * x.col(0).transpose();  // outer product, not a depth-1 GEMM
  } else {
    dw.noalias() = dz * x.transpose();
  }
  db.setZero();
  for (Eigen::Index i = 0; i < dz.cols(); ++i) db += dz.col(i);
  if (dx.cols() > 0) dx.noalias() = w.transpose() * dz;
}

template <typename S>
void layer_norm_forward(MatRef<S> z_to_xhat, ConstVecRef<S> gain, ConstVecRef<S> shift, S eps, VecRef<S> rstd,
                        MatRef<S> y) {
  const S inv_width = S(1) / static_cast<S>(z_to_xhat.rows());
  for (Eigen::Index i = 0; i < z_to_xhat.cols(); ++i) {
    auto c = z_to_xhat.col(i);
    c.array() -= c.sum() * inv_width;
    const S r = S(1) / std::sqrt(c.squaredNorm() * inv_width + eps);
    c *= r;
    rstd(i) = r;
    y.col(i) = gain.cwiseProduct(c) + shift;
  }
}

template <typename S>
void layer_norm_backward(ConstMatRef<S> dy, ConstMatRef<S> xhat, ConstVecRef<S> rstd, ConstVecRef<S> gain,
                         MatRef<S> dz, VecRef<S> dgain, VecRef<S> dshift) {
  const S inv_width = S(1) / static_cast<S>(dy.rows());
  dgain.setZero();
  dshift.setZero();
  for (Eigen::Index i = 0; i < dy.cols(); ++i) {
    const auto d = dy.col(i).array();
    const auto xh = xhat.col(i).array();
    const S mean_g = (gain.array() * d).sum() * inv_width;
    const S mean_gx = (gain.array() * d * xh).sum() * inv_width;
    dz.col(i) = (rstd(i) * (gain.array() * d - mean_g - xh * mean_gx)).matrix();
    dgain.array() += d * xh;
    dshift.array() += d;
  }
}

template <typename S>
void leaky_relu_forward(MatRef<S> y_to_h, S slope) {
  // max(y, slope * y) is y for y > 0 and slope * y otherwise, because 0 <= slope <= 1.
  y_to_h = y_to_h.array().max(slope * y_to_h.array()).matrix();
}

template <typename S>
void leaky_relu_backward(ConstMatRef<S> h, S slope, MatRef<S> dh_to_dy) {
  // A plain loop over contiguous columns, which the compiler vectorises with a blend: Eigen
  // 3.4's select() is scalar and branches on signs that are random, which cost 9.5 % of a
  // training run's time (perf). The blend needs -fno-trapping-math (CMakeLists.txt: this
  // file only), so that slope * d may be computed in every lane. The values are the
  // select's, bit for bit; only floating-point exception flags, which nothing reads, differ.
  // h and dh_to_dy never overlap (__restrict): policy_backward passes activations and gradients.
  for (Eigen::Index j = 0; j < h.cols(); ++j) {
    const S* __restrict hj = h.col(j).data();
    S* __restrict dj = dh_to_dy.col(j).data();
    for (Eigen::Index i = 0; i < h.rows(); ++i) {
      const S d = dj[i];
      dj[i] = hj[i] > S(0) ? d : slope * d;
    }
  }
}

template <typename S>
void squash_mean_forward(const PolicyOptions& options, ConstMatRef<S> pre, MatRef<S> mean) {
  if (options.mean_squash == MeanSquash::tanh) {
    mean = pre.array().tanh().matrix();
  } else {
    mean = pre;
  }
}

template <typename S>
void squash_mean_backward(const PolicyOptions& options, ConstMatRef<S> mean, MatRef<S> dmean_to_dpre) {
  if (options.mean_squash == MeanSquash::tanh) {
    dmean_to_dpre.array() *= S(1) - mean.array().square();
  }
}

template <typename S>
void squash_std_forward(const PolicyOptions& options, ConstMatRef<S> pre, MatRef<S> std) {
  if (options.std_squash == StdSquash::softplus) {
    // softplus(x) = max(x, 0) + log1p(exp(-|x|)): no overflow for large |x|.
    std = (pre.array().max(S(0)) + (-pre.array().abs()).exp().log1p() + static_cast<S>(options.min_std))
              .matrix();
  } else {
    const S lo = static_cast<S>(options.log_std_min), hi = static_cast<S>(options.log_std_max);
    std = pre.array().max(lo).min(hi).exp().matrix();
  }
}

template <typename S>
void squash_std_backward(const PolicyOptions& options, ConstMatRef<S> pre, ConstMatRef<S> std,
                         MatRef<S> dstd_to_dpre) {
  if (options.std_squash == StdSquash::softplus) {
    dstd_to_dpre.array() /= S(1) + (-pre.array()).exp();  // * sigmoid(pre)
  } else {
    const S lo = static_cast<S>(options.log_std_min), hi = static_cast<S>(options.log_std_max);
    const auto inside = pre.array() > lo && pre.array() < hi;
    dstd_to_dpre = inside.select(dstd_to_dpre.array() * std.array(), S(0)).matrix();
  }
}

double unsquash_std(const PolicyOptions& options, double std) {
  if (options.std_squash == StdSquash::exp_clamped) return std::log(std);
  const double s = std - options.min_std;  // inverse softplus: log(expm1(s)), stable for large s
  return s > 30.0 ? s : std::log(std::expm1(s));
}

template <typename S>
void gaussian_log_prob(ConstMatRef<S> mean, ConstMatRef<S> std, ConstMatRef<S> actions, VecRef<S> logp) {
  const S half_log_2pi = static_cast<S>(0.5 * std::log(2.0 * std::numbers::pi));
  for (Eigen::Index i = 0; i < mean.cols(); ++i) {
    const auto z = (actions.col(i) - mean.col(i)).array() / std.col(i).array();
    logp(i) = -S(0.5) * z.square().sum() - std.col(i).array().log().sum() -
              static_cast<S>(mean.rows()) * half_log_2pi;
  }
}

template <typename S>
S gaussian_entropy(ConstVecRef<S> std) {
  const S half_log_2pi_e = static_cast<S>(0.5 * std::log(2.0 * std::numbers::pi * std::numbers::e));
  return static_cast<S>(std.size()) * half_log_2pi_e + std.array().log().sum();
}

template <typename S>
S gaussian_backward(ConstMatRef<S> mean, ConstMatRef<S> std, ConstMatRef<S> actions, ConstVecRef<S> weights,
                    S entropy_coef, MatRef<S> dmean, MatRef<S> dstd) {
  const double half_log_2pi = 0.5 * std::log(2.0 * std::numbers::pi);
  const double half_log_2pi_e = 0.5 * std::log(2.0 * std::numbers::pi * std::numbers::e);
  const double a = static_cast<double>(mean.rows());
  double objective = 0.0;  // accumulated in double: batches of thousands of samples
  for (Eigen::Index i = 0; i < mean.cols(); ++i) {
    const auto inv = std.col(i).array().inverse();
    const auto z = (actions.col(i) - mean.col(i)).array() * inv;
    const double sum_log_std = static_cast<double>(std.col(i).array().log().sum());
    const double logp = -0.5 * static_cast<double>(z.square().sum()) - sum_log_std - a * half_log_2pi;
    const double entropy = a * half_log_2pi_e + sum_log_std;
    objective += static_cast<double>(weights(i)) * logp + static_cast<double>(entropy_coef) * entropy;
    const S w = weights(i);
    dmean.col(i) = (w * z * inv).matrix();
    dstd.col(i) = ((w * (z.square() - S(1)) + entropy_coef) * inv).matrix();
  }
  return static_cast<S>(objective);
}

#define SALSA_NN_INSTANTIATE_LAYERS(S)                                                                     \
  template void linear_forward<S>(ConstMatRef<S>, ConstVecRef<S>, ConstMatRef<S>, MatRef<S>);              \
  template void linear_backward<S>(ConstMatRef<S>, ConstMatRef<S>, ConstMatRef<S>, MatRef<S>, VecRef<S>,   \
                                   MatRef<S>);                                                             \
  template void layer_norm_forward<S>(MatRef<S>, ConstVecRef<S>, ConstVecRef<S>, S, VecRef<S>, MatRef<S>); \
  template void layer_norm_backward<S>(ConstMatRef<S>, ConstMatRef<S>, ConstVecRef<S>, ConstVecRef<S>,     \
                                       MatRef<S>, VecRef<S>, VecRef<S>);                                   \
  template void leaky_relu_forward<S>(MatRef<S>, S);                                                       \
  template void leaky_relu_backward<S>(ConstMatRef<S>, S, MatRef<S>);                                      \
  template void squash_mean_forward<S>(const PolicyOptions&, ConstMatRef<S>, MatRef<S>);                   \
  template void squash_mean_backward<S>(const PolicyOptions&, ConstMatRef<S>, MatRef<S>);                  \
  template void squash_std_forward<S>(const PolicyOptions&, ConstMatRef<S>, MatRef<S>);                    \
  template void squash_std_backward<S>(const PolicyOptions&, ConstMatRef<S>, ConstMatRef<S>, MatRef<S>);   \
  template void gaussian_log_prob<S>(ConstMatRef<S>, ConstMatRef<S>, ConstMatRef<S>, VecRef<S>);           \
  template S gaussian_entropy<S>(ConstVecRef<S>);                                                          \
  template S gaussian_backward<S>(ConstMatRef<S>, ConstMatRef<S>, ConstMatRef<S>, ConstVecRef<S>, S,       \
                                  MatRef<S>, MatRef<S>);

SALSA_NN_INSTANTIATE_LAYERS(float)
SALSA_NN_INSTANTIATE_LAYERS(double)

}  // namespace salsa
