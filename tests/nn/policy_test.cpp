#include "salsa/nn/policy.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace salsa;
using Eigen::MatrixXd;
using Eigen::VectorXd;

#include "alloc_counter.hpp"
#include "test_util.hpp"

namespace {

// A small network for the finite-difference checks.
PolicyOptions small_options(MeanSquash mean, StdSquash std, std::vector<int> hidden = {7, 6}) {
  PolicyOptions o;
  o.obs_size = 5;
  o.hidden_sizes = std::move(hidden);
  o.action_size = 2;
  o.leaky_slope = 0.1;
  o.mean_squash = mean;
  o.std_squash = std;
  o.head_init_gain = 0.3;  // a head that actually depends on the observation
  return o;
}

// Initial parameters plus noise, so that LayerNorm gains/shifts and biases are generic.
VectorXd generic_params(const Policy& policy, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 0.1);
  VectorXd p = init_params<double>(policy, seed);
  for (Eigen::Index i = 0; i < p.size(); ++i) p(i) += n(rng);
  return p;
}

// A batch of uniform draws in [-scale, scale].
MatrixXd random_batch(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed, double scale) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = u(rng);
  return m;
}

// Forward written out from the flat layout with plain Eigen, for one observation.
void reference_forward(const Policy& policy, const VectorXd& p, const VectorXd& obs, VectorXd& mean,
                       VectorXd& std) {
  const PolicyOptions& o = policy.options();
  VectorXd x = obs;
  for (const LayerSlices& s : policy.hidden()) {
    const MatrixXd w = Eigen::Map<const MatrixXd>(p.data() + s.weight, s.out, s.in);
    VectorXd z = w * x + p.segment(s.bias, s.out);
    const double mu = z.mean();
    const double var = (z.array() - mu).square().mean();
    VectorXd y = ((z.array() - mu) / std::sqrt(var + o.layer_norm_eps)).matrix();
    y = y.cwiseProduct(p.segment(s.gain, s.out)) + p.segment(s.shift, s.out);
    x = y.unaryExpr([&](double v) { return v > 0 ? v : o.leaky_slope * v; });
  }
  const LayerSlices& h = policy.head();
  const MatrixXd w = Eigen::Map<const MatrixXd>(p.data() + h.weight, h.out, h.in);
  const VectorXd out = w * x + p.segment(h.bias, h.out);
  const Eigen::Index a = policy.action_size();
  mean = o.mean_squash == MeanSquash::tanh ? VectorXd(out.head(a).array().tanh()) : out.head(a);
  std = o.std_squash == StdSquash::softplus
            ? VectorXd(out.tail(a).array().exp().log1p() + o.min_std)
            : VectorXd(out.tail(a).array().max(o.log_std_min).min(o.log_std_max).exp());
}

}  // namespace

TEST_CASE("layout: the slices tile the flat vector in the documented order") {
  const Policy policy(PolicyOptions{});
  CHECK(policy.num_params() == (13 * 256 + 3 * 256) + 2 * (256 * 256 + 3 * 256) + (4 * 256 + 4));
  CHECK(policy.max_width() == 256);
  Eigen::Index next = 0;
  for (const LayerSlices& s : policy.hidden()) {
    CHECK(s.weight == next);
    CHECK(s.bias == s.weight + s.out * s.in);
    CHECK(s.gain == s.bias + s.out);
    CHECK(s.shift == s.gain + s.out);
    next = s.shift + s.out;
  }
  CHECK(policy.head().weight == next);
  CHECK(policy.head().in == 256);
  CHECK(policy.head().out == 4);
  CHECK(policy.head().gain == -1);
  CHECK(policy.head().bias + policy.head().out == policy.num_params());
  CHECK(policy.shape() == "13-[256,256,256]-2 (tanh mean, softplus std)");
}

TEST_CASE("Policy refuses invalid options with is_valid's message") {
  PolicyOptions o;
  o.action_size = 0;
  CHECK_THROWS_WITH_AS(Policy{o},
                       "invalid PolicyOptions: PolicyOptions::action_size = 0: must be finite and >= 1",
                       std::invalid_argument);
}

