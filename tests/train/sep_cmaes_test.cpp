#include "salsa/train/sep_cmaes.hpp"

#include <doctest/doctest.h>

#include <chrono>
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

// Separable ellipsoid, condition `cond`: f(x) = sum cond^(i/(n-1)) x_i^2.
Objective separable_ellipsoid(int n, double cond) {
  Eigen::ArrayXd scale(n);
  for (int i = 0; i < n; ++i) scale(i) = std::pow(cond, static_cast<double>(i) / (n - 1));
  return [scale](const Eigen::VectorXd& x) { return (scale * x.array().square()).sum(); };
}

// Scores every column of X.
Eigen::VectorXd score(const Objective& f, const Eigen::MatrixXd& X) {
  Eigen::VectorXd v(X.cols());
  for (Eigen::Index k = 0; k < X.cols(); ++k) v(k) = f(X.col(k));
  return v;
}

// Runs ask/tell until stop() or the best fitness is <= target; returns evaluations used.
long run_until(SearchStrategy& s, const Objective& f, double target) {
  while (!s.stop() && s.best_fitness() > target) s.tell(score(f, s.ask()));
  return s.evaluations();
}

}  // namespace

TEST_CASE("SepCmaesOptions: each rule names its field") {
  CHECK(SepCmaesOptions{}.is_valid(nullptr));
  auto fails = [](SepCmaesOptions o, const char* field) {
    std::string e;
    CHECK_FALSE(o.is_valid(&e));
    CHECK_MESSAGE(e.find(field) != std::string::npos, e);
  };
  SepCmaesOptions o;
  o.population = 1;
  fails(o, "SepCmaesOptions::population");
  o = {};
  o.sigma0 = 0.0;
  fails(o, "SepCmaesOptions::sigma0");
  o = {};
  o.max_evaluations = -1;
  fails(o, "SepCmaesOptions::max_evaluations");
  o = {};
  o.max_generations = -1;
  fails(o, "SepCmaesOptions::max_generations");
  o = {};
  o.target_fitness = std::nan("");
  fails(o, "SepCmaesOptions::target_fitness");
  o = {};
  o.tol_fun = -1.0;
  fails(o, "SepCmaesOptions::tol_fun");
  o = {};
  o.tol_x = -1.0;
  fails(o, "SepCmaesOptions::tol_x");
  o = {};
  o.tol_x_up = -1.0;
  fails(o, "SepCmaesOptions::tol_x_up");
  o = {};
  o.tol_condition = -1.0;
  fails(o, "SepCmaesOptions::tol_condition");
  o = {};
  o.ipop_restarts = -1;
  fails(o, "SepCmaesOptions::ipop_restarts");
  o = {};
  o.ipop_restarts = 2;
  o.ipop_factor = 0.5;
  fails(o, "SepCmaesOptions::ipop_factor");
  o = {};
  o.population = -3;
  CHECK_THROWS_WITH_AS(SepCmaEs(Eigen::VectorXd::Zero(3), o),
                       doctest::Contains("SepCmaesOptions::population"), std::invalid_argument);
}

TEST_CASE("sep-CMA learning rates are Table 1 times (n + 2) / 3") {
  const CmaParameters full = make_cma_parameters(100, 17);
  const CmaParameters sep = make_sep_cma_parameters(100, 17);
  CHECK(sep.c_1 == doctest::Approx(full.c_1 * 102.0 / 3.0));
  CHECK(sep.c_mu == doctest::Approx(std::min(1.0 - sep.c_1, full.c_mu * 102.0 / 3.0)));
  CHECK(sep.c_sigma == full.c_sigma);
  CHECK(sep.c_c == full.c_c);
  CHECK(sep.c_1 + sep.c_mu <= 1.0);
}

