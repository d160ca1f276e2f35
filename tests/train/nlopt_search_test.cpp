#include "salsa/train/nlopt_search.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

using namespace salsa;

namespace {

using Objective = std::function<double(const Eigen::VectorXd&)>;

// Shifted sphere, optimum 0 at (0.5, ..., 0.5) (inside the box around x0 = 0).
double shifted_sphere(const Eigen::VectorXd& x) { return (x.array() - 0.5).square().sum(); }

// Rosenbrock, optimum 0 at (1, ..., 1).
double rosenbrock(const Eigen::VectorXd& x) {
  double f = 0.0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i)
    f += 100.0 * std::pow(x(i + 1) - x(i) * x(i), 2) + std::pow(1.0 - x(i), 2);
  return f;
}

// Runs ask/tell until stop() or best <= target; returns evaluations used.
long run_until(SearchStrategy& s, const Objective& f, double target) {
  while (!s.stop() && s.best_fitness() > target) {
    const Eigen::MatrixXd X = s.ask();
    s.tell(Eigen::VectorXd::Constant(1, f(X.col(0))));
  }
  return s.evaluations();
}

// Options with the box [-2, 2]^n around x0 = 0 and a 30000-evaluation budget.
NloptSearchOptions options_for(const std::string& algorithm) {
  NloptSearchOptions o;
  o.algorithm = algorithm;
  o.box_half_width = 2.0;
  o.max_evaluations = 30000;
  return o;
}

// One known-optimum case: algorithm, problem, n, target and evaluation limit.
struct Case {
  const char* algorithm;
  bool rosen;
  int n;
  double target;
  long limit;
};

}  // namespace

TEST_CASE("NloptSearchOptions: each rule names its field") {
  CHECK(NloptSearchOptions{}.is_valid(nullptr));
  auto fails = [](NloptSearchOptions o, const char* field) {
    std::string e;
    CHECK_FALSE(o.is_valid(&e));
    CHECK_MESSAGE(e.find(field) != std::string::npos, e);
  };
  NloptSearchOptions o;
  o.algorithm = "LD_SLSQP";
  fails(o, "NloptSearchOptions::algorithm");
  o = {};
  o.box_half_width = 0.0;
  fails(o, "NloptSearchOptions::box_half_width");
  o = {};
  o.initial_step = -1.0;
  fails(o, "NloptSearchOptions::initial_step");
  o = {};
  o.initial_step = 2.0;  // above box_half_width = 1
  fails(o, "NloptSearchOptions::initial_step");
  o = {};
  o.population = -1;
  fails(o, "NloptSearchOptions::population");
  o = {};
  o.max_evaluations = -1;
  fails(o, "NloptSearchOptions::max_evaluations");
  o = {};
  o.target_fitness = std::nan("");
  fails(o, "NloptSearchOptions::target_fitness");
  o = {};
  o.ftol_rel = -1.0;
  fails(o, "NloptSearchOptions::ftol_rel");
  o = {};
  o.ftol_abs = -1.0;
  fails(o, "NloptSearchOptions::ftol_abs");
  o = {};
  o.xtol_rel = -1.0;
  fails(o, "NloptSearchOptions::xtol_rel");
  o = {};
  o.xtol_abs = -1.0;
  fails(o, "NloptSearchOptions::xtol_abs");
  o = {};
  o.max_memory_mb = 0.0;
  fails(o, "NloptSearchOptions::max_memory_mb");
}

TEST_CASE("an unknown algorithm name is an error listing the valid ones") {
  NloptSearchOptions o;
  o.algorithm = "GN_DIRECT";
  CHECK_THROWS_WITH_AS(
      NloptSearch(Eigen::VectorXd::Zero(2), o),
      doctest::Contains("must be one of GN_ESCH, GN_CRS2_LM, GN_ISRES, LN_SBPLX, LN_NELDERMEAD, "
                        "LN_BOBYQA, LN_COBYLA"),
      std::invalid_argument);
  CHECK(nlopt_search_algorithms().size() == 7);
  CHECK_THROWS_AS(nlopt_footprint("nope", 3, 0), std::invalid_argument);
}

