// The observation statistics worked by hand, the fold into the first layer
// against normalising the input, and the state bytes.
#include "salsa/train/obs_normaliser.hpp"

#include <doctest/doctest.h>

#include <sstream>
#include <stdexcept>

#include "salsa/nn/policy.hpp"

using namespace salsa;

TEST_CASE("observation statistics: mean and population variance worked by hand, merged across batches") {
  ObservationNormaliser s(2);
  CHECK(s.count() == 0.0);
  CHECK(s.scale() == Eigen::VectorXd::Ones(2));
  Eigen::MatrixXf a(2, 4);
  a << 1, 2, 3, 99,  // the 4th column is past `steps`: ignored
      5, 5, 5, 99;
  s.add(a, 3);
  CHECK(s.count() == 3.0);
  CHECK(s.mean()(0) == doctest::Approx(2.0));
  CHECK(s.variance()(0) == doctest::Approx(2.0 / 3.0));
  CHECK(s.scale()(1) == 1.0);  // a constant component is only centred
  Eigen::MatrixXf b(2, 1);
  b << 6, 7;
  s.add(b, 1);
  // {1, 2, 3, 6}: mean 3, variance (4 + 1 + 0 + 9) / 4; {5, 5, 5, 7}: mean 5.5, variance 0.75.
  CHECK(s.mean()(0) == doctest::Approx(3.0));
  CHECK(s.variance()(0) == doctest::Approx(3.5));
  CHECK(s.mean()(1) == doctest::Approx(5.5));
  CHECK(s.variance()(1) == doctest::Approx(0.75));
  CHECK(s.scale()(0) == doctest::Approx(std::sqrt(3.5)));
  CHECK_THROWS_WITH_AS(s.add(Eigen::MatrixXf(3, 2), 1), doctest::Contains("do not fit 2 components"),
                       std::invalid_argument);
}

TEST_CASE("the fold gives the network on normalised observations") {
  PolicyOptions po;
  po.hidden_sizes = {8, 8};
  const Policy policy(po);
  const PolicyVector theta = init_params<float>(policy, 3);
  ObservationNormaliser s(policy.obs_size());
  Eigen::MatrixXf obs = Eigen::MatrixXf::Random(policy.obs_size(), 50) * 3.0f;
  obs.array() += 2.0f;
  s.add(obs, 50);
  PolicyVector folded = theta;
  s.fold(policy, folded);
  const Eigen::VectorXf x = obs.col(7);
  const Eigen::VectorXf normalised =
      ((x.cast<double>() - s.mean()).array() / s.scale().array()).cast<float>();
  PolicyWorkspace<float> w(policy, 1);
  Eigen::VectorXf direct(2), via_fold(2);
  mean_action<float>(policy, theta, normalised, w, direct);
  mean_action<float>(policy, folded, x, w, via_fold);
  CHECK((direct - via_fold).cwiseAbs().maxCoeff() < 1e-4f);
  CHECK((direct - Eigen::VectorXf::Zero(2)).norm() > 0.0f);
  // Only the first layer changes.
  const LayerSlices& first = policy.hidden().front();
  const Eigen::Index end = first.bias + first.out;
  CHECK(folded.tail(theta.size() - end) == theta.tail(theta.size() - end));
  CHECK_THROWS_WITH_AS(ObservationNormaliser(5).fold(policy, folded),
                       doctest::Contains("do not fit the network"), std::invalid_argument);
}

TEST_CASE("observation statistics: state bytes round-trip exactly, a wrong size is refused") {
  ObservationNormaliser s(3);
  Eigen::MatrixXf obs = Eigen::MatrixXf::Random(3, 10);
  s.add(obs, 10);
  std::stringstream bytes;
  s.write(bytes);
  ObservationNormaliser t(3);
  t.read(bytes);
  CHECK(t.count() == s.count());
  CHECK(t.mean() == s.mean());
  CHECK(t.variance() == s.variance());
  std::stringstream again;
  s.write(again);
  ObservationNormaliser u(4);
  CHECK_THROWS_WITH_AS(u.read(again), doctest::Contains("of 3 components, not 4"), std::runtime_error);
  std::stringstream truncated(again.str().substr(0, 12));
  ObservationNormaliser v(3);
  CHECK_THROWS_AS(v.read(truncated), std::runtime_error);
}