TEST_CASE("flat view round trip: values written through the slices come back from the vector") {
  const Policy policy(small_options(MeanSquash::tanh, StdSquash::softplus));
  VectorXd p = VectorXd::Constant(policy.num_params(), -1.0);
  double value = 0.0;
  auto fill = [&](Eigen::Index offset, Eigen::Index size) {
    for (Eigen::Index i = 0; i < size; ++i) p(offset + i) = value++;
  };
  for (const LayerSlices& s : policy.hidden()) {
    Eigen::Map<MatrixXd> w(p.data() + s.weight, s.out, s.in);
    for (Eigen::Index j = 0; j < s.in; ++j)
      for (Eigen::Index i = 0; i < s.out; ++i) w(i, j) = value++;
    fill(s.bias, s.out);
    fill(s.gain, s.out);
    fill(s.shift, s.out);
  }
  fill(policy.head().weight, policy.head().out * policy.head().in);
  fill(policy.head().bias, policy.head().out);
  // Every entry written exactly once, in flat order: the slices tile the vector.
  for (Eigen::Index i = 0; i < p.size(); ++i) REQUIRE(p(i) == static_cast<double>(i));
  // Through float and back, and through a copy: the trainers' read/write path.
  const Eigen::VectorXf pf = p.cast<float>();
  CHECK(pf.cast<double>() == p);
}

