// The Goldfarb-Idnani dense QP solver on problems with known solutions, and
// the KKT conditions on random problems.
#include "salsa/agents/dense_qp.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Cholesky>

using namespace salsa;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

DenseQpProblem make_problem(const Eigen::MatrixXd& h, const Eigen::VectorXd& g) {
  DenseQpProblem pb;
  pb.hessian = h;
  pb.gradient = g;
  pb.constraints = Eigen::MatrixXd::Zero(0, g.size());
  pb.upper_rhs = Eigen::VectorXd::Zero(0);
  return pb;
}

// Largest violation of the KKT conditions (stationarity, primal and dual
// feasibility, complementarity) at the solution.
double kkt_error(const DenseQpProblem& pb, const DenseQpSolution& s) {
  double e =
      (pb.hessian * s.x + pb.gradient + pb.constraints.transpose() * s.row_multipliers + s.bound_multipliers)
          .cwiseAbs()
          .maxCoeff();
  for (Eigen::Index i = 0; i < pb.constraints.rows(); ++i) {
    const double slack = pb.upper_rhs[i] - pb.constraints.row(i).dot(s.x);
    e = std::max({e, -slack, -s.row_multipliers[i], std::abs(slack * s.row_multipliers[i])});
  }
  for (Eigen::Index k = 0; k < s.x.size(); ++k) {
    const double lo = pb.lower.size() ? pb.lower[k] : -kInf;
    const double up = pb.upper.size() ? pb.upper[k] : kInf;
    const double mu = s.bound_multipliers[k];
    e = std::max({e, lo - s.x[k], s.x[k] - up});
    if (mu > 0.0) e = std::max(e, std::abs(mu * (up - s.x[k])));
    if (mu < 0.0) e = std::max(e, std::abs(mu * (s.x[k] - lo)));
  }
  return e;
}

}  // namespace

TEST_CASE("dense QP: unconstrained minimiser is -H^-1 g") {
  Eigen::MatrixXd h(3, 3);
  h << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  const Eigen::VectorXd g = Eigen::Vector3d(1, -2, 3);
  const DenseQpProblem pb = make_problem(h, g);
  DenseQpSolution s;
  const DenseQpSummary r = solve_dense_qp(pb, {}, s);
  REQUIRE(r.optimal());
  const Eigen::VectorXd expected = -h.ldlt().solve(g);
  CHECK((s.x - expected).norm() < 1e-12);
  CHECK(r.iterations == 0);
  CHECK(r.objective == doctest::Approx(0.5 * g.dot(expected)));
}

TEST_CASE("dense QP: an active bound has the right multiplier sign") {
  DenseQpProblem pb = make_problem(Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(-2.0, 0.5));
  pb.lower = Eigen::Vector2d(-1.0, -1.0);
  pb.upper = Eigen::Vector2d(1.0, 1.0);
  DenseQpSolution s;
  REQUIRE(solve_dense_qp(pb, {}, s).optimal());
  CHECK(s.x[0] == doctest::Approx(1.0));
  CHECK(s.x[1] == doctest::Approx(-0.5));
  CHECK(s.bound_multipliers[0] == doctest::Approx(1.0));  // upper bound, > 0
  CHECK(s.bound_multipliers[1] == doctest::Approx(0.0));
  REQUIRE(s.active.size() == 1);
  CHECK(s.active[0] == 0 + 2 + 0);  // m + n + k: the upper bound of x_0

  pb.gradient = Eigen::Vector2d(3.0, 0.0);  // now the lower bound of x_0
  REQUIRE(solve_dense_qp(pb, {}, s).optimal());
  CHECK(s.x[0] == doctest::Approx(-1.0));
  CHECK(s.bound_multipliers[0] == doctest::Approx(-2.0));  // lower bound, < 0
  CHECK(kkt_error(pb, s) < 1e-12);
}

TEST_CASE("dense QP: a general constraint is active at the projection") {
  DenseQpProblem pb = make_problem(Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(-1.0, -1.0));
  pb.constraints = Eigen::RowVector2d(1.0, 1.0);
  pb.upper_rhs = Eigen::VectorXd::Constant(1, 1.0);
  DenseQpSolution s;
  REQUIRE(solve_dense_qp(pb, {}, s).optimal());
  CHECK(s.x[0] == doctest::Approx(0.5));
  CHECK(s.x[1] == doctest::Approx(0.5));
  CHECK(s.row_multipliers[0] == doctest::Approx(0.5));
}