TEST_CASE("SepCmaEs::ask is dimension x population, one candidate per column") {
  SepCmaEs s(Eigen::VectorXd::Constant(12, -1.0));
  CHECK(s.population() == 4 + 7);  // 4 + floor(3 ln 12)
  const Eigen::MatrixXd X = s.ask();
  CHECK(X.rows() == 12);
  CHECK(X.cols() == s.population());
  CHECK((s.ask() - X).norm() == 0.0);  // repeated ask() before tell() returns the same population
  CHECK((X.col(0) - X.col(1)).norm() > 0.0);
}

TEST_CASE("SepCmaEs::tell checks its input") {
  SepCmaEs s(Eigen::VectorXd::Zero(3));
  CHECK_THROWS_AS(s.tell(Eigen::VectorXd::Zero(7)), std::logic_error);
  s.ask();
  CHECK_THROWS_WITH_AS(
      s.tell(Eigen::VectorXd::Zero(8)),
      doctest::Contains("SepCmaEs::tell: fitness has 8 values but the last ask() returned 7"),
      std::invalid_argument);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(7);
  f(0) = std::nan("");
  CHECK_THROWS_WITH_AS(s.tell(f), doctest::Contains("fitness(0) is NaN"), std::invalid_argument);
}

TEST_CASE("SepCmaEs solves sphere to 1e-10 in n = 2, 5, 10") {
  // Measured (seed 1): 264, 808, 1380 evaluations.
  const int dims[] = {2, 5, 10};
  const long limits[] = {360, 1100, 1900};
  for (int c = 0; c < 3; ++c) {
    SepCmaesOptions o;
    o.sigma0 = 0.5;
    SepCmaEs s(Eigen::VectorXd::Ones(dims[c]), o);
    const long evals = run_until(s, sphere, 1e-10);
    MESSAGE("sphere n=" << dims[c] << ": " << evals << " evaluations");
    CHECK(s.best_fitness() <= 1e-10);
    CHECK(evals <= limits[c]);
  }
}

TEST_CASE("SepCmaEs solves Rosenbrock to 1e-8 in n = 2, 5, 10") {
  // Rosenbrock is not separable, so a diagonal C is slower than CmaEs here.
  const int dims[] = {2, 5, 10};
  // Measured (seed 1): 19062, 65432, 79600 evaluations (CmaEs: 660, 2344, 6840).
  const long limits[] = {25000, 85000, 105000};
  for (int c = 0; c < 3; ++c) {
    SepCmaesOptions o;
    o.sigma0 = 0.5;
    SepCmaEs s(Eigen::VectorXd::Zero(dims[c]), o);
    const long evals = run_until(s, rosenbrock, 1e-8);
    MESSAGE("rosenbrock n=" << dims[c] << ": " << evals << " evaluations");
    CHECK(s.best_fitness() <= 1e-8);
    CHECK(evals <= limits[c]);
    CHECK((s.best() - Eigen::VectorXd::Ones(dims[c])).norm() < 1e-3);
  }
}

TEST_CASE("SepCmaEs solves a 1000-d separable ellipsoid (condition 1e4)") {
  const int n = 1000;
  const Objective f = separable_ellipsoid(n, 1e4);
  SepCmaesOptions o;
  o.sigma0 = 0.5;
  SepCmaEs s(Eigen::VectorXd::Ones(n), o);
  const double f0 = f(Eigen::VectorXd::Ones(n));
  const long evals = run_until(s, f, 1e-8 * f0);
  MESSAGE("separable ellipsoid n=1000: " << evals << " evaluations, f0 = " << f0);
  CHECK(s.best_fitness() <= 1e-8 * f0);
  CHECK(evals <= 250000);  // measured (seed 1): 184752
  // The learned variances follow the inverse curvature: first/last coordinate ratio ~ 1e4.
  CHECK(s.variances()(0) / s.variances()(n - 1) > 1e3);
}

