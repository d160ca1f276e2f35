// Finite-difference checks of every layer kind, in double precision.
#include "salsa/nn/layers.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

using namespace salsa;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

constexpr double kStep = 1e-6;  // central-difference step

// A matrix of uniform draws in [-scale, scale] from a seeded generator.
MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = u(rng);
  return m;
}

// Central difference of f at x along every coordinate (x is restored).
MatrixXd numeric_gradient(MatrixXd& x, const std::function<double()>& f) {
  MatrixXd g(x.rows(), x.cols());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double saved = x.data()[i];
    x.data()[i] = saved + kStep;
    const double up = f();
    x.data()[i] = saved - kStep;
    const double down = f();
    x.data()[i] = saved;
    g.data()[i] = (up - down) / (2 * kStep);
  }
  return g;
}

// |analytic - numeric| <= 1e-7 + 1e-6 |numeric| everywhere, with a message.
void check_gradient(const MatrixXd& analytic, const MatrixXd& numeric, const char* what) {
  REQUIRE(analytic.rows() == numeric.rows());
  REQUIRE(analytic.cols() == numeric.cols());
  const double err = ((analytic - numeric).array().abs() / (1e-7 + 1e-6 * numeric.array().abs())).maxCoeff();
  INFO(what << ": worst error / tolerance = " << err << "\nanalytic\n"
            << analytic << "\nnumeric\n"
            << numeric);
  CHECK(err <= 1.0);
}

// sum(r .* m): the scalar loss whose gradient with respect to m is r.
double weighted_sum(const MatrixXd& r, const MatrixXd& m) { return (r.array() * m.array()).sum(); }

}  // namespace

TEST_CASE("Linear forward is W X + b and its backward matches finite differences") {
  std::mt19937_64 rng(1);
  MatrixXd w = random_matrix(4, 3, rng), b = random_matrix(4, 1, rng), x = random_matrix(3, 5, rng);
  const MatrixXd r = random_matrix(4, 5, rng);
  MatrixXd z(4, 5);
  const auto loss = [&] {
    linear_forward<double>(w, b.col(0), x, z);
    return weighted_sum(r, z);
  };
  loss();
  CHECK((z - ((w * x).colwise() + b.col(0))).norm() < 1e-14);
  MatrixXd dw(4, 3), dx(3, 5);
  VectorXd db(4);
  linear_backward<double>(w, x, r, dw, db, dx);
  check_gradient(dw, numeric_gradient(w, loss), "dW");
  check_gradient(db, numeric_gradient(b, loss), "db");
  check_gradient(dx, numeric_gradient(x, loss), "dX");
  MatrixXd none(3, 0);  // no input gradient asked: dx untouched
  linear_backward<double>(w, x, r, dw, db, none);
  CHECK(none.cols() == 0);
}

TEST_CASE("LayerNorm normalises each column and its backward matches finite differences") {
  std::mt19937_64 rng(2);
  MatrixXd z = random_matrix(6, 4, rng, 2.0);
  MatrixXd gain = random_matrix(6, 1, rng).array() + 1.0, shift = random_matrix(6, 1, rng);
  const MatrixXd r = random_matrix(6, 4, rng);
  const double eps = 1e-5;
  MatrixXd xhat(6, 4), y(6, 4);
  VectorXd rstd(4);
  const auto loss = [&] {
    xhat = z;
    layer_norm_forward<double>(xhat, gain.col(0), shift.col(0), eps, rstd, y);
    return weighted_sum(r, y);
  };
  loss();
  for (Eigen::Index i = 0; i < 4; ++i) {
    CHECK(std::abs(xhat.col(i).mean()) < 1e-12);
    const double var = (z.col(i).array() - z.col(i).mean()).square().mean();
    CHECK(xhat.col(i).squaredNorm() / 6 == doctest::Approx(var / (var + eps)).epsilon(1e-12));
    CHECK(rstd(i) == doctest::Approx(1.0 / std::sqrt(var + eps)).epsilon(1e-12));
  }
  CHECK((y - ((xhat.array().colwise() * gain.col(0).array()).colwise() + shift.col(0).array()).matrix())
            .norm() < 1e-13);
  MatrixXd dz(6, 4);
  VectorXd dgain(6), dshift(6);
  layer_norm_backward<double>(r, xhat, rstd, gain.col(0), dz, dgain, dshift);
  check_gradient(dz, numeric_gradient(z, loss), "dZ");
  check_gradient(dgain, numeric_gradient(gain, loss), "dgain");
  check_gradient(dshift, numeric_gradient(shift, loss), "dshift");
}

