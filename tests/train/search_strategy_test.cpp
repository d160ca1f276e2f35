// The SearchStrategy contract, checked on every strategy through the base class.
#include "salsa/train/search_strategy.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "salsa/train/cmaes.hpp"
#include "salsa/train/nlopt_search.hpp"
#include "salsa/train/openai_es.hpp"
#include "salsa/train/sep_cmaes.hpp"

using namespace salsa;

namespace {

// One of each strategy, all at dimension n from x0 = 0.
std::vector<std::unique_ptr<SearchStrategy>> make_all(int n) {
  std::vector<std::unique_ptr<SearchStrategy>> all;
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
  all.push_back(std::make_unique<CmaEs>(x0));
  all.push_back(std::make_unique<SepCmaEs>(x0));
  all.push_back(std::make_unique<OpenAiEs>(x0));
  NloptSearchOptions o;
  o.algorithm = "LN_NELDERMEAD";
  all.push_back(std::make_unique<NloptSearch>(x0, o));
  return all;
}

// f(x) = sum (x_i - 0.3)^2 of every column.
Eigen::VectorXd score(const Eigen::MatrixXd& X) {
  return (X.array() - 0.3).square().colwise().sum().transpose();
}

}  // namespace

TEST_CASE("every strategy: ask() is dimension x population, one candidate per column") {
  for (auto& s : make_all(6)) {
    CAPTURE(s->name());
    const Eigen::MatrixXd X = s->ask();
    CHECK(X.rows() == s->dimension());
    CHECK(X.rows() == 6);
    CHECK(X.cols() == s->population());
    // Each column is a point: scoring column k alone gives fitness k.
    const Eigen::VectorXd f = score(X);
    for (Eigen::Index k = 0; k < X.cols(); ++k)
      CHECK(f(k) == doctest::Approx((X.col(k).array() - 0.3).square().sum()));
    s->tell(f);
    CHECK(s->evaluations() == X.cols());
    CHECK(s->generations() == 1);
    CHECK(s->log().size() == 1);
    CHECK(s->best_fitness() == f.minCoeff());
    CHECK(s->mean().size() == 6);
  }
}

TEST_CASE("every strategy: tell() with the wrong size throws and names the fix") {
  for (auto& s : make_all(3)) {
    CAPTURE(s->name());
    const Eigen::MatrixXd X = s->ask();
    CHECK_THROWS_WITH_AS(s->tell(Eigen::VectorXd::Zero(X.cols() + 1)),
                         doctest::Contains("pass one fitness value per column"), std::invalid_argument);
    CHECK_NOTHROW(s->tell(score(X)));  // the pending ask() survives the bad call
  }
}

TEST_CASE("every strategy: save_state/load_state continue identically through the base class") {
  auto a = make_all(4), b = make_all(4);
  for (std::size_t i = 0; i < a.size(); ++i) {
    CAPTURE(a[i]->name());
    for (int g = 0; g < 5; ++g) a[i]->tell(score(a[i]->ask()));
    b[i]->load_state(a[i]->save_state());
    for (int g = 0; g < 5; ++g) {
      const Eigen::MatrixXd xa = a[i]->ask(), xb = b[i]->ask();
      REQUIRE((xa - xb).norm() == 0.0);
      a[i]->tell(score(xa));
      b[i]->tell(score(xb));
    }
    CHECK((a[i]->mean() - b[i]->mean()).norm() == 0.0);
    CHECK(a[i]->evaluations() == b[i]->evaluations());
    // A state loads only into its own kind of strategy.
    const std::string bytes = a[i]->save_state();
    const std::size_t other = (i + 1) % a.size();
    CHECK_THROWS_WITH_AS(b[other]->load_state(bytes), doctest::Contains("is of strategy"),
                         std::runtime_error);
  }
}

TEST_CASE("termination names and the text log") {
  CHECK(to_string(SearchTermination::running) == "running");
  CHECK(to_string(SearchTermination::tol_fun) == "tol_fun");
  CHECK(to_string(SearchTermination::solver_failure) == "solver_failure");
  SearchLogRow r;
  r.generation = 3;
  r.evaluations = 30;
  r.best_fitness = -1.5;
  r.mean_fitness = 2.0;
  r.best_ever = -2.0;
  r.sigma = 0.25;
  const std::string row = format_log_row(r);
  CHECK(row.size() == format_log_header().size());
  CHECK(row.find("-1.5") != std::string::npos);
  CHECK(format_log_header().find("sigma") != std::string::npos);
}

TEST_CASE("a -inf fitness does not count as reaching the default (-inf: never) target") {
  auto all = make_all(3);
  all.pop_back();  // NLopt hands values to C code; -inf there is NLopt's business
  for (auto& s : all) {
    CAPTURE(s->name());
    Eigen::VectorXd f = score(s->ask());
    f(0) = -std::numeric_limits<double>::infinity();
    s->tell(f);
    CHECK_FALSE(s->stop());
    CHECK(s->best_fitness() == -std::numeric_limits<double>::infinity());
  }
}

TEST_CASE("budget_termination: evaluations before generations before the target (0: no limit)") {
  SearchProgress p;
  p.evaluations = 100;
  p.generations = 10;
  p.best_fitness = -5.0;
  const double none = -std::numeric_limits<double>::infinity();
  using search_detail::budget_termination;
  CHECK(budget_termination(p, 0, 0, none) == SearchTermination::running);
  CHECK(budget_termination(p, 101, 11, -6.0) == SearchTermination::running);
  CHECK(budget_termination(p, 100, 10, -5.0) == SearchTermination::max_evaluations);  // all three hold
  CHECK(budget_termination(p, 0, 10, -5.0) == SearchTermination::max_generations);
  CHECK(budget_termination(p, 0, 0, -5.0) == SearchTermination::target_fitness);
  CHECK(search_detail::budget_stop_reason(SearchTermination::max_generations, p) ==
        "max_generations after 100 evaluations");
}