TEST_CASE("SepCmaEs works at the policy size n = 1.4e5") {
  const int n = 140000;
  SepCmaesOptions o;
  o.sigma0 = 0.002;  // about the progress-optimal step ||x|| mueff / n on this sphere
  SepCmaEs s(Eigen::VectorXd::Constant(n, 0.1), o);
  CHECK(s.population() == 39);
  const double f0 = sphere(s.mean());
  for (int g = 0; g < 2; ++g) {  // each candidate a window of the noise table
    const Eigen::MatrixXd X = s.ask();
    REQUIRE(X.rows() == n);
    REQUIRE(X.cols() == 39);
    s.tell(score(sphere, X));
  }
  CHECK(s.evaluations() == 2 * 39);
  CHECK(sphere(s.mean()) < f0);
}

TEST_CASE("SepCmaEs: same seed, same run") {
  SepCmaesOptions o;
  o.max_generations = 40;
  SepCmaEs a(Eigen::VectorXd::Zero(8), o), b(Eigen::VectorXd::Zero(8), o);
  run_until(a, rosenbrock, -1.0);
  run_until(b, rosenbrock, -1.0);
  CHECK((a.mean() - b.mean()).norm() == 0.0);
  CHECK((a.variances() - b.variances()).norm() == 0.0);
  o.seed = 77;
  SepCmaEs c(Eigen::VectorXd::Zero(8), o);
  run_until(c, rosenbrock, -1.0);
  CHECK((a.mean() - c.mean()).norm() > 0.0);
}

TEST_CASE("SepCmaEs resumes bit-identically from a saved state (also mid-generation)") {
  SepCmaesOptions o;
  o.max_generations = 80;
  o.tol_fun = 1e-3;
  o.ipop_restarts = 3;
  SepCmaEs a(Eigen::VectorXd::Zero(6), o);
  for (int g = 0; g < 25; ++g) a.tell(score(rosenbrock, a.ask()));
  const std::string between = a.save_state();
  a.ask();
  const std::string mid = a.save_state();
  run_until(a, rosenbrock, -1.0);
  for (const std::string* bytes : {&between, &mid}) {
    SepCmaEs b(Eigen::VectorXd::Zero(6), o);
    b.load_state(*bytes);
    run_until(b, rosenbrock, -1.0);
    CHECK((a.mean() - b.mean()).norm() == 0.0);
    CHECK(a.sigma() == b.sigma());
    CHECK((a.variances() - b.variances()).norm() == 0.0);
    CHECK(a.evaluations() == b.evaluations());
    CHECK(a.restarts() == b.restarts());
    CHECK(a.termination() == b.termination());
  }
  SepCmaEs other(Eigen::VectorXd::Zero(7), o);
  CHECK_THROWS_WITH_AS(other.load_state(between), doctest::Contains("dimension 6"), std::runtime_error);
}

TEST_CASE("SepCmaEs IPOP doubles the population after a convergence stop") {
  SepCmaesOptions o;
  o.tol_fun = 1e-6;
  o.ipop_restarts = 1;
  SepCmaEs s(Eigen::VectorXd::Ones(3), o);
  const int lambda0 = s.population();
  run_until(s, sphere, -1.0);
  CHECK(s.restarts() == 1);
  CHECK(s.population() == 2 * lambda0);
  CHECK(s.stop());
}

TEST_CASE("SepCmaEs: z_k is the noise-table window at the k-th offset") {
  SepCmaesOptions o;
  o.population = 5;
  o.sigma0 = 0.2;
  o.noise_table_size = 40;
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(4, 0.5);
  SepCmaEs s(x0, o);
  const Eigen::MatrixXd X = s.ask();
  REQUIRE(s.noise_offsets().size() == 5);
  std::mt19937_64 rng(o.seed);
  for (int k = 0; k < 5; ++k) {
    const long offset = s.noise_offsets()[static_cast<std::size_t>(k)];
    CHECK(offset == static_cast<long>(rng() % 37));  // 40 - 4 + 1 windows
    CHECK((X.col(k) - (x0 + 0.2 * s.noise_table().window(offset, 4).cast<double>())).norm() < 1e-15);
  }
  o.noise_table_size = 3;
  CHECK_THROWS_WITH_AS(SepCmaEs(x0, o), doctest::Contains("noise_table_size = 3 is below n = 4"),
                       std::invalid_argument);
}
