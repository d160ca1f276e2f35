// SNES on test functions with known optima, its utilities and one update worked
// by hand, its rules, a bit-exact resume, and the registry entry.
#include "salsa/train/snes.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "salsa/train/search_trainer.hpp"
#include "salsa/train/trainer_registry.hpp"

using namespace salsa;

namespace {

// f(x) = sum (x_i - 0.5)^2, optimum 0 at x = 0.5.
double shifted_sphere(const Eigen::VectorXd& x) { return (x.array() - 0.5).square().sum(); }

// Rosenbrock, optimum 0 at (1, ..., 1).
double rosenbrock(const Eigen::VectorXd& x) {
  double f = 0.0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i)
    f += 100.0 * std::pow(x(i + 1) - x(i) * x(i), 2) + std::pow(1.0 - x(i), 2);
  return f;
}

// Scores every column of X.
Eigen::VectorXd score(const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::MatrixXd& X) {
  Eigen::VectorXd v(X.cols());
  for (Eigen::Index k = 0; k < X.cols(); ++k) v(k) = f(X.col(k));
  return v;
}

std::string error_of(const SnesOptions& o) {
  std::string e;
  CHECK_FALSE(o.is_valid(&e));
  return e;
}

}  // namespace

TEST_CASE("NES utilities: worked by hand for lambda = 4, ties share, sum 0") {
  // ln 3 - ln 1, ln 3 - ln 2, 0, 0 -> normalised, minus 1/4.
  const double a = std::log(3.0), b = std::log(3.0) - std::log(2.0), sum = a + b;
  Eigen::VectorXd f(4);
  f << 3.0, 1.0, 4.0, 2.0;  // ranks 3, 1, 4, 2
  const Eigen::VectorXd u = nes_utilities(f);
  CHECK(u(1) == doctest::Approx(a / sum - 0.25));
  CHECK(u(3) == doctest::Approx(b / sum - 0.25));
  CHECK(u(0) == doctest::Approx(-0.25));
  CHECK(u(2) == doctest::Approx(-0.25));
  CHECK(std::abs(u.sum()) < 1e-15);
  f << 1.0, 1.0, 4.0, 2.0;  // the best two tie
  const Eigen::VectorXd t = nes_utilities(f);
  CHECK(t(0) == doctest::Approx(0.5 * (a + b) / sum - 0.25));
  CHECK(t(0) == t(1));
}

TEST_CASE("SnesOptions: each rule names its field") {
  SnesOptions o;
  std::string e;
  CHECK(o.is_valid(&e));
  o.population = 1;
  CHECK(error_of(o).find("SnesOptions::population") != std::string::npos);
  o = {};
  o.sigma0 = 0;
  CHECK(error_of(o).find("SnesOptions::sigma0") != std::string::npos);
  o.sigma0 = 1e4;
  CHECK(error_of(o).find("SnesOptions::sigma0") != std::string::npos);
  o = {};
  o.eta_mu = 0;
  CHECK(error_of(o).find("SnesOptions::eta_mu") != std::string::npos);
  o = {};
  o.eta_sigma = -1;
  CHECK(error_of(o).find("SnesOptions::eta_sigma") != std::string::npos);
  o = {};
  o.max_evaluations = -1;
  CHECK(error_of(o).find("SnesOptions::max_evaluations") != std::string::npos);
  o = {};
  o.max_generations = -1;
  CHECK(error_of(o).find("SnesOptions::max_generations") != std::string::npos);
  o = {};
  o.target_fitness = std::nan("");
  CHECK(error_of(o).find("SnesOptions::target_fitness") != std::string::npos);
  o = {};
  o.noise_table_size = -1;
  CHECK(error_of(o).find("SnesOptions::noise_table_size") != std::string::npos);
  o = {};
  o.noise_table_size = 2;
  CHECK_THROWS_WITH_AS(Snes(Eigen::VectorXd::Zero(3), o), doctest::Contains("is below n = 3"),
                       std::invalid_argument);
}