TEST_CASE("LeakyReLU forward and backward match finite differences for several slopes") {
  for (const double slope : {0.0, 0.01, 0.3, 1.0}) {
    CAPTURE(slope);
    std::mt19937_64 rng(3);
    MatrixXd y = random_matrix(5, 4, rng);
    y = (y.array().abs() < 0.05).select(0.5, y);  // no point near the kink
    const MatrixXd r = random_matrix(5, 4, rng);
    MatrixXd h(5, 4);
    const auto loss = [&] {
      h = y;
      leaky_relu_forward<double>(h, slope);
      return weighted_sum(r, h);
    };
    loss();
    for (Eigen::Index i = 0; i < y.size(); ++i)
      CHECK(h.data()[i] == (y.data()[i] > 0 ? y.data()[i] : slope * y.data()[i]));
    MatrixXd dy = r;
    leaky_relu_backward<double>(h, slope, dy);
    check_gradient(dy, numeric_gradient(y, loss), "dY");
  }
}

TEST_CASE("leaky_relu_backward on a strided float block: bit for bit the select, the rest untouched") {
  // The backward pass is a plain loop over columns (vectorised); a block of a larger matrix has an
  // outer stride, 37 rows leave a remainder after the vector lanes, and h = 0 takes the slope.
  std::mt19937_64 rng(11);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  Eigen::MatrixXf h_all(40, 9), d_all(40, 9);
  for (Eigen::Index i = 0; i < h_all.size(); ++i) {
    h_all.data()[i] = normal(rng);
    d_all.data()[i] = normal(rng);
  }
  h_all(3, 2) = 0.0f;
  h_all(4, 2) = -0.0f;
  const float slope = 0.01f;
  const Eigen::MatrixXf d_before = d_all;
  leaky_relu_backward<float>(h_all.block(2, 1, 37, 7), slope, d_all.block(2, 1, 37, 7));
  for (Eigen::Index j = 0; j < 9; ++j)
    for (Eigen::Index i = 0; i < 40; ++i) {
      const bool inside = i >= 2 && i < 39 && j >= 1 && j < 8;
      const float expected =
          !inside ? d_before(i, j) : (h_all(i, j) > 0.0f ? d_before(i, j) : slope * d_before(i, j));
      CHECK(d_all(i, j) == expected);
    }
}

TEST_CASE("mean squashings (tanh, linear) match finite differences") {
  for (const MeanSquash kind : {MeanSquash::tanh, MeanSquash::linear}) {
    CAPTURE(to_string(kind));
    PolicyOptions o;
    o.mean_squash = kind;
    std::mt19937_64 rng(4);
    MatrixXd pre = random_matrix(2, 6, rng, 3.0);
    const MatrixXd r = random_matrix(2, 6, rng);
    MatrixXd mean(2, 6);
    const auto loss = [&] {
      squash_mean_forward<double>(o, pre, mean);
      return weighted_sum(r, mean);
    };
    loss();
    const MatrixXd expected = kind == MeanSquash::tanh ? MatrixXd(pre.array().tanh()) : pre;
    CHECK((mean - expected).norm() < 1e-14);
    MatrixXd dpre = r;
    squash_mean_backward<double>(o, mean, dpre);
    check_gradient(dpre, numeric_gradient(pre, loss), "dpre");
  }
}

TEST_CASE("std squashings (softplus + min_std, exp of clamped log std) match finite differences") {
  for (const StdSquash kind : {StdSquash::softplus, StdSquash::exp_clamped}) {
    CAPTURE(to_string(kind));
    PolicyOptions o;
    o.std_squash = kind;
    o.min_std = 0.02;
    o.log_std_min = -2.0;
    o.log_std_max = 1.0;
    // Both sides of the clamp, none near its kinks; large |x| exercises softplus' stable form.
    MatrixXd pre(2, 5);
    pre << -3.0, -1.5, 0.0, 0.7, 2.5, -40.0, -0.3, 0.4, 30.0, -2.6;
    const MatrixXd r = MatrixXd::Constant(2, 5, 1.0) + 0.1 * MatrixXd::Identity(2, 5);
    MatrixXd std(2, 5);
    const auto loss = [&] {
      squash_std_forward<double>(o, pre, std);
      return weighted_sum(r, std);
    };
    loss();
    for (Eigen::Index i = 0; i < pre.size(); ++i) {
      const double x = pre.data()[i];
      const double expected =
          kind == StdSquash::softplus ? std::log1p(std::exp(x)) + 0.02 : std::exp(std::clamp(x, -2.0, 1.0));
      CHECK(std.data()[i] == doctest::Approx(expected).epsilon(1e-14));
    }
    MatrixXd dpre = r;
    squash_std_backward<double>(o, pre, std, dpre);
    check_gradient(dpre, numeric_gradient(pre, loss), "dpre");
    CHECK(std::isfinite(dpre.sum()));
  }
}

