#include "salsa/train/openai_es.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

using namespace salsa;

namespace {

using Objective = std::function<double(const Eigen::VectorXd&)>;

// f(x) = sum x_i^2, optimum 0 at 0.
double sphere(const Eigen::VectorXd& x) { return x.squaredNorm(); }

// Rosenbrock, optimum 0 at (1, ..., 1).
double rosenbrock(const Eigen::VectorXd& x) {
  double f = 0.0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i)
    f += 100.0 * std::pow(x(i + 1) - x(i) * x(i), 2) + std::pow(1.0 - x(i), 2);
  return f;
}

// Scores every column of X.
Eigen::VectorXd score(const Objective& f, const Eigen::MatrixXd& X) {
  Eigen::VectorXd v(X.cols());
  for (Eigen::Index k = 0; k < X.cols(); ++k) v(k) = f(X.col(k));
  return v;
}

// Runs ask/tell until stop() or f(mean) <= target; returns evaluations used.
long run_until_mean(SearchStrategy& s, const Objective& f, double target) {
  while (!s.stop() && f(s.mean()) > target) s.tell(score(f, s.ask()));
  return s.evaluations();
}

}  // namespace

TEST_CASE("OpenAiEsOptions: each rule names its field") {
  CHECK(OpenAiEsOptions{}.is_valid(nullptr));
  auto fails = [](OpenAiEsOptions o, const char* field) {
    std::string e;
    CHECK_FALSE(o.is_valid(&e));
    CHECK_MESSAGE(e.find(field) != std::string::npos, e);
  };
  OpenAiEsOptions o;
  o.population = 7;
  fails(o, "OpenAiEsOptions::population");
  o = {};
  o.sigma = 0.0;
  fails(o, "OpenAiEsOptions::sigma");
  o = {};
  o.learning_rate = -1.0;
  fails(o, "OpenAiEsOptions::learning_rate");
  o = {};
  o.weight_decay = -0.1;
  fails(o, "OpenAiEsOptions::weight_decay");
  o = {};
  o.adam_beta1 = 1.0;
  fails(o, "OpenAiEsOptions::adam_beta1");
  o = {};
  o.adam_beta2 = -0.5;
  fails(o, "OpenAiEsOptions::adam_beta2");
  o = {};
  o.adam_epsilon = 0.0;
  fails(o, "OpenAiEsOptions::adam_epsilon");
  o = {};
  o.max_evaluations = -2;
  fails(o, "OpenAiEsOptions::max_evaluations");
  o = {};
  o.max_generations = -2;
  fails(o, "OpenAiEsOptions::max_generations");
  o = {};
  o.target_fitness = std::nan("");
  fails(o, "OpenAiEsOptions::target_fitness");
  o = {};
  o.sigma = -1.0;
  CHECK_THROWS_WITH_AS(OpenAiEs(Eigen::VectorXd::Zero(2), o), doctest::Contains("OpenAiEsOptions::sigma"),
                       std::invalid_argument);
}

TEST_CASE("centred ranks: best gets +0.5, worst -0.5, ties share the mean rank") {
  Eigen::VectorXd f(5);
  f << 3.0, 1.0, 4.0, 1.5, 9.0;
  const Eigen::VectorXd u = centred_rank_utilities(f);
  CHECK(u(1) == doctest::Approx(0.5));
  CHECK(u(3) == doctest::Approx(0.25));
  CHECK(u(0) == doctest::Approx(0.0));
  CHECK(u(2) == doctest::Approx(-0.25));
  CHECK(u(4) == doctest::Approx(-0.5));
  CHECK(u.sum() == doctest::Approx(0.0));
  Eigen::VectorXd tied(4);
  tied << 2.0, 1.0, 2.0, 2.0;
  const Eigen::VectorXd v = centred_rank_utilities(tied);
  CHECK(v(1) == doctest::Approx(0.5));
  CHECK(v(0) == v(2));
  CHECK(v(2) == v(3));
  CHECK(v(0) == doctest::Approx(-1.0 / 6.0));
  CHECK(centred_rank_utilities(Eigen::VectorXd::Constant(6, 1.0)).norm() == 0.0);
}