TEST_CASE("init_params is deterministic in the seed and has the documented structure") {
  const Policy policy(PolicyOptions{});
  const VectorXd a = init_params<double>(policy, 42), b = init_params<double>(policy, 42);
  const VectorXd c = init_params<double>(policy, 43);
  CHECK(a == b);
  CHECK((a - c).norm() > 1.0);
  CHECK(init_params<float>(policy, 42) == a.cast<float>());
  const PolicyOptions& o = policy.options();
  for (const LayerSlices& s : policy.hidden()) {
    const MatrixXd w = Eigen::Map<const MatrixXd>(a.data() + s.weight, s.out, s.in);
    // out >= in: orthonormal columns; out < in: orthonormal rows (times the gain).
    const MatrixXd gram = s.out >= s.in ? MatrixXd(w.transpose() * w) : MatrixXd(w * w.transpose());
    const double g2 = o.hidden_init_gain * o.hidden_init_gain;
    CHECK((gram - g2 * MatrixXd::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(a.segment(s.bias, s.out).isZero());
    CHECK(a.segment(s.gain, s.out).isOnes());
    CHECK(a.segment(s.shift, s.out).isZero());
  }
  const LayerSlices& h = policy.head();
  const MatrixXd wh = Eigen::Map<const MatrixXd>(a.data() + h.weight, h.out, h.in);
  CHECK((wh * wh.transpose() - 1e-4 * MatrixXd::Identity(4, 4)).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(a.segment(h.bias, 2).isZero());
  // At initialisation std ~ init_std and mean ~ 0 for any observation.
  PolicyWorkspace<double> ws(policy, 50);
  forward_policy_batch(policy, a, random_batch(13, 50, 7, 3.0), ws);
  CHECK((ws.stddev.leftCols(50).array() - o.init_std).abs().maxCoeff() < 0.05);
  CHECK(ws.mean.leftCols(50).cwiseAbs().maxCoeff() < 0.1);
}

TEST_CASE("forward matches a plain-Eigen reference for every squashing combination") {
  for (const MeanSquash m : {MeanSquash::tanh, MeanSquash::linear}) {
    for (const StdSquash s : {StdSquash::softplus, StdSquash::exp_clamped}) {
      const Policy policy(small_options(m, s));
      CAPTURE(policy.shape());
      const VectorXd p = generic_params(policy, 3);
      const MatrixXd obs = random_batch(5, 4, 9, 2.0);
      PolicyWorkspace<double> ws(policy);
      for (Eigen::Index i = 0; i < obs.cols(); ++i) {
        VectorXd mean, std;
        reference_forward(policy, p, obs.col(i), mean, std);
        forward_policy(policy, p, obs.col(i), ws);
        CHECK((ws.mean.col(0) - mean).cwiseAbs().maxCoeff() < 1e-13);
        CHECK((ws.stddev.col(0) - std).cwiseAbs().maxCoeff() < 1e-13);
      }
    }
  }
}

TEST_CASE("batch forward equals single forward, column by column") {
  const Policy policy(PolicyOptions{});
  const Eigen::VectorXf p = init_params<float>(policy, 5);
  const Eigen::MatrixXf obs = random_batch(13, 37, 11, 2.0).cast<float>();
  PolicyWorkspace<float> batch(policy), single(policy);
  forward_policy_batch(policy, p, obs, batch);
  CHECK(batch.capacity >= 37);
  CHECK(batch.batch == 37);
  for (Eigen::Index i = 0; i < obs.cols(); ++i) {
    forward_policy(policy, p, obs.col(i), single);
    // GEMM and GEMV sum in different orders: equal up to float rounding.
    CHECK((batch.mean.col(i) - single.mean.col(0)).cwiseAbs().maxCoeff() < 1e-5f);
    CHECK((batch.stddev.col(i) - single.stddev.col(0)).cwiseAbs().maxCoeff() < 1e-5f);
  }
}

TEST_CASE("mean_action, sample_action and log_prob follow the Gaussian of the forward") {
  const Policy policy(small_options(MeanSquash::tanh, StdSquash::softplus));
  const VectorXd p = generic_params(policy, 4);
  const MatrixXd obs = random_batch(5, 6, 12, 2.0);
  const MatrixXd noise = random_batch(2, 6, 13, 2.0);
  PolicyWorkspace<double> ws(policy);
  MatrixXd actions(2, 6);
  VectorXd single_logp(6);
  for (Eigen::Index i = 0; i < 6; ++i) {
    VectorXd action(2);
    sample_action(policy, p, obs.col(i), noise.col(i), ws, action);
    CHECK((action - (ws.mean.col(0) + ws.stddev.col(0).cwiseProduct(noise.col(i)))).norm() == 0.0);
    VectorXd mean(2);
    mean_action(policy, p, obs.col(i), ws, mean);
    CHECK(mean == ws.mean.col(0));
    actions.col(i) = action;
    single_logp(i) = log_prob(policy, p, obs.col(i), action, ws);
    const double expected = (-0.5 * noise.col(i).array().square() - ws.stddev.col(0).array().log() -
                             0.5 * std::log(2 * std::numbers::pi))
                                .sum();
    CHECK(single_logp(i) == doctest::Approx(expected).epsilon(1e-12));
  }
  VectorXd batch_logp(6);
  log_prob_batch(policy, p, obs, actions, ws, batch_logp);
  CHECK((batch_logp - single_logp).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("policy_gradient matches finite differences of the whole network") {
  struct Case {
    MeanSquash mean;
    StdSquash std;
    std::vector<int> hidden;
  };
  const std::vector<Case> cases = {{MeanSquash::tanh, StdSquash::softplus, {7, 6}},
                                   {MeanSquash::linear, StdSquash::softplus, {7, 6}},
                                   {MeanSquash::tanh, StdSquash::exp_clamped, {7, 6}},
                                   {MeanSquash::linear, StdSquash::exp_clamped, {4}},
                                   {MeanSquash::tanh, StdSquash::softplus, {}}};
  for (const Case& c : cases) {
    const Policy policy(small_options(c.mean, c.std, c.hidden));
    CAPTURE(policy.shape());
    VectorXd p = generic_params(policy, 21);
    const MatrixXd obs = random_batch(5, 9, 22, 2.0), actions = random_batch(2, 9, 23, 1.5);
    const VectorXd w = random_batch(9, 1, 24, 2.0).col(0);
    const double coef = 0.05;
    PolicyWorkspace<double> ws(policy);
    VectorXd grad(policy.num_params());
    const double j = policy_gradient(policy, p, obs, actions, w, coef, ws, grad);
    // No head output near the clamp's kinks, where the difference quotient is meaningless.
    if (c.std == StdSquash::exp_clamped) {
      const auto pre = ws.head_pre.bottomRows(2).leftCols(9).array();
      REQUIRE(((pre - policy.options().log_std_min).abs() > 1e-3).all());
      REQUIRE(((pre - policy.options().log_std_max).abs() > 1e-3).all());
    }
    VectorXd logp(9);
    log_prob_batch(policy, p, obs, actions, ws, logp);
    double entropy = 0;
    for (Eigen::Index i = 0; i < 9; ++i) entropy += gaussian_entropy<double>(ws.stddev.col(i));
    CHECK(j == doctest::Approx(w.dot(logp) + coef * entropy).epsilon(1e-12));
    PolicyWorkspace<double> fd_ws(policy);
    VectorXd scratch(policy.num_params());
    double worst = 0;
    for (Eigen::Index k = 0; k < p.size(); ++k) {
      const double saved = p(k), h = 1e-6;
      p(k) = saved + h;
      const double up = policy_gradient(policy, p, obs, actions, w, coef, fd_ws, scratch);
      p(k) = saved - h;
      const double down = policy_gradient(policy, p, obs, actions, w, coef, fd_ws, scratch);
      p(k) = saved;
      const double numeric = (up - down) / (2 * h);
      worst = std::max(worst, std::abs(grad(k) - numeric) / (1e-6 + 1e-6 * std::abs(numeric)));
    }
    CHECK(worst <= 1.0);
  }
}

TEST_CASE("policy_backward after the forward pass equals policy_gradient bit for bit") {
  const Policy policy(small_options(MeanSquash::tanh, StdSquash::softplus));
  const VectorXd p = generic_params(policy, 41);
  const MatrixXd obs = random_batch(5, 7, 42, 2.0), actions = random_batch(2, 7, 43, 1.0);
  const VectorXd w = random_batch(7, 1, 44, 1.0).col(0);
  PolicyWorkspace<double> a(policy), b(policy);
  VectorXd ga(policy.num_params()), gb(policy.num_params());
  const double ja = policy_gradient(policy, p, obs, actions, w, 0.01, a, ga);
  forward_policy_batch(policy, p, obs, b);
  const double jb = policy_backward(policy, p, obs, actions, w, 0.01, b, gb);
  CHECK(ja == jb);
  CHECK(ga == gb);
  VectorXd short_grad(3);
  CHECK(test::message_of<std::invalid_argument>([&] {
          policy_backward(policy, p, obs, actions, w, 0.01, b, short_grad);
        }).find("gradient vector") != std::string::npos);
}

TEST_CASE("float gradient agrees with the double gradient") {
  PolicyOptions o;
  o.hidden_sizes = {64, 64};
  const Policy policy(o);
  const VectorXd p = generic_params(policy, 31);
  const MatrixXd obs = random_batch(13, 100, 32, 2.0), actions = random_batch(2, 100, 33, 1.0);
  const VectorXd w = random_batch(100, 1, 34, 1.0).col(0);
  PolicyWorkspace<double> wd(policy);
  PolicyWorkspace<float> wf(policy);
  VectorXd gd(policy.num_params());
  Eigen::VectorXf gf(policy.num_params());
  const double jd = policy_gradient(policy, p, obs, actions, w, 0.01, wd, gd);
  const float jf = policy_gradient(policy, p.cast<float>(), obs.cast<float>(), actions.cast<float>(),
                                   w.cast<float>(), 0.01f, wf, gf);
  CHECK(jf == doctest::Approx(jd).epsilon(1e-4));
  CHECK((gf.cast<double>() - gd).norm() / gd.norm() < 1e-4);
}

TEST_CASE("entry points check sizes before any work and name the shapes") {
  const Policy policy(small_options(MeanSquash::tanh, StdSquash::softplus));
  const VectorXd p = init_params<double>(policy, 1);
  PolicyWorkspace<double> ws(policy);
  CHECK_THROWS_WITH_AS(forward_policy(policy, VectorXd(p.head(10)), VectorXd::Zero(5), ws),
                       "parameter vector has size 10 but the policy 5-[7,6]-2 (tanh mean, softplus "
                       "std) needs 144",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(forward_policy(policy, p, VectorXd::Zero(13), ws),
                       doctest::Contains("observation (rows of the batch) has size 13"),
                       std::invalid_argument);
  const Policy other(PolicyOptions{});
  PolicyWorkspace<double> wrong(other);
  CHECK_THROWS_WITH_AS(forward_policy(policy, p, VectorXd::Zero(5), wrong),
                       doctest::Contains("workspace was made for another network"), std::invalid_argument);
  VectorXd grad(policy.num_params());
  CHECK_THROWS_WITH_AS(policy_gradient(policy, p, MatrixXd::Zero(5, 3), MatrixXd::Zero(2, 3),
                                       VectorXd::Zero(2), 0.0, ws, grad),
                       doctest::Contains("weights (one per observation) has size 2"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(policy_gradient(policy, p, MatrixXd::Zero(5, 3), MatrixXd::Zero(2, 4),
                                       VectorXd::Zero(3), 0.0, ws, grad),
                       doctest::Contains("actions (columns: one per observation) has size 4"),
                       std::invalid_argument);
}

TEST_CASE("threads share one Policy and one parameter vector, each with its own workspace") {
  const Policy policy(PolicyOptions{});
  const Eigen::VectorXf p = init_params<float>(policy, 8);
  const Eigen::MatrixXf obs = random_batch(13, 64, 14, 2.0).cast<float>();
  PolicyWorkspace<float> ref_ws(policy, 64);
  forward_policy_batch(policy, p, obs, ref_ws);
  const Eigen::MatrixXf expected = ref_ws.mean.leftCols(64);
  std::vector<Eigen::MatrixXf> results(2, Eigen::MatrixXf(2, 64));
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      PolicyWorkspace<float> ws(policy);
      for (int rep = 0; rep < 20; ++rep) {
        for (Eigen::Index i = 0; i < 64; ++i) {
          forward_policy(policy, p, obs.col(i), ws);
          results[t].col(i) = ws.mean.col(0);
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 2; ++t) CHECK((results[t] - expected).cwiseAbs().maxCoeff() < 1e-5f);
  CHECK(results[0] == results[1]);  // same code path (GEMV): bit-identical
}

TEST_CASE("hot path: forward, sampling and gradient do not allocate once the workspace is big enough") {
  SALSA_SKIP_WITHOUT_ALLOCATION_COUNTING();
  const Policy policy(PolicyOptions{});
  const Eigen::VectorXf p = init_params<float>(policy, 9);
  const Eigen::VectorXf obs = random_batch(13, 1, 15, 1.0).col(0).cast<float>();
  const Eigen::VectorXf noise = Eigen::VectorXf::Constant(2, 0.5f);
  Eigen::VectorXf action(2), grad(policy.num_params());
  const Eigen::MatrixXf obs_batch = obs;
  const Eigen::MatrixXf act_batch = Eigen::MatrixXf::Zero(2, 1);
  const Eigen::VectorXf weights = Eigen::VectorXf::Ones(1);
  PolicyWorkspace<float> ws(policy);
  const long before = malloc_calls();
  for (int rep = 0; rep < 10; ++rep) {
    forward_policy(policy, p, obs, ws);
    sample_action(policy, p, obs, noise, ws, action);
    mean_action(policy, p, obs, ws, action);
    (void)log_prob(policy, p, obs, action, ws);
    (void)policy_gradient(policy, p, obs_batch, act_batch, weights, 0.0f, ws, grad);
  }
  CHECK(malloc_calls() - before == 0);
  // Sanity of the counter itself: a vector allocation is seen.
  const long before_alloc = malloc_calls();
  Eigen::VectorXf probe(1000);
  probe.setZero();
  CHECK(malloc_calls() - before_alloc >= 1);
}

TEST_CASE("the workspace grows for a wider batch and keeps working for narrow ones") {
  const Policy policy(small_options(MeanSquash::tanh, StdSquash::softplus));
  const VectorXd p = generic_params(policy, 10);
  PolicyWorkspace<double> ws(policy, 2);
  CHECK(ws.capacity == 2);
  const MatrixXd wide = random_batch(5, 10, 16, 1.0);
  forward_policy_batch(policy, p, wide, ws);
  CHECK(ws.capacity == 10);
  const MatrixXd wide_mean = ws.mean.leftCols(10);
  forward_policy_batch(policy, p, MatrixXd(wide.leftCols(3)), ws);
  CHECK(ws.capacity == 10);
  CHECK(ws.batch == 3);
  CHECK((ws.mean.leftCols(3) - wide_mean.leftCols(3)).cwiseAbs().maxCoeff() < 1e-14);
}