TEST_CASE("dense QP: the quadprog reference example") {
  // quadprog's solve.QP example: D = I, d = (0, 5, 0), A' b >= b0.
  DenseQpProblem pb = make_problem(Eigen::MatrixXd::Identity(3, 3), Eigen::Vector3d(0, -5, 0));
  pb.constraints.resize(3, 3);
  pb.constraints << 4, 3, 0, -2, -1, 0, 0, 2, -1;
  pb.upper_rhs = Eigen::Vector3d(8, -2, 0);
  DenseQpSolution s;
  const DenseQpSummary r = solve_dense_qp(pb, {}, s);
  REQUIRE(r.optimal());
  CHECK(s.x[0] == doctest::Approx(0.4761905).epsilon(1e-6));
  CHECK(s.x[1] == doctest::Approx(1.0476190).epsilon(1e-6));
  CHECK(s.x[2] == doctest::Approx(2.0952381).epsilon(1e-6));
  CHECK(r.objective == doctest::Approx(-2.380952).epsilon(1e-6));
  CHECK(s.row_multipliers[0] == doctest::Approx(0.0));
  CHECK(s.row_multipliers[1] == doctest::Approx(0.2380952).epsilon(1e-6));
  CHECK(s.row_multipliers[2] == doctest::Approx(2.0952381).epsilon(1e-6));
}

TEST_CASE("dense QP: degenerate (duplicate and redundant) constraints") {
  // x0 + x1 <= 1 three times over (once scaled), and a vertex where three
  // constraints meet in 2-D.
  DenseQpProblem pb = make_problem(Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(-1.0, -1.0));
  pb.constraints.resize(3, 2);
  pb.constraints << 1, 1, 1, 1, 2, 2;
  pb.upper_rhs = Eigen::Vector3d(1, 1, 2);
  DenseQpSolution s;
  REQUIRE(solve_dense_qp(pb, {}, s).optimal());
  CHECK(s.x[0] == doctest::Approx(0.5));
  CHECK(s.x[1] == doctest::Approx(0.5));
  CHECK(s.row_multipliers[0] + s.row_multipliers[1] + 2 * s.row_multipliers[2] == doctest::Approx(0.5));
  CHECK(kkt_error(pb, s) < 1e-12);

  pb.gradient = Eigen::Vector2d(-3.0, -3.0);
  pb.constraints.resize(3, 2);
  pb.constraints << 1, 0, 0, 1, 1, 1;  // x0 <= 1, x1 <= 1, x0 + x1 <= 2: all hold at (1, 1)
  pb.upper_rhs = Eigen::Vector3d(1, 1, 2);
  pb.lower = Eigen::Vector2d(-kInf, -kInf);
  pb.upper = Eigen::Vector2d(1.0, kInf);  // and a bound equal to the first row
  REQUIRE(solve_dense_qp(pb, {}, s).optimal());
  CHECK(s.x[0] == doctest::Approx(1.0));
  CHECK(s.x[1] == doctest::Approx(1.0));
  CHECK(kkt_error(pb, s) < 1e-12);
}

TEST_CASE("dense QP: infeasible constraints are detected") {
  DenseQpProblem pb = make_problem(Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(0.0, 0.0));
  pb.constraints.resize(2, 2);
  pb.constraints << 1, 0, -1, 0;  // x0 <= -1 and x0 >= 1
  pb.upper_rhs = Eigen::Vector2d(-1, -1);
  DenseQpSolution s;
  CHECK(solve_dense_qp(pb, {}, s).termination == DenseQpTermination::infeasible);

  pb.constraints.resize(1, 2);
  pb.constraints << -1, -1;  // x0 + x1 >= 3 inside the box [-1, 1]^2
  pb.upper_rhs = Eigen::VectorXd::Constant(1, -3.0);
  pb.lower = Eigen::Vector2d(-1, -1);
  pb.upper = Eigen::Vector2d(1, 1);
  CHECK(solve_dense_qp(pb, {}, s).termination == DenseQpTermination::infeasible);
}

TEST_CASE("dense QP: bad input is reported, not thrown") {
  DenseQpProblem pb = make_problem(Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(0.0, 0.0));
  DenseQpSolution s;
  pb.hessian(1, 1) = -1.0;
  CHECK(solve_dense_qp(pb, {}, s).termination == DenseQpTermination::not_positive_definite);
  pb.hessian(1, 1) = 1.0;
  pb.lower = Eigen::Vector2d(1, 0);
  pb.upper = Eigen::Vector2d(0, 0);
  CHECK(solve_dense_qp(pb, {}, s).termination == DenseQpTermination::invalid_input);
  pb.lower.resize(0);
  pb.upper.resize(0);
  pb.upper_rhs = Eigen::VectorXd::Zero(3);
  CHECK(solve_dense_qp(pb, {}, s).termination == DenseQpTermination::invalid_input);
}

