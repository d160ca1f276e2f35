#include "salsa/train/cmaes.hpp"

#include <doctest/doctest.h>

#include <Eigen/Dense>

#include <cmath>
#include <functional>
#include <random>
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

// Runs ask/tell until stop() or the best fitness is <= target; returns evaluations used.
long run_until(SearchStrategy& s, const Objective& f, double target) {
  while (!s.stop() && s.best_fitness() > target) s.tell(score(f, s.ask()));
  return s.evaluations();
}

// Ellipsoid with condition 1e6 in a random rotation: f(x) = sum 10^(6 i/(n-1)) (R x)_i^2.
Objective rotated_ellipsoid(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd g(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) g(i, j) = normal(rng);
  const Eigen::MatrixXd rot = Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
  Eigen::VectorXd scale(n);
  for (int i = 0; i < n; ++i) scale(i) = std::pow(10.0, 6.0 * i / (n - 1));
  return
      [rot, scale](const Eigen::VectorXd& x) { return (scale.array() * (rot * x).array().square()).sum(); };
}

}  // namespace

TEST_CASE("CmaesOptions: each rule names its field") {
  std::string error;
  CHECK(CmaesOptions{}.is_valid(&error));
  auto fails = [&](CmaesOptions o, const char* field) {
    std::string e;
    CHECK_FALSE(o.is_valid(&e));
    CHECK_MESSAGE(e.find(field) != std::string::npos, e);
  };
  CmaesOptions o;
  o.population = 1;
  fails(o, "CmaesOptions::population");
  o = {};
  o.sigma0 = 0.0;
  fails(o, "CmaesOptions::sigma0");
  o = {};
  o.max_evaluations = -1;
  fails(o, "CmaesOptions::max_evaluations");
  o = {};
  o.max_generations = -1;
  fails(o, "CmaesOptions::max_generations");
  o = {};
  o.target_fitness = std::nan("");
  fails(o, "CmaesOptions::target_fitness");
  o = {};
  o.tol_fun = -1.0;
  fails(o, "CmaesOptions::tol_fun");
  o = {};
  o.tol_x = -1.0;
  fails(o, "CmaesOptions::tol_x");
  o = {};
  o.tol_x_up = -1.0;
  fails(o, "CmaesOptions::tol_x_up");
  o = {};
  o.tol_condition = -1.0;
  fails(o, "CmaesOptions::tol_condition");
  o = {};
  o.eigen_interval = -1;
  fails(o, "CmaesOptions::eigen_interval");
  o = {};
  o.ipop_restarts = -1;
  fails(o, "CmaesOptions::ipop_restarts");
  o = {};
  o.ipop_restarts = 1;
  o.ipop_factor = 1.0;
  fails(o, "CmaesOptions::ipop_factor");
  o.ipop_restarts = 0;  // the factor is only checked when restarts are on
  CHECK(o.is_valid(nullptr));
  o = {};
  o.sigma0 = -1.0;
  CHECK_THROWS_WITH_AS(CmaEs(Eigen::VectorXd::Zero(3), o), doctest::Contains("CmaesOptions::sigma0"),
                       std::invalid_argument);
}

TEST_CASE("CMA parameters follow Hansen's Table 1") {
  CHECK(default_cma_population(10) == 10);  // 4 + floor(3 ln 10) = 4 + 6
  CHECK(default_cma_population(2) == 6);
  CHECK(default_cma_population(140000) == 39);
  const CmaParameters p = make_cma_parameters(10, 10);
  CHECK(p.mu == 5);
  CHECK(p.weights.sum() == doctest::Approx(1.0));
  CHECK(p.weights(0) > p.weights(4));
  CHECK(p.mueff == doctest::Approx(1.0 / p.weights.squaredNorm()));
  CHECK(p.c_sigma == doctest::Approx((p.mueff + 2) / (10 + p.mueff + 5)));
  CHECK(p.c_1 == doctest::Approx(2.0 / (11.3 * 11.3 + p.mueff)));
  CHECK(p.chi_n == doctest::Approx(std::sqrt(10.0) * (1 - 1 / 40.0 + 1 / 2100.0)));
}

TEST_CASE("CmaEs::ask is dimension x population, one candidate per column") {
  CmaEs s(Eigen::VectorXd::Constant(7, 2.0));
  CHECK(s.population() == 4 + 5);  // 4 + floor(3 ln 7)
  const Eigen::MatrixXd X = s.ask();
  CHECK(X.rows() == 7);
  CHECK(X.cols() == s.population());
  CHECK((s.ask() - X).norm() == 0.0);  // a second ask() before tell() repeats the population
  // Columns are distinct candidates around the mean, rows are coordinates.
  CHECK((X.col(0) - X.col(1)).norm() > 0.0);
  CHECK((X.rowwise().mean() - s.mean()).norm() < 3.0 * 0.3 * 7);
}