TEST_CASE("NloptSearch::ask is dimension x 1, tell checks its input") {
  NloptSearch s(Eigen::VectorXd::Zero(4), options_for("LN_BOBYQA"));
  CHECK(s.population() == 1);
  CHECK_THROWS_WITH_AS(s.tell(Eigen::VectorXd::Zero(1)), doctest::Contains("no pending ask"),
                       std::logic_error);
  const Eigen::MatrixXd X = s.ask();
  CHECK(X.rows() == 4);
  CHECK(X.cols() == 1);
  CHECK((s.ask() - X).norm() == 0.0);  // repeated ask() before tell() returns the same point
  CHECK_THROWS_WITH_AS(
      s.tell(Eigen::VectorXd::Zero(2)),
      doctest::Contains("NloptSearch::tell: fitness has 2 values but the last ask() returned 1"),
      std::invalid_argument);
  CHECK_THROWS_WITH_AS(s.tell(Eigen::VectorXd::Constant(1, std::nan(""))), doctest::Contains("NaN"),
                       std::invalid_argument);
  s.tell(Eigen::VectorXd::Constant(1, 3.0));
  CHECK(s.evaluations() == 1);
  CHECK(s.best_fitness() == 3.0);
  CHECK((s.best() - X.col(0)).norm() == 0.0);
  CHECK((s.lower_bounds().array() == -2.0).all());
  CHECK((s.upper_bounds().array() == 2.0).all());
  CHECK(std::isnan(s.sigma()));
}

TEST_CASE("each NLopt algorithm reaches known optima within a stated budget") {
  // Box [-2, 2]^n around x0 = 0, seed 1. Limits are the measured evaluations plus
  // >= 25% margin; targets are what each algorithm reaches (see docs/search.md).
  const Case cases[] = {
      {"LN_BOBYQA", false, 2, 1e-8, 20},        {"LN_BOBYQA", false, 5, 1e-8, 30},
      {"LN_BOBYQA", false, 10, 1e-8, 40},       {"LN_BOBYQA", true, 2, 1e-8, 150},
      {"LN_BOBYQA", true, 5, 1e-8, 450},        {"LN_BOBYQA", true, 10, 1e-8, 1000},
      {"LN_NELDERMEAD", false, 2, 1e-8, 80},    {"LN_NELDERMEAD", false, 5, 1e-8, 260},
      {"LN_NELDERMEAD", false, 10, 1e-8, 1200}, {"LN_NELDERMEAD", true, 2, 1e-8, 180},
      {"LN_NELDERMEAD", true, 5, 1e-8, 800},    {"LN_NELDERMEAD", true, 10, 1e-8, 3800},
      {"LN_SBPLX", false, 2, 1e-8, 30},         {"LN_SBPLX", false, 5, 1e-8, 200},
      {"LN_SBPLX", false, 10, 1e-8, 550},       {"LN_SBPLX", true, 2, 1e-8, 320},
      {"LN_COBYLA", false, 2, 1e-8, 60},        {"LN_COBYLA", false, 5, 1e-8, 140},
      {"LN_COBYLA", false, 10, 1e-8, 340},      {"LN_COBYLA", true, 2, 1e-6, 11000},
      {"GN_CRS2_LM", false, 2, 1e-8, 720},      {"GN_CRS2_LM", false, 5, 1e-8, 2900},
      {"GN_CRS2_LM", false, 10, 1e-8, 7100},    {"GN_CRS2_LM", true, 2, 1e-4, 700},
      {"GN_CRS2_LM", true, 5, 1e-8, 6800},      {"GN_ISRES", false, 2, 1e-8, 5800},
      {"GN_ISRES", true, 2, 1e-6, 9000},        {"GN_ESCH", false, 2, 1e-6, 10700},
      {"GN_ESCH", false, 5, 1e-4, 10800},       {"GN_ESCH", true, 2, 1e-2, 150},
  };
  for (const Case& c : cases) {
    NloptSearch s(Eigen::VectorXd::Zero(c.n), options_for(c.algorithm));
    const long evals = run_until(s, c.rosen ? Objective(rosenbrock) : Objective(shifted_sphere), c.target);
    const Eigen::VectorXd optimum = Eigen::VectorXd::Constant(c.n, c.rosen ? 1.0 : 0.5);
    MESSAGE(std::string(c.algorithm) << (c.rosen ? " rosenbrock" : " sphere") << " n=" << c.n << " to "
                                     << c.target << ": " << evals
                                     << " evaluations, |x - x*| = " << (s.best() - optimum).norm());
    CHECK_MESSAGE(s.best_fitness() <= c.target, std::string(c.algorithm)
                                                    << " n=" << c.n << ": " << s.stop_reason());
    CHECK(evals <= c.limit);
  }
}