TEST_CASE("unsquash_std inverts both std squashings") {
  for (const StdSquash kind : {StdSquash::softplus, StdSquash::exp_clamped}) {
    PolicyOptions o;
    o.std_squash = kind;
    for (const double s : {0.05, 0.55, 2.0}) {
      MatrixXd pre = MatrixXd::Constant(1, 1, unsquash_std(o, s)), std(1, 1);
      squash_std_forward<double>(o, pre, std);
      CHECK(std(0, 0) == doctest::Approx(s).epsilon(1e-12));
    }
  }
}

TEST_CASE("Gaussian log-probability and entropy have their closed forms") {
  MatrixXd mean(2, 1), std(2, 1), a(2, 1);
  mean << 0.3, -0.2;
  std << 0.5, 1.5;
  a << 0.1, 0.4;
  VectorXd logp(1);
  gaussian_log_prob<double>(mean, std, a, logp);
  double expected = 0;
  for (int j = 0; j < 2; ++j) {
    const double z = (a(j) - mean(j)) / std(j);
    expected += -0.5 * z * z - std::log(std(j)) - 0.5 * std::log(2 * std::numbers::pi);
  }
  CHECK(logp(0) == doctest::Approx(expected).epsilon(1e-14));
  const double h = gaussian_entropy<double>(std.col(0));
  CHECK(h == doctest::Approx(std::log(2 * std::numbers::pi * std::numbers::e) + std::log(0.5) + std::log(1.5))
                 .epsilon(1e-14));
}

TEST_CASE("Gaussian backward (weighted log-probability + entropy) matches finite differences") {
  std::mt19937_64 rng(5);
  MatrixXd mean = random_matrix(2, 7, rng);
  MatrixXd std = random_matrix(2, 7, rng, 0.4).array() + 0.8;
  const MatrixXd a = random_matrix(2, 7, rng, 1.5);
  const VectorXd w = random_matrix(7, 1, rng, 2.0).col(0);
  const double coef = 0.3;
  VectorXd logp(7);
  const auto objective = [&] {
    gaussian_log_prob<double>(mean, std, a, logp);
    double j = w.dot(logp);
    for (Eigen::Index i = 0; i < 7; ++i) j += coef * gaussian_entropy<double>(std.col(i));
    return j;
  };
  MatrixXd dmean(2, 7), dstd(2, 7);
  const double j = gaussian_backward<double>(mean, std, a, w, coef, dmean, dstd);
  CHECK(j == doctest::Approx(objective()).epsilon(1e-13));
  check_gradient(dmean, numeric_gradient(mean, objective), "dmean");
  check_gradient(dstd, numeric_gradient(std, objective), "dstd");
}

TEST_CASE("float instantiation agrees with double") {
  std::mt19937_64 rng(6);
  const MatrixXd w = random_matrix(8, 5, rng), x = random_matrix(5, 3, rng);
  const VectorXd b = random_matrix(8, 1, rng).col(0);
  MatrixXd zd(8, 3);
  Eigen::MatrixXf zf(8, 3);
  linear_forward<double>(w, b, x, zd);
  linear_forward<float>(w.cast<float>(), b.cast<float>(), x.cast<float>(), zf);
  VectorXd rd(3);
  Eigen::VectorXf rf(3);
  Eigen::MatrixXf yf(8, 3);
  MatrixXd yd(8, 3);
  layer_norm_forward<double>(zd, VectorXd::Ones(8), VectorXd::Zero(8), 1e-5, rd, yd);
  layer_norm_forward<float>(zf, Eigen::VectorXf::Ones(8), Eigen::VectorXf::Zero(8), 1e-5f, rf, yf);
  CHECK((yf.cast<double>() - yd).cwiseAbs().maxCoeff() < 1e-5);
}