TEST_CASE("CmaEs::tell checks its input") {
  CmaEs s(Eigen::VectorXd::Zero(3));
  CHECK_THROWS_WITH_AS(s.tell(Eigen::VectorXd::Zero(s.population())), doctest::Contains("no pending ask"),
                       std::logic_error);
  const Eigen::MatrixXd X = s.ask();
  CHECK_THROWS_WITH_AS(s.tell(Eigen::VectorXd::Zero(X.cols() - 1)),
                       doctest::Contains("fitness has 6 values but the last ask() returned 7"),
                       std::invalid_argument);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(X.cols());
  f(2) = std::nan("");
  CHECK_THROWS_WITH_AS(s.tell(f), doctest::Contains("fitness(2) is NaN"), std::invalid_argument);
  f(2) = std::numeric_limits<double>::infinity();  // +inf is a legal (terrible) fitness
  CHECK_NOTHROW(s.tell(f));
}

TEST_CASE("CmaEs refuses what it cannot do") {
  CHECK_THROWS_WITH_AS(CmaEs(Eigen::VectorXd::Zero(CmaEs::kMaxDimension + 1)), doctest::Contains("SepCmaEs"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(CmaEs(Eigen::VectorXd{}), doctest::Contains("x0 is empty"), std::invalid_argument);
  Eigen::VectorXd bad = Eigen::VectorXd::Zero(2);
  bad(1) = std::nan("");
  CHECK_THROWS_WITH_AS(CmaEs{bad}, doctest::Contains("non-finite"), std::invalid_argument);
}

TEST_CASE("CmaEs solves sphere to 1e-10 in n = 2, 5, 10") {
  // Measured (seed 1): 312, 904, 1560 evaluations; the limits leave >= 25% margin.
  const int dims[] = {2, 5, 10};
  const long limits[] = {400, 1200, 2200};
  for (int c = 0; c < 3; ++c) {
    CmaesOptions o;
    o.sigma0 = 0.5;
    CmaEs s(Eigen::VectorXd::Ones(dims[c]), o);
    const long evals = run_until(s, sphere, 1e-10);
    MESSAGE("sphere n=" << dims[c] << ": " << evals << " evaluations");
    CHECK(s.best_fitness() <= 1e-10);
    CHECK(evals <= limits[c]);
    CHECK(s.mean().norm() < 1e-4);
  }
}

TEST_CASE("CmaEs solves Rosenbrock to 1e-10 in n = 2, 5, 10") {
  // Measured (seed 1): 660, 2344, 6840 evaluations.
  const int dims[] = {2, 5, 10};
  const long limits[] = {1000, 3500, 9000};
  for (int c = 0; c < 3; ++c) {
    CmaesOptions o;
    o.sigma0 = 0.5;
    CmaEs s(Eigen::VectorXd::Zero(dims[c]), o);
    const long evals = run_until(s, rosenbrock, 1e-10);
    MESSAGE("rosenbrock n=" << dims[c] << ": " << evals << " evaluations");
    CHECK(s.best_fitness() <= 1e-10);
    CHECK(evals <= limits[c]);
    CHECK((s.best() - Eigen::VectorXd::Ones(dims[c])).norm() < 1e-4);
  }
}

TEST_CASE("CmaEs learns a rotated ellipsoid (n = 10, condition 1e6)") {
  const Objective f = rotated_ellipsoid(10, 7);
  CmaesOptions o;
  o.sigma0 = 0.5;
  CmaEs s(Eigen::VectorXd::Ones(10), o);
  const long evals = run_until(s, f, 1e-10);
  MESSAGE("rotated ellipsoid n=10: " << evals << " evaluations");
  CHECK(s.best_fitness() <= 1e-10);
  CHECK(evals <= 8000);  // measured (seed 1): 5600
  // The learned C is ill-conditioned like the Hessian: condition close to 1e6.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(s.covariance());
  const double cond = eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff();
  CHECK(cond > 1e4);
}

TEST_CASE("CmaEs stops by itself (TolFun) and reports why") {
  CmaesOptions o;
  o.tol_fun = 1e-9;
  CmaEs s(Eigen::VectorXd::Ones(4), o);
  run_until(s, sphere, -1.0);
  CHECK(s.stop());
  CHECK(s.termination() != SearchTermination::running);
  CHECK(s.stop_reason().find(std::string(to_string(s.termination()))) != std::string::npos);
  CHECK(s.best_fitness() < 1e-8);
  CHECK_THROWS_WITH_AS(s.ask(), doctest::Contains("has stopped"), std::logic_error);
}

TEST_CASE("CmaEs budgets: max_evaluations, max_generations, target_fitness") {
  CmaesOptions o;
  o.max_evaluations = 50;
  CmaEs a(Eigen::VectorXd::Ones(3), o);
  run_until(a, sphere, -1.0);
  CHECK(a.termination() == SearchTermination::max_evaluations);
  CHECK(a.evaluations() >= 50);
  CHECK(a.evaluations() < 50 + a.population());
  o = {};
  o.max_generations = 4;
  CmaEs b(Eigen::VectorXd::Ones(3), o);
  run_until(b, sphere, -1.0);
  CHECK(b.termination() == SearchTermination::max_generations);
  CHECK(b.generations() == 4);
  CHECK(b.log().size() == 4);
  o = {};
  o.target_fitness = 1e-3;
  CmaEs c(Eigen::VectorXd::Ones(3), o);
  run_until(c, sphere, -1.0);
  CHECK(c.termination() == SearchTermination::target_fitness);
  CHECK(c.best_fitness() <= 1e-3);
}

TEST_CASE("CmaEs log rows count generations and evaluations") {
  CmaEs s(Eigen::VectorXd::Ones(3));
  for (int g = 0; g < 5; ++g) s.tell(score(sphere, s.ask()));
  REQUIRE(s.log().size() == 5);
  const SearchLogRow& r = s.log().back();
  CHECK(r.generation == 5);
  CHECK(r.evaluations == 5 * s.population());
  CHECK(r.best_fitness <= r.mean_fitness);
  CHECK(r.best_ever == s.best_fitness());
  CHECK(r.sigma > 0.0);
  CHECK(sphere(s.best()) == s.best_fitness());
  CHECK(format_log_row(r).size() == format_log_header().size());
}

TEST_CASE("CmaEs IPOP doubles the population after each convergence stop") {
  CmaesOptions o;
  o.tol_fun = 1e-6;
  o.ipop_restarts = 2;
  CmaEs s(Eigen::VectorXd::Ones(3), o);
  const int lambda0 = s.population();
  run_until(s, sphere, -1.0);
  CHECK(s.restarts() == 2);
  CHECK(s.population() == 4 * lambda0);
  CHECK(s.restart_causes().size() == 2);
  CHECK(s.termination() != SearchTermination::running);
  CHECK(s.stop_reason().find("2 IPOP restarts") != std::string::npos);
}

TEST_CASE("CmaEs: same seed, same run, another seed, another run") {
  CmaesOptions o;
  o.max_generations = 30;
  CmaEs a(Eigen::VectorXd::Zero(5), o), b(Eigen::VectorXd::Zero(5), o);
  run_until(a, rosenbrock, -1.0);
  run_until(b, rosenbrock, -1.0);
  CHECK((a.mean() - b.mean()).norm() == 0.0);
  CHECK(a.best_fitness() == b.best_fitness());
  o.seed = 2;
  CmaEs c(Eigen::VectorXd::Zero(5), o);
  run_until(c, rosenbrock, -1.0);
  CHECK((a.mean() - c.mean()).norm() > 0.0);
}

TEST_CASE("CmaEs resumes bit-identically from a saved state (also mid-generation)") {
  CmaesOptions o;
  o.max_generations = 60;
  o.ipop_restarts = 1;
  o.eigen_interval = 3;
  CmaEs a(Eigen::VectorXd::Zero(6), o);
  for (int g = 0; g < 20; ++g) a.tell(score(rosenbrock, a.ask()));
  const std::string between = a.save_state();
  a.ask();
  const std::string mid = a.save_state();  // an ask() is pending
  run_until(a, rosenbrock, -1.0);

  for (const std::string* bytes : {&between, &mid}) {
    CmaEs b(Eigen::VectorXd::Zero(6), o);
    b.load_state(*bytes);
    run_until(b, rosenbrock, -1.0);
    CHECK((a.mean() - b.mean()).norm() == 0.0);
    CHECK(a.sigma() == b.sigma());
    CHECK((a.covariance() - b.covariance()).norm() == 0.0);
    CHECK(a.evaluations() == b.evaluations());
    CHECK(a.best_fitness() == b.best_fitness());
    CHECK(a.log().size() == b.log().size());
    CHECK(a.log().back().mean_fitness == b.log().back().mean_fitness);
  }
}

TEST_CASE("CmaEs::load_state rejects foreign or truncated states") {
  CmaEs a(Eigen::VectorXd::Zero(4));
  const std::string bytes = a.save_state();
  CmaEs wrong_n(Eigen::VectorXd::Zero(5));
  CHECK_THROWS_WITH_AS(wrong_n.load_state(bytes), doctest::Contains("dimension 4"), std::runtime_error);
  CmaesOptions o;
  o.seed = 9;
  CmaEs wrong_options(Eigen::VectorXd::Zero(4), o);
  CHECK_THROWS_WITH_AS(wrong_options.load_state(bytes), doctest::Contains("same options"),
                       std::runtime_error);
  CmaEs b(Eigen::VectorXd::Zero(4));
  CHECK_THROWS_WITH_AS(b.load_state(bytes.substr(0, bytes.size() / 2)), doctest::Contains("truncated"),
                       std::runtime_error);
  CHECK_THROWS_WITH_AS(b.load_state("garbage"), doctest::Contains("search state"), std::runtime_error);
  CHECK(b.generations() == 0);  // a failed load leaves the strategy as it was
}