TEST_CASE("Snes: defaults of Wierstra 2014 Table 1, one update worked by hand") {
  SnesOptions o;
  o.population = 4;
  o.sigma0 = 0.5;
  o.noise_table_size = 32;
  Snes s(Eigen::VectorXd::Constant(3, 1.0), o);
  CHECK(s.eta_sigma() == doctest::Approx((3.0 + std::log(3.0)) / (5.0 * std::sqrt(3.0))));
  CHECK(Snes(Eigen::VectorXd::Zero(100)).population() ==
        4 + static_cast<int>(std::floor(3 * std::log(100.0))));
  const Eigen::MatrixXd X = s.ask();
  Eigen::VectorXd f(4);
  f << 3.0, 1.0, 4.0, 2.0;
  const Eigen::VectorXd u = nes_utilities(f);
  Eigen::VectorXd gm = Eigen::VectorXd::Zero(3), gs = Eigen::VectorXd::Zero(3);
  for (int k = 0; k < 4; ++k) {
    const Eigen::VectorXd z = (X.col(k).array() - 1.0) / 0.5;
    gm += u(k) * z;
    gs += u(k) * (z.array().square() - 1.0).matrix();
  }
  s.tell(f);
  CHECK((s.mean() - (Eigen::VectorXd::Constant(3, 1.0) + 0.5 * gm)).norm() < 1e-12);
  CHECK((s.sigmas() - 0.5 * (0.5 * s.eta_sigma() * gs).array().exp().matrix()).norm() < 1e-12);
  CHECK(s.sigma() == doctest::Approx(std::exp(s.sigmas().array().log().mean())));
}

TEST_CASE("Snes reaches the shifted-sphere optimum and follows the Rosenbrock valley") {
  for (int n : {2, 10}) {
    CAPTURE(n);
    SnesOptions o;
    o.sigma0 = 0.3;
    o.max_evaluations = 200000;
    Snes s(Eigen::VectorXd::Zero(n), o);
    while (!s.stop() && shifted_sphere(s.mean()) > 1e-10) s.tell(score(shifted_sphere, s.ask()));
    CHECK(shifted_sphere(s.mean()) <= 1e-10);
    CHECK(s.evaluations() < 20000);
  }
  SnesOptions o;
  o.sigma0 = 0.3;
  o.max_evaluations = 400000;
  Snes r(Eigen::VectorXd::Zero(2), o);
  while (!r.stop() && rosenbrock(r.mean()) > 1e-6) r.tell(score(rosenbrock, r.ask()));
  CHECK(rosenbrock(r.mean()) <= 1e-6);
}

TEST_CASE("Snes: same seed, same run, resume is bit-identical (pending ask included)") {
  SnesOptions o;
  o.max_generations = 40;
  o.sigma0 = 0.3;
  Snes a(Eigen::VectorXd::Zero(5), o), b(Eigen::VectorXd::Zero(5), o);
  for (int g = 0; g < 10; ++g) a.tell(score(rosenbrock, a.ask()));
  const std::string between = a.save_state();
  a.ask();
  const std::string mid = a.save_state();
  while (!a.stop()) a.tell(score(rosenbrock, a.ask()));
  while (!b.stop()) b.tell(score(rosenbrock, b.ask()));
  CHECK(a.mean() == b.mean());
  for (const std::string* bytes : {&between, &mid}) {
    Snes c(Eigen::VectorXd::Zero(5), o);
    c.load_state(*bytes);
    while (!c.stop()) c.tell(score(rosenbrock, c.ask()));
    CHECK(c.mean() == a.mean());
    CHECK(c.sigmas() == a.sigmas());
    CHECK(c.best() == a.best());
  }
  o.seed = 3;
  Snes d(Eigen::VectorXd::Zero(5), o);
  CHECK_THROWS_WITH_AS(d.load_state(between), doctest::Contains("same options"), std::runtime_error);
}

TEST_CASE("snes trainer: registry entry, --eta-sigma checked") {
  const TrainerRegistry registry = builtin_trainers();
  const TrainerEntry* e = registry.find("snes");
  REQUIRE(e != nullptr);
  CHECK(e->family == "search");
  TrainerConfig c;
  c.trainer = "snes";
  c.values["eta-sigma"] = "-1";
  CHECK(e->is_valid(c).find("SnesOptions::eta_sigma") != std::string::npos);
}
