#include "salsa/train/obs_normaliser.hpp"

#include <stdexcept>
#include <string>

namespace salsa {

ObservationNormaliser::ObservationNormaliser(Eigen::Index size)
    : mean_(Eigen::VectorXd::Zero(size)), m2_(Eigen::VectorXd::Zero(size)) {}

void ObservationNormaliser::add(const Eigen::MatrixXf& observations, int steps) {
  add_all({&observations}, {steps});
}

void ObservationNormaliser::add_all(const std::vector<const Eigen::MatrixXf*>& observations,
                                    const std::vector<int>& steps) {
  const Eigen::Index size = mean_.size();
  double n = 0.0;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(size);
  for (std::size_t t = 0; t < observations.size(); ++t) {
    if (observations[t]->rows() != size || steps[t] < 0 || steps[t] > observations[t]->cols())
      throw std::invalid_argument("ObservationNormaliser::add: observations of " +
                                  std::to_string(observations[t]->rows()) + " rows and " +
                                  std::to_string(steps[t]) + " steps do not fit " + std::to_string(size) +
                                  " components; pass size x steps observations");
    for (int j = 0; j < steps[t]; ++j) sum += observations[t]->col(j).cast<double>();
    n += steps[t];
  }
  if (n == 0.0) return;
  const Eigen::VectorXd batch_mean = sum / n;
  Eigen::VectorXd batch_m2 = Eigen::VectorXd::Zero(size);
  for (std::size_t t = 0; t < observations.size(); ++t)
    for (int j = 0; j < steps[t]; ++j)
      batch_m2 += (observations[t]->col(j).cast<double>() - batch_mean).array().square().matrix();
  const double total = count_ + n;
  const Eigen::VectorXd delta = batch_mean - mean_;
  mean_ += delta * (n / total);
  m2_ += batch_m2 + delta.array().square().matrix() * (count_ * n / total);
  count_ = total;
}

Eigen::VectorXd ObservationNormaliser::variance() const {
  if (count_ < 2.0) return Eigen::VectorXd::Zero(mean_.size());
  return m2_ / count_;
}

Eigen::VectorXd ObservationNormaliser::scale() const {
  const Eigen::VectorXd var = variance();
  return var.unaryExpr([](double v) { return v < 1e-12 ? 1.0 : std::sqrt(v); });
}

void ObservationNormaliser::fold(const Policy& policy, Eigen::Ref<PolicyVector> params) const {
  const LayerSlices& first = policy.hidden().empty() ? policy.head() : policy.hidden().front();
  if (first.in != mean_.size() || params.size() != policy.num_params())
    throw std::invalid_argument("ObservationNormaliser::fold: statistics of " + std::to_string(mean_.size()) +
                                " components do not fit the network's " + std::to_string(first.in) +
                                " inputs; use the network the statistics were made for");
  Eigen::Map<Eigen::MatrixXf> w(params.data() + first.weight, first.out, first.in);
  Eigen::Map<Eigen::VectorXf> b(params.data() + first.bias, first.out);
  const Eigen::VectorXd s = scale();
  for (Eigen::Index j = 0; j < first.in; ++j) w.col(j) /= static_cast<float>(s(j));
  b -= w * mean_.cast<float>();
}

void ObservationNormaliser::write(std::ostream& out) const {
  const auto size = static_cast<std::int64_t>(mean_.size());
  out.write(reinterpret_cast<const char*>(&size), sizeof size);
  out.write(reinterpret_cast<const char*>(&count_), sizeof count_);
  out.write(reinterpret_cast<const char*>(mean_.data()), static_cast<std::streamsize>(sizeof(double) * size));
  out.write(reinterpret_cast<const char*>(m2_.data()), static_cast<std::streamsize>(sizeof(double) * size));
}

void ObservationNormaliser::read(std::istream& in) {
  std::int64_t size = 0;
  in.read(reinterpret_cast<char*>(&size), sizeof size);
  if (!in || size != mean_.size())
    throw std::runtime_error("observation statistics truncated or of " + std::to_string(size) +
                             " components, not " + std::to_string(mean_.size()));
  double count = 0.0;
  Eigen::VectorXd mean(size), m2(size);
  in.read(reinterpret_cast<char*>(&count), sizeof count);
  in.read(reinterpret_cast<char*>(mean.data()), static_cast<std::streamsize>(sizeof(double) * size));
  in.read(reinterpret_cast<char*>(m2.data()), static_cast<std::streamsize>(sizeof(double) * size));
  if (!in) throw std::runtime_error("observation statistics truncated");
  count_ = count;
  mean_ = std::move(mean);
  m2_ = std::move(m2);
}

}  // namespace salsa
