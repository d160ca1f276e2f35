// ARS on test functions with known optima, its rules, the top-b step worked by
// hand, a bit-exact resume, and the trainer through its registry entry.
#include "salsa/train/ars.hpp"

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

// Scores every column of X.
Eigen::VectorXd score(const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::MatrixXd& X) {
  Eigen::VectorXd v(X.cols());
  for (Eigen::Index k = 0; k < X.cols(); ++k) v(k) = f(X.col(k));
  return v;
}

// The error message of an invalid options struct.
std::string error_of(const ArsOptions& o) {
  std::string e;
  CHECK_FALSE(o.is_valid(&e));
  return e;
}

}  // namespace

TEST_CASE("ArsOptions: each rule names its field") {
  ArsOptions o;
  std::string e;
  CHECK(o.is_valid(&e));
  o.population = 3;
  CHECK(error_of(o).find("ArsOptions::population") != std::string::npos);
  o = {};
  o.population = 8;
  o.top_directions = 5;
  CHECK(error_of(o).find("ArsOptions::top_directions") != std::string::npos);
  o = {};
  o.top_directions = -1;
  CHECK(error_of(o).find("ArsOptions::top_directions") != std::string::npos);
  o = {};
  o.step_size = 0;
  CHECK(error_of(o).find("ArsOptions::step_size") != std::string::npos);
  o = {};
  o.noise = 2000;
  CHECK(error_of(o).find("ArsOptions::noise") != std::string::npos);
  o = {};
  o.max_evaluations = -1;
  CHECK(error_of(o).find("ArsOptions::max_evaluations") != std::string::npos);
  o = {};
  o.max_generations = -1;
  CHECK(error_of(o).find("ArsOptions::max_generations") != std::string::npos);
  o = {};
  o.target_fitness = std::nan("");
  CHECK(error_of(o).find("ArsOptions::target_fitness") != std::string::npos);
  o = {};
  o.noise_table_size = -1;
  CHECK(error_of(o).find("ArsOptions::noise_table_size") != std::string::npos);
  o = {};
  o.noise_table_size = 3;
  CHECK_THROWS_WITH_AS(Ars(Eigen::VectorXd::Zero(5), o), doctest::Contains("is below n = 5"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(Ars(Eigen::VectorXd(), ArsOptions{}), doctest::Contains("x0 is empty"),
                       std::invalid_argument);
}

TEST_CASE("Ars: mirrored columns, b resolved, one step worked by hand") {
  ArsOptions o;
  o.population = 6;  // N = 3
  o.top_directions = 2;
  o.noise = 0.1;
  o.step_size = 0.5;
  o.noise_table_size = 64;
  Ars s(Eigen::VectorXd::Zero(4), o);
  CHECK(s.top_directions() == 2);
  const Eigen::MatrixXd X = s.ask();
  REQUIRE(X.rows() == 4);
  REQUIRE(X.cols() == 6);
  CHECK((X.col(0) + X.col(1)).norm() == 0.0);  // M = 0: +/- pairs
  const Eigen::VectorXd d0 = X.col(0) / 0.1, d1 = X.col(2) / 0.1, d2 = X.col(4) / 0.1;
  // Returns r = -f: direction 0: (1, -1), direction 1: (5, 4), direction 2: (0, 3).
  Eigen::VectorXd f(6);
  f << -1, 1, -5, -4, 0, -3;
  s.tell(f);
  // max: 1, 5, 3 -> top 2 are directions 1 and 2; returns used {5, 4, 0, 3}: mean 3, std sqrt(14/4).
  const double sigma_r = std::sqrt((4.0 + 1.0 + 9.0 + 0.0) / 4.0);
  CHECK(s.last_return_std() == doctest::Approx(sigma_r).epsilon(1e-15));
  const Eigen::VectorXd expected = 0.5 / (2.0 * sigma_r) * ((5.0 - 4.0) * d1 + (0.0 - 3.0) * d2);
  CHECK((s.mean() - expected).norm() < 1e-12);
  (void)d0;
  // Equal returns: sigma_R = 0, no step.
  const Eigen::VectorXd before = s.mean();
  s.ask();
  s.tell(Eigen::VectorXd::Constant(6, 2.0));
  CHECK(s.last_return_std() == 0.0);
  CHECK(s.mean() == before);
  // A failed candidate (+inf) counts as the worst finite one; all failed: no step.
  s.ask();
  s.tell(Eigen::VectorXd::Constant(6, std::numeric_limits<double>::infinity()));
  CHECK(s.mean() == before);
}

TEST_CASE("Ars reaches the shifted-sphere optimum 0.5 (V1-t with b = N / 2, and V1) in n = 2, 10") {
  // N = 8 directions; a numpy model of the same algorithm (Gaussian directions) reaches f = 0 in
  // < 2000 generations at these settings, while b = 2 of 8 stalls near 1e-3 at n = 10.
  for (int n : {2, 10}) {
    for (int top : {0, 8}) {
      CAPTURE(n);
      CAPTURE(top);
      ArsOptions o;
      o.population = 16;
      o.top_directions = top;
      o.noise = 0.05;
      o.step_size = 0.01;
      o.max_generations = 2000;
      Ars s(Eigen::VectorXd::Zero(n), o);
      CHECK(s.top_directions() == (top == 0 ? 4 : 8));
      while (!s.stop() && shifted_sphere(s.mean()) > 1e-10) s.tell(score(shifted_sphere, s.ask()));
      MESSAGE("n = " << n << ", b = " << s.top_directions() << ": " << s.generations() << " generations");
      CHECK(shifted_sphere(s.mean()) <= 1e-10);
      CHECK(s.termination() == SearchTermination::running);
    }
  }
}

TEST_CASE("Ars: same seed, same run, resume is bit-identical (pending ask included)") {
  ArsOptions o;
  o.max_generations = 50;
  o.noise = 0.05;
  Ars a(Eigen::VectorXd::Zero(6), o), b(Eigen::VectorXd::Zero(6), o);
  for (int g = 0; g < 10; ++g) a.tell(score(shifted_sphere, a.ask()));
  const std::string between = a.save_state();
  a.ask();
  const std::string mid = a.save_state();
  while (!a.stop()) a.tell(score(shifted_sphere, a.ask()));
  while (!b.stop()) b.tell(score(shifted_sphere, b.ask()));
  CHECK(a.mean() == b.mean());
  CHECK(a.stop_reason() == "max_generations after " + std::to_string(50 * a.population()) + " evaluations");
  for (const std::string* bytes : {&between, &mid}) {
    Ars c(Eigen::VectorXd::Zero(6), o);
    c.load_state(*bytes);
    while (!c.stop()) c.tell(score(shifted_sphere, c.ask()));
    CHECK(c.mean() == a.mean());
    CHECK(c.best() == a.best());
    CHECK(c.evaluations() == a.evaluations());
  }
  o.seed = 3;
  Ars d(Eigen::VectorXd::Zero(6), o);
  CHECK_THROWS_WITH_AS(d.load_state(between), doctest::Contains("same options"), std::runtime_error);
}

TEST_CASE("ars trainer: registry entry, --top-directions and --step-size checked") {
  const TrainerRegistry registry = builtin_trainers();
  const TrainerEntry* e = registry.find("ars");
  REQUIRE(e != nullptr);
  CHECK(e->family == "search");
  TrainerConfig c;
  c.trainer = "ars";
  c.values["top-directions"] = "-2";
  CHECK(e->is_valid(c).find("ArsOptions::top_directions") != std::string::npos);
  c.values["top-directions"] = "2";
  c.values["step-size"] = "0";
  CHECK(e->is_valid(c).find("ArsOptions::step_size") != std::string::npos);
}
