// The layer kinds of the policy, forward and backward, on batches stored one
// sample per column: Linear, LayerNorm, LeakyReLU, head squashings, the
// diagonal Gaussian. Instantiated for float and double (src/nn/layers.cpp).
#pragma once

#include <type_traits>

#include <Eigen/Core>

#include "salsa/nn/options.hpp"

namespace salsa {

// Eigen views used by the nn layer. S is never deduced from them (type_identity):
// it comes from a workspace argument or is given explicitly (`linear_forward<double>`).
template <typename S>
using MatRef = Eigen::Ref<typename std::type_identity<Eigen::MatrixX<S>>::type>;
template <typename S>
using ConstMatRef = Eigen::Ref<const typename std::type_identity<Eigen::MatrixX<S>>::type>;
template <typename S>
using VecRef = Eigen::Ref<typename std::type_identity<Eigen::VectorX<S>>::type>;
template <typename S>
using ConstVecRef = Eigen::Ref<const typename std::type_identity<Eigen::VectorX<S>>::type>;

// ---- Linear: Z = W X + b ---------------------------------------------------

// Z (out x n) = W (out x in) X (in x n) + b (out) broadcast over columns.
template <typename S>
void linear_forward(ConstMatRef<S> w, ConstVecRef<S> b, ConstMatRef<S> x, MatRef<S> z);

// dW = dZ X^T, db = row sums of dZ (both overwritten); dX = W^T dZ unless dx
// has no columns (first layer: the observation needs no gradient).
template <typename S>
void linear_backward(ConstMatRef<S> w, ConstMatRef<S> x, ConstMatRef<S> dz, MatRef<S> dw, VecRef<S> db,
                     MatRef<S> dx);

// ---- LayerNorm over the features of each column ---------------------------

// In place: z (out x n) becomes xhat = (z - mean) * rstd per column, with
// rstd(n) = 1 / sqrt(biased variance + eps); then y = gain .* xhat + shift.
template <typename S>
void layer_norm_forward(MatRef<S> z_to_xhat, ConstVecRef<S> gain, ConstVecRef<S> shift, S eps, VecRef<S> rstd,
                        MatRef<S> y);

// From dy: dz = rstd * (g - mean(g) - xhat * mean(g .* xhat)) with g = gain .* dy
// per column; dgain = row sums of dy .* xhat, dshift = row sums of dy (overwritten).
template <typename S>
void layer_norm_backward(ConstMatRef<S> dy, ConstMatRef<S> xhat, ConstVecRef<S> rstd, ConstVecRef<S> gain,
                         MatRef<S> dz, VecRef<S> dgain, VecRef<S> dshift);

// ---- LeakyReLU -------------------------------------------------------------

// In place: y becomes h = y if y > 0, slope * y otherwise.
template <typename S>
void leaky_relu_forward(MatRef<S> y_to_h, S slope);

// In place: dh becomes dy = dh * (h > 0 ? 1 : slope). Uses the output h, which
// has the sign of y because slope is in [0, 1].
template <typename S>
void leaky_relu_backward(ConstMatRef<S> h, S slope, MatRef<S> dh_to_dy);

// ---- Head squashings -------------------------------------------------------

// mean = tanh(pre) or pre (options.mean_squash).
template <typename S>
void squash_mean_forward(const PolicyOptions& options, ConstMatRef<S> pre, MatRef<S> mean);

// In place: dmean becomes dpre (uses the squashed mean: tanh' = 1 - mean^2).
template <typename S>
void squash_mean_backward(const PolicyOptions& options, ConstMatRef<S> mean, MatRef<S> dmean_to_dpre);

// std = softplus(pre) + min_std or exp(clamp(pre, log_std_min, log_std_max)).
template <typename S>
void squash_std_forward(const PolicyOptions& options, ConstMatRef<S> pre, MatRef<S> std);

// In place: dstd becomes dpre (softplus' = sigmoid; exp_clamped: std inside, 0 outside).
template <typename S>
void squash_std_backward(const PolicyOptions& options, ConstMatRef<S> pre, ConstMatRef<S> std,
                         MatRef<S> dstd_to_dpre);

// Pre-activation whose squashed std is `std` (the head's std bias at init).
double unsquash_std(const PolicyOptions& options, double std);

// ---- Diagonal Gaussian -----------------------------------------------------

// logp(i) = sum_j log N(actions(j, i); mean(j, i), std(j, i)^2), one entry per column.
template <typename S>
void gaussian_log_prob(ConstMatRef<S> mean, ConstMatRef<S> std, ConstMatRef<S> actions, VecRef<S> logp);

// Entropy of one column's Gaussian: sum_j (0.5 log(2 pi e) + log std(j)).
template <typename S>
S gaussian_entropy(ConstVecRef<S> std);

// Gradient of J = sum_i w_i logp_i + entropy_coef * sum_i entropy_i with respect
// to mean and std (overwritten, A x n); returns J.
template <typename S>
S gaussian_backward(ConstMatRef<S> mean, ConstMatRef<S> std, ConstMatRef<S> actions, ConstVecRef<S> weights,
                    S entropy_coef, MatRef<S> dmean, MatRef<S> dstd);

}  // namespace salsa