TEST_CASE("NloptSearch refuses infeasible dimensions, saying why and what works") {
  const Eigen::VectorXd big = Eigen::VectorXd::Zero(140000);
  for (const char* alg : {"LN_BOBYQA", "LN_COBYLA", "LN_NELDERMEAD", "GN_CRS2_LM", "GN_ISRES"}) {
    NloptSearchOptions o;
    o.algorithm = alg;
    CHECK_THROWS_WITH_AS(NloptSearch(big, o), doctest::Contains("max_memory_mb"), std::invalid_argument);
    try {
      NloptSearch s(big, o);
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      CHECK(m.find("fits up to n = ") != std::string::npos);
      CHECK(m.find("LN_SBPLX") != std::string::npos);
      CHECK(m.find("SepCmaEs") != std::string::npos);
    }
  }
  // The chosen limits at the default 1024 MB (see docs/search.md).
  CHECK(nlopt_max_dimension("LN_BOBYQA", 0, 1024.0) == 4228);
  CHECK(nlopt_max_dimension("LN_COBYLA", 0, 1024.0) == 4377);
  CHECK(nlopt_max_dimension("LN_NELDERMEAD", 0, 1024.0) == 11579);
  CHECK(nlopt_max_dimension("GN_CRS2_LM", 0, 1024.0) == 3659);
  CHECK(nlopt_max_dimension("GN_ISRES", 0, 1024.0) == 1830);
  CHECK(nlopt_max_dimension("GN_ESCH", 0, 1024.0) > 1000000);
  CHECK(nlopt_max_dimension("LN_SBPLX", 0, 1024.0) > 1000000);
  // A budget below the initial design: BOBYQA's 2n + 1 interpolation points.
  NloptSearchOptions o;
  o.algorithm = "LN_BOBYQA";
  o.max_evaluations = 100;
  CHECK_THROWS_WITH_AS(NloptSearch(Eigen::VectorXd::Zero(100), o), doctest::Contains("evaluates 201 points"),
                       std::invalid_argument);
  o.algorithm = "GN_ISRES";  // 20 (n + 1) = 60 at n = 2
  o.max_evaluations = 50;
  CHECK_THROWS_WITH_AS(NloptSearch(Eigen::VectorXd::Zero(2), o), doctest::Contains("evaluates 60 points"),
                       std::invalid_argument);
  o = {};
  o.algorithm = "LN_BOBYQA";
  CHECK_THROWS_WITH_AS(NloptSearch(Eigen::VectorXd::Zero(1), o), doctest::Contains("n >= 2"),
                       std::invalid_argument);
  o.algorithm = "GN_CRS2_LM";
  o.population = 3;
  CHECK_THROWS_WITH_AS(NloptSearch(Eigen::VectorXd::Zero(5), o), doctest::Contains("below n + 1 = 6"),
                       std::invalid_argument);
}

TEST_CASE("LN_SBPLX runs at the policy size n = 1.4e5") {
  NloptSearchOptions o;
  o.algorithm = "LN_SBPLX";
  o.max_evaluations = 20;
  NloptSearch s(Eigen::VectorXd::Constant(140000, 0.1), o);
  run_until(s, shifted_sphere, -1.0);
  CHECK(s.termination() == SearchTermination::max_evaluations);
  CHECK(s.evaluations() == 20);
  CHECK(s.best_fitness() <= shifted_sphere(Eigen::VectorXd::Constant(140000, 0.1)));
}

TEST_CASE("NloptSearch budget, target and convergence stops carry a reason") {
  NloptSearchOptions o = options_for("GN_ESCH");
  o.max_evaluations = 75;
  NloptSearch a(Eigen::VectorXd::Zero(3), o);
  run_until(a, shifted_sphere, -1.0);
  CHECK(a.termination() == SearchTermination::max_evaluations);
  CHECK(a.evaluations() == 75);  // force_stop on the 75th value: exact, no overshoot
  CHECK(a.stop_reason().find("budget of 75") != std::string::npos);
  CHECK_THROWS_WITH_AS(a.ask(), doctest::Contains("has stopped"), std::logic_error);

  o = options_for("LN_NELDERMEAD");
  o.target_fitness = 1e-3;
  NloptSearch b(Eigen::VectorXd::Zero(3), o);
  run_until(b, shifted_sphere, -1.0);
  CHECK(b.termination() == SearchTermination::target_fitness);
  CHECK(b.best_fitness() <= 1e-3);

  NloptSearch c(Eigen::VectorXd::Zero(3), options_for("LN_BOBYQA"));
  run_until(c, shifted_sphere, -1.0);
  CHECK(c.termination() == SearchTermination::solver_converged);
  CHECK(c.stop_reason().find("xtol") != std::string::npos);
  CHECK(c.mean() == c.best());
}

