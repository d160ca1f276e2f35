// The shared part of the noise-table strategies, through a minimal strategy
// built on it: the start checks and their messages, one draw of offsets per
// generation, tell's checks and bookkeeping, the stopping rules and the state
// fields (round trip and refusals).
#include "salsa/train/noise_table_search.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace salsa;

namespace {

struct ToyOptions {
  double scale = 0.1;
  long noise_table_size = 64;
  bool is_valid(std::string* error) const {
    if (scale > 0.0) return true;
    *error = "ToyOptions::scale = " + std::to_string(scale) + " must be > 0";
    return false;
  }
};

// Greedy random search: 3 candidates x + scale * window(k); the mean moves to the best one.
class Toy final : public NoiseTableSearch {
 public:
  Toy(const Eigen::VectorXd& x0, const ToyOptions& o, long max_generations = 0)
      : NoiseTableSearch("Toy", options_error(o), "ToyOptions", x0, 7, o.noise_table_size, 0x70ULL),
        options_(o),
        x_(x0),
        max_generations_(max_generations) {}
  std::string name() const override { return "toy"; }
  int dimension() const override { return static_cast<int>(x_.size()); }
  int population() const override { return 3; }
  void ask_into(Eigen::MatrixXd& out) override {
    begin_ask(3, x_.size());
    out.resize(x_.size(), 3);
    for (int k = 0; k < 3; ++k) out.col(k) = x_ + options_.scale * window(k, x_.size()).cast<double>();
  }
  void tell(const Eigen::VectorXd& fitness) override {
    begin_tell(fitness, 3, options_.scale);
    Eigen::Index best = 0;
    fitness.minCoeff(&best);
    x_ += options_.scale * window(static_cast<std::size_t>(best), x_.size()).cast<double>();
    if (std::isinf(fitness(best))) x_.setConstant(std::numeric_limits<double>::infinity());
    end_tell(x_.allFinite(), "x became non-finite", 0, max_generations_,
             -std::numeric_limits<double>::infinity());
  }
  const Eigen::VectorXd& mean() const override { return x_; }
  double sigma() const override { return options_.scale; }
  void write_state(std::ostream& out) const override {
    put_pending(out);
    put_outcome(out);
  }
  void read_state(std::istream& in) override {
    get_pending(in, 3, x_.size());
    get_outcome(in);
  }

 private:
  ToyOptions options_;
  Eigen::VectorXd x_;
  long max_generations_;
};

Eigen::VectorXd sphere(const Eigen::MatrixXd& X) { return X.colwise().squaredNorm().transpose(); }

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("noise_table_search: the start checks name the class, the options and the rule") {
  const Eigen::VectorXd x0 = Eigen::VectorXd::Ones(4);
  ToyOptions bad;
  bad.scale = -1.0;
  CHECK(message_of([&] { Toy(x0, bad); }) == "Toy: ToyOptions::scale = -1.000000 must be > 0");
  CHECK(message_of([&] { Toy(Eigen::VectorXd(), ToyOptions{}); }) ==
        "Toy: x0 is empty; pass the initial point (n >= 1)");
  Eigen::VectorXd nan = x0;
  nan(2) = std::nan("");
  CHECK(message_of([&] { Toy(nan, ToyOptions{}); }) ==
        "Toy: x0 has a non-finite entry; pass a finite initial point");
  ToyOptions small;
  small.noise_table_size = 3;
  CHECK(message_of([&] { Toy(x0, small); }) ==
        "Toy: ToyOptions::noise_table_size = 3 is below n = 4; pass 0 (auto) or at least n");
  small.noise_table_size = 4;  // exactly n: one window, at offset 0
  Toy t(x0, small);
  t.ask();
  for (long o : t.noise_offsets()) CHECK(o == 0);
}

TEST_CASE("noise_table_search: one draw of offsets per generation, a new one after tell") {
  Toy t(Eigen::VectorXd::Ones(5), ToyOptions{});
  const Eigen::MatrixXd a = t.ask();
  const std::vector<long> first = t.noise_offsets();
  CHECK(first.size() == 3);
  CHECK(t.ask() == a);  // asked again before tell: the same generation
  CHECK(t.noise_offsets() == first);
  t.tell(sphere(a));
  t.ask();
  CHECK(t.noise_offsets() != first);
  CHECK(t.progress().generations == 1);
  CHECK(t.progress().evaluations == 3);
  CHECK(t.progress().best_fitness == doctest::Approx(sphere(a).minCoeff()));
}

TEST_CASE("noise_table_search: tell needs a pending ask and one valid value per candidate") {
  Toy t(Eigen::VectorXd::Ones(2), ToyOptions{});
  CHECK(message_of([&] { t.tell(Eigen::VectorXd::Zero(3)); }) ==
        "Toy::tell: no pending ask(); call ask() first");
  t.ask();
  CHECK(message_of([&] { t.tell(Eigen::VectorXd::Zero(2)); }).find("fitness has 2 values") !=
        std::string::npos);
  Eigen::VectorXd with_nan = Eigen::VectorXd::Zero(3);
  with_nan(1) = std::nan("");
  CHECK(message_of([&] { t.tell(with_nan); }).find("fitness(1) is NaN") != std::string::npos);
  CHECK(t.progress().generations == 0);  // refused tells record nothing
}

TEST_CASE("noise_table_search: a non-finite state stops as a solver failure, a budget as a budget") {
  Toy broken(Eigen::VectorXd::Ones(2), ToyOptions{});
  broken.ask();
  broken.tell(Eigen::VectorXd::Constant(3, std::numeric_limits<double>::infinity()));
  CHECK(broken.termination() == SearchTermination::solver_failure);
  CHECK(broken.stop_reason() == "x became non-finite at generation 1");
  CHECK(message_of([&] { broken.ask(); }).find("Toy::ask: the search has stopped") != std::string::npos);

  Toy budget(Eigen::VectorXd::Ones(2), ToyOptions{}, 2);
  for (int g = 0; g < 2; ++g) {
    CHECK_FALSE(budget.stop());
    budget.tell(sphere(budget.ask()));
  }
  CHECK(budget.termination() == SearchTermination::max_generations);
  CHECK_FALSE(budget.stop_reason().empty());
}

TEST_CASE("noise_table_search: the state fields round-trip and bad offsets are refused") {
  Toy t(Eigen::VectorXd::Ones(3), ToyOptions{});
  t.tell(sphere(t.ask()));
  t.ask();  // pending: the offsets are part of the state
  std::stringstream state;
  t.write_state(state);
  Toy u(Eigen::VectorXd::Ones(3), ToyOptions{});
  u.read_state(state);
  CHECK(u.noise_offsets() == t.noise_offsets());
  CHECK(u.progress().generations == 1);
  CHECK(u.termination() == SearchTermination::running);

  // A pending ask whose offset leaves the table (64 floats, windows of 3: offsets 0 .. 61).
  Toy v(Eigen::VectorXd::Ones(3), ToyOptions{});
  std::stringstream bad;
  const bool pending = true;
  const std::uint64_t count = 3;
  const std::int64_t offsets[3] = {0, 62, 1};
  bad.write(reinterpret_cast<const char*>(&pending), sizeof pending);
  bad.write(reinterpret_cast<const char*>(&count), sizeof count);
  bad.write(reinterpret_cast<const char*>(offsets), sizeof offsets);
  CHECK(message_of([&] { v.read_state(bad); }) ==
        "search state corrupt: pending noise offsets have the wrong count or range");
}