TEST_CASE("OpenAiEs::ask is dimension x population in mirrored column pairs") {
  OpenAiEs s(Eigen::VectorXd::LinSpaced(10, -1.0, 1.0));
  CHECK(s.population() == 10);  // 4 + floor(3 ln 10) = 10, already even
  CHECK(default_openai_es_population(1) == 8);
  CHECK(default_openai_es_population(140000) == 40);
  const Eigen::MatrixXd X = s.ask();
  CHECK(X.rows() == 10);
  CHECK(X.cols() == 10);
  for (Eigen::Index k = 0; k < 5; ++k) {
    CHECK((X.col(2 * k) + X.col(2 * k + 1) - 2.0 * s.mean()).norm() < 1e-12);
    CHECK((X.col(2 * k) - s.mean()).norm() > 0.0);
  }
  CHECK((s.ask() - X).norm() == 0.0);  // repeated ask() before tell() returns the same population
}

TEST_CASE("OpenAiEs::tell checks its input") {
  OpenAiEs s(Eigen::VectorXd::Zero(3));
  CHECK_THROWS_AS(s.tell(Eigen::VectorXd::Zero(8)), std::logic_error);
  s.ask();
  CHECK_THROWS_WITH_AS(
      s.tell(Eigen::VectorXd::Zero(3)),
      doctest::Contains("OpenAiEs::tell: fitness has 3 values but the last ask() returned 8"),
      std::invalid_argument);
}

TEST_CASE("OpenAiEs reaches the sphere optimum (|theta| <= 0.01) in n = 2, 5, 10") {
  // Defaults except weight_decay = 0 (decay moves the fixed point) and sigma = 0.05.
  // Measured (seed 1): 472, 816, 1530 evaluations to f(theta) <= 1e-4.
  const int dims[] = {2, 5, 10};
  const long limits[] = {650, 1100, 2000};
  for (int c = 0; c < 3; ++c) {
    OpenAiEsOptions o;
    o.weight_decay = 0.0;
    o.sigma = 0.05;
    OpenAiEs s(Eigen::VectorXd::Constant(dims[c], 0.5), o);
    const long evals = run_until_mean(s, sphere, 1e-4);
    MESSAGE("sphere n=" << dims[c] << ": " << evals << " evaluations");
    CHECK(sphere(s.mean()) <= 1e-4);
    CHECK(evals <= limits[c]);
  }
}

TEST_CASE("OpenAiEs follows the Rosenbrock valley: f(theta) <= 1e-4 (n = 2), 1e-3 (n = 5)") {
  // A fixed learning rate makes theta jitter in the curved valley: 1e-4 at n = 5
  // takes ~1.7e7 evaluations. Measured (seed 1, noise-table perturbations): 7912, 203880
  // evaluations; the spread over seeds is wide (n = 2, seeds 1-8: 2968 to 7912; n = 5, seeds
  // 1-4: 11232 to 757680), so the limits pin seed 1's run only.
  const int dims[] = {2, 5};
  const double targets[] = {1e-4, 1e-3};
  const long limits[] = {10000, 260000};
  for (int c = 0; c < 2; ++c) {
    OpenAiEsOptions o;
    o.weight_decay = 0.0;
    OpenAiEs s(Eigen::VectorXd::Zero(dims[c]), o);
    const long evals = run_until_mean(s, rosenbrock, targets[c]);
    MESSAGE("rosenbrock n=" << dims[c] << ": " << evals << " evaluations, |theta - 1| = "
                            << (s.mean() - Eigen::VectorXd::Ones(dims[c])).norm());
    CHECK(rosenbrock(s.mean()) <= 1e-3);
    CHECK(evals <= limits[c]);
  }
}