TEST_CASE("NloptSearch survives hostile fitness values") {
  // +inf everywhere: every algorithm must end or keep asking; nothing may hang or escape.
  for (const std::string& alg : nlopt_search_algorithms()) {
    NloptSearchOptions o = options_for(alg);
    o.max_evaluations = 300;
    NloptSearch s(Eigen::VectorXd::Zero(3), o);
    while (!s.stop()) {
      s.ask();
      s.tell(Eigen::VectorXd::Constant(1, std::numeric_limits<double>::infinity()));
    }
    MESSAGE(alg << " on +inf: " << to_string(s.termination()) << " after " << s.evaluations() << " ("
                << s.stop_reason() << ")");
    CHECK(s.evaluations() <= 300);
    CHECK(!s.stop_reason().empty());
  }
}

TEST_CASE("NloptSearch joins its worker when destroyed mid-run") {
  for (const std::string& alg : nlopt_search_algorithms()) {
    {
      NloptSearch s(Eigen::VectorXd::Zero(3), options_for(alg));  // destroyed while NLopt waits for point 1
    }
    {
      NloptSearch s(Eigen::VectorXd::Zero(3), options_for(alg));
      for (int k = 0; k < 10; ++k) s.tell(Eigen::VectorXd::Constant(1, shifted_sphere(s.ask().col(0))));
      s.ask();  // destroyed with an ask() pending
    }
  }
  CHECK(true);  // reaching this line is the test: no hang, no terminate()
}

TEST_CASE("NloptSearch: same seed, same points, also when two runs interleave") {
  for (const char* alg : {"GN_ESCH", "GN_CRS2_LM", "GN_ISRES"}) {
    NloptSearchOptions o = options_for(alg);
    o.max_evaluations = 400;
    NloptSearch a(Eigen::VectorXd::Zero(4), o), b(Eigen::VectorXd::Zero(4), o);
    while (!a.stop() && !b.stop()) {  // the two workers alternate: NLopt's RNG must be per thread
      const Eigen::MatrixXd xa = a.ask(), xb = b.ask();
      REQUIRE((xa - xb).norm() == 0.0);
      a.tell(Eigen::VectorXd::Constant(1, rosenbrock(xa.col(0))));
      b.tell(Eigen::VectorXd::Constant(1, rosenbrock(xb.col(0))));
    }
    CHECK(a.evaluations() == 400);
    CHECK(a.best_fitness() == b.best_fitness());
    o.seed = 2;
    NloptSearch c(Eigen::VectorXd::Zero(4), o);
    run_until(c, rosenbrock, -1.0);
    CHECK(c.best_fitness() != a.best_fitness());
  }
}

TEST_CASE("NloptSearch resumes bit-identically by replaying its history") {
  for (const char* alg : {"LN_BOBYQA", "GN_CRS2_LM", "LN_SBPLX"}) {
    NloptSearchOptions o = options_for(alg);
    o.max_evaluations = 300;
    NloptSearch a(Eigen::VectorXd::Zero(3), o);
    for (int k = 0; k < 40 && !a.stop(); ++k)
      a.tell(Eigen::VectorXd::Constant(1, rosenbrock(a.ask().col(0))));
    const std::string between = a.save_state();
    a.ask();
    const std::string mid = a.save_state();
    run_until(a, rosenbrock, -1.0);
    for (const std::string* bytes : {&between, &mid}) {
      NloptSearch b(Eigen::VectorXd::Zero(3), o);
      b.load_state(*bytes);
      CHECK(b.evaluations() == 40);
      run_until(b, rosenbrock, -1.0);
      CHECK(a.evaluations() == b.evaluations());
      CHECK((a.best() - b.best()).norm() == 0.0);
      CHECK(a.termination() == b.termination());
      CHECK(a.log().back().best_ever == b.log().back().best_ever);
    }
    // A tampered value makes NLopt ask for other points: the replay notices.
    std::string bad = between;
    // Layout tail: 40 values, hash count, 40 hashes, next-point hash, pending flag.
    // Flip the sign of value 21 (CRS2's first 40 points are its random population,
    // so there only the next-point hash can notice).
    const std::size_t at = bad.size() - 1 - 8 - 8 * 40 - 8 - 8 * 20 + 7;
    bad[at] = static_cast<char>(bad[at] ^ 0x80);
    NloptSearch c(Eigen::VectorXd::Zero(3), o);
    CHECK_THROWS_WITH_AS(c.load_state(bad), doctest::Contains("diverged"), std::runtime_error);
    CHECK(c.evaluations() == 0);  // untouched after the failed load
  }
}
