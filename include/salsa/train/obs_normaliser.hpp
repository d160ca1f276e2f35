// Observation normalisation of the search trainers (ARS V2, Mania et al. 2018;
// the MeanStdFilter of Salimans et al. 2017): a running mean and standard
// deviation of every observation component over all the steps the training
// rollouts have seen. The policy sees (o - mean) / std; that map is folded into
// the first layer (W' = W diag(1/std), b' = b - W' mean), so a normalised
// policy is an ordinary parameter vector (policy.bin, salsa evaluate unchanged).
// The statistics change only between generations (a generation's candidates
// all see the statistics at its start) and are frozen for evaluation.
#pragma once

#include <Eigen/Core>

#include <istream>
#include <ostream>
#include <vector>

#include "salsa/nn/policy.hpp"

namespace salsa {

// Running mean and variance (Chan et al. 1979 merge of per-generation moments).
class ObservationNormaliser {
 public:
  // Identity statistics (count 0: mean 0, std 1) for `size` components.
  explicit ObservationNormaliser(Eigen::Index size = 0);

  // Adds the first `steps` columns of `observations` (size x >= steps), column by column.
  void add(const Eigen::MatrixXf& observations, int steps);
  // Adds a batch of trajectories' observations, in order (one merge for the whole batch).
  void add_all(const std::vector<const Eigen::MatrixXf*>& observations, const std::vector<int>& steps);

  double count() const { return count_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  // The population variance (0 before two steps).
  Eigen::VectorXd variance() const;
  // The divisor: sqrt(variance), or 1 where it is below 1e-6 (a constant component is only centred).
  Eigen::VectorXd scale() const;
  // Folds (o - mean) / scale into the first layer of `policy` held in `params`.
  void fold(const Policy& policy, Eigen::Ref<PolicyVector> params) const;

  // Raw-byte state (count, mean, M2): a resume continues bit for bit.
  void write(std::ostream& out) const;
  // Reads write()'s bytes; throws std::runtime_error when truncated or of another size.
  void read(std::istream& in);

 private:
  double count_ = 0.0;
  Eigen::VectorXd mean_;
  Eigen::VectorXd m2_;  // sum of squared deviations from the mean
};

}  // namespace salsa