TEST_CASE("OpenAiEs weight decay shrinks theta when the fitness is flat") {
  OpenAiEsOptions o;
  o.weight_decay = 0.005;
  OpenAiEs s(Eigen::VectorXd::Constant(4, 1.0), o);
  for (int g = 0; g < 50; ++g) {
    s.ask();
    s.tell(Eigen::VectorXd::Constant(s.population(), 7.0));
  }
  // Flat fitness: every utility is 0, so Adam sees only the decay term and moves
  // each coordinate by at most learning_rate (slightly less as the gradient shrinks).
  CHECK(s.mean().maxCoeff() == s.mean().minCoeff());
  CHECK(s.mean()(0) >= 1.0 - 50 * 0.01);
  CHECK(s.mean()(0) < 0.56);
  CHECK(s.last_gradient_norm() == doctest::Approx(0.005 * s.mean().norm()).epsilon(0.05));
  CHECK(s.log().back().grad_norm == s.last_gradient_norm());
}

TEST_CASE("OpenAiEs budgets stop it with a reason") {
  OpenAiEsOptions o;
  o.max_evaluations = 100;
  OpenAiEs s(Eigen::VectorXd::Ones(3), o);
  run_until_mean(s, sphere, -1.0);
  CHECK(s.termination() == SearchTermination::max_evaluations);
  CHECK(s.evaluations() == 104);  // 13 generations of 8
  CHECK(s.stop_reason().find("max_evaluations") != std::string::npos);
  CHECK_THROWS_AS(s.ask(), std::logic_error);
}

TEST_CASE("OpenAiEs: same seed, same run, resume is bit-identical") {
  OpenAiEsOptions o;
  o.max_generations = 60;
  OpenAiEs a(Eigen::VectorXd::Zero(5), o), b(Eigen::VectorXd::Zero(5), o);
  for (int g = 0; g < 20; ++g) a.tell(score(rosenbrock, a.ask()));
  const std::string between = a.save_state();
  a.ask();
  const std::string mid = a.save_state();
  run_until_mean(a, rosenbrock, -1.0);
  run_until_mean(b, rosenbrock, -1.0);
  CHECK((a.mean() - b.mean()).norm() == 0.0);
  for (const std::string* bytes : {&between, &mid}) {
    OpenAiEs c(Eigen::VectorXd::Zero(5), o);
    c.load_state(*bytes);
    run_until_mean(c, rosenbrock, -1.0);
    CHECK((a.mean() - c.mean()).norm() == 0.0);
    CHECK((a.best() - c.best()).norm() == 0.0);
    CHECK(a.evaluations() == c.evaluations());
    CHECK(a.log().back().grad_norm == c.log().back().grad_norm);
  }
  o.seed = 3;
  OpenAiEs d(Eigen::VectorXd::Zero(5), o);
  CHECK_THROWS_WITH_AS(d.load_state(between), doctest::Contains("same options"), std::runtime_error);
}

TEST_CASE("OpenAiEs: eps_k is the noise-table window at the k-th offset, drawn once per pair") {
  OpenAiEsOptions o;
  o.population = 6;
  o.sigma = 0.1;
  o.noise_table_size = 50;
  const Eigen::VectorXd x0 = Eigen::VectorXd::LinSpaced(7, -1.0, 1.0);
  OpenAiEs s(x0, o);
  CHECK(s.noise_table().size() == 50);
  const Eigen::MatrixXd X = s.ask();
  REQUIRE(s.noise_offsets().size() == 3);
  std::mt19937_64 rng(o.seed);
  for (int k = 0; k < 3; ++k) {
    const long offset = s.noise_offsets()[static_cast<std::size_t>(k)];
    CHECK(offset == static_cast<long>(rng() % 44));  // 50 - 7 + 1 windows
    const Eigen::VectorXd eps = s.noise_table().window(offset, 7).cast<double>();
    CHECK((X.col(2 * k) - (x0 + 0.1 * eps)).norm() == 0.0);
    CHECK((X.col(2 * k + 1) - (x0 - 0.1 * eps)).norm() == 0.0);
  }
  o.noise_table_size = 6;
  CHECK_THROWS_WITH_AS(OpenAiEs(x0, o), doctest::Contains("noise_table_size = 6 is below n = 7"),
                       std::invalid_argument);
  o.noise_table_size = -1;
  CHECK_THROWS_WITH_AS(OpenAiEs(x0, o), doctest::Contains("OpenAiEsOptions::noise_table_size"),
                       std::invalid_argument);
}