TEST_CASE("dense QP: random problems of the SQP's size satisfy the KKT conditions") {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> nd;
  int optimal = 0, infeasible = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 85, m = 28;
    Eigen::MatrixXd a(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) a(i, j) = nd(rng);
    DenseQpProblem pb = make_problem(a * a.transpose() / n + 0.5 * Eigen::MatrixXd::Identity(n, n),
                                     Eigen::VectorXd::NullaryExpr(n, [&] { return 3.0 * nd(rng); }));
    pb.constraints = Eigen::MatrixXd::NullaryExpr(m, n, [&] { return nd(rng); });
    pb.upper_rhs = Eigen::VectorXd::NullaryExpr(m, [&] { return nd(rng); });
    pb.lower = Eigen::VectorXd::Constant(n, -0.5);
    pb.upper = Eigen::VectorXd::Constant(n, 0.5);
    DenseQpSolution s;
    const DenseQpSummary r = solve_dense_qp(pb, {}, s);
    INFO("trial " << trial << ": " << r.brief_report());
    REQUIRE((r.optimal() || r.termination == DenseQpTermination::infeasible));
    if (r.optimal()) {
      ++optimal;
      CHECK(kkt_error(pb, s) < 1e-8);
    } else {
      ++infeasible;
    }
  }
  CHECK(optimal > 20);
}

TEST_CASE("dense QP: Hessian blocks and a reused workspace give the dense answer") {
  // H block diagonal over the interleaved sets {0, 2, 4} and {1, 3}.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> nd;
  const Eigen::MatrixXd a = Eigen::MatrixXd::NullaryExpr(3, 3, [&] { return nd(rng); });
  const Eigen::MatrixXd b = Eigen::MatrixXd::NullaryExpr(2, 2, [&] { return nd(rng); });
  const Eigen::MatrixXd ha = a * a.transpose() + Eigen::MatrixXd::Identity(3, 3);
  const Eigen::MatrixXd hb = b * b.transpose() + Eigen::MatrixXd::Identity(2, 2);
  const std::vector<int> ia = {0, 2, 4}, ib = {1, 3};
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(5, 5);
  h(ia, ia) = ha;
  h(ib, ib) = hb;
  DenseQpProblem dense = make_problem(h, Eigen::VectorXd::NullaryExpr(5, [&] { return 3 * nd(rng); }));
  dense.constraints = Eigen::MatrixXd::NullaryExpr(3, 5, [&] { return nd(rng); });
  dense.upper_rhs = Eigen::VectorXd::Constant(3, -0.2);
  dense.lower = Eigen::VectorXd::Constant(5, -0.6);
  dense.upper = Eigen::VectorXd::Constant(5, 0.6);
  DenseQpProblem blocks = dense;
  blocks.hessian.resize(0, 0);
  for (const auto& [index, block] : {std::pair{ia, ha}, std::pair{ib, hb}}) {
    DenseQpHessianBlock hb_;
    hb_.index = index;
    hb_.inverse_factor = Eigen::MatrixXd::Identity(block.rows(), block.cols());
    block.llt().matrixU().solveInPlace<Eigen::OnTheRight>(hb_.inverse_factor);
    blocks.hessian_blocks.push_back(hb_);
  }
  DenseQpSolution s0, s1;
  DenseQpWorkspace work;
  const DenseQpSummary r0 = solve_dense_qp(dense, {}, s0);
  REQUIRE(r0.optimal());
  REQUIRE(r0.active > 0);
  for (int repeat = 0; repeat < 3; ++repeat) {
    const DenseQpSummary r1 = solve_dense_qp(blocks, {}, s1, &work);
    REQUIRE(r1.optimal());
    CHECK((s1.x - s0.x).norm() < 1e-12);
    CHECK((s1.row_multipliers - s0.row_multipliers).norm() < 1e-10);
    CHECK(r1.objective == doctest::Approx(r0.objective).epsilon(1e-10));  // tracked, not recomputed
  }
  blocks.hessian_blocks.pop_back();  // variables 1 and 3 uncovered
  CHECK(solve_dense_qp(blocks, {}, s1, &work).termination == DenseQpTermination::invalid_input);
}

TEST_CASE("DenseQpOptions::is_valid names the field") {
  std::string err;
  CHECK(DenseQpOptions{}.is_valid(&err));
  DenseQpOptions o;
  o.feasibility_tolerance = 0.0;
  CHECK_FALSE(o.is_valid(&err));
  CHECK(err.find("DenseQpOptions::feasibility_tolerance") != std::string::npos);
  o = {};
  o.dependence_tolerance = -1.0;
  CHECK_FALSE(o.is_valid(&err));
  CHECK(err.find("DenseQpOptions::dependence_tolerance") != std::string::npos);
  o = {};
  o.max_iterations = 0;
  CHECK_FALSE(o.is_valid(&err));
  CHECK(err.find("DenseQpOptions::max_iterations") != std::string::npos);
}
