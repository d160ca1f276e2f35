// Separable natural evolution strategies, ask/tell: T. Schaul, T. Glasmachers,
// J. Schmidhuber, "High Dimensions and Heavy Tails for Natural Evolution
// Strategies", GECCO 2011; D. Wierstra et al., "Natural Evolution Strategies",
// JMLR 15 (2014), Algorithm 6. A diagonal Gaussian N(mu, diag(sigma^2)) moves
// along the natural gradient of the expected utility: with s_k ~ N(0, I) (a
// window of the shared noise table) and rank utilities u_k,
//   mu += eta_mu sigma .* sum u_k s_k,  sigma .*= exp(eta_sigma / 2 sum u_k (s_k^2 - 1)).
// Its learning rates are set by n alone (no step size to tune), O(n lambda) per generation.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "salsa/train/noise_table_search.hpp"

namespace salsa {

struct TrainerConfig;
struct TrainerEntry;

// Options of Snes. Defaults: Wierstra et al. (2014), Table 1.
struct SnesOptions {
  int population = 0;        // [-] lambda; 0: auto = 4 + floor(3 ln n) (Table 1); else >= 2
  double sigma0 = 0.02;      // [-] initial sigma of every coordinate, in parameter units, <= 1000
  double eta_mu = 1.0;       // [-] mean learning rate (Table 1: 1)
  double eta_sigma = 0.0;    // [-] sigma learning rate; 0: auto = (3 + ln n) / (5 sqrt n) (Table 1)
  long max_evaluations = 0;  // [-] stop after the generation that reaches this many evaluations; 0: no limit
  long max_generations = 0;  // [-] stop after this many generations; 0: no limit
  double target_fitness = -std::numeric_limits<double>::infinity();  // [-] stop once the best fitness <= this
  std::uint64_t seed = 1;  // [-] seed of the std::mt19937_64 that draws the offsets
  long noise_table_size =
      0;  // [-] floats in the noise table; 0: auto = default_noise_table_size(n); else >= n

  // Ceres-style validation: false and a message naming SnesOptions::field, value and rule.
  bool is_valid(std::string* error) const;
};

// The rank utilities of NES (Wierstra 2014, eq. 11) of fitness values to MINIMISE:
// u = max(0, ln(lambda / 2 + 1) - ln(rank)) / sum_j max(0, ...) - 1 / lambda, rank 1 = the lowest
// fitness; tied values share the mean of their utilities. They sum to 0.
Eigen::VectorXd nes_utilities(const Eigen::VectorXd& fitness);

// SNES (MINIMISATION). ask() returns mu + sigma .* s_k, one candidate per column.
class Snes final : public NoiseTableSearch {
 public:
  // Starts at mu = x0, sigma = sigma0. Throws std::invalid_argument when options are invalid or x0 is
  // empty or not finite.
  explicit Snes(const Eigen::VectorXd& x0, const SnesOptions& options = {});

  std::string name() const override { return "snes"; }
  int dimension() const override { return static_cast<int>(mu_.size()); }
  int population() const override { return population_; }
  // ask() written into `out` (no allocation when it has the shape already).
  void ask_into(Eigen::MatrixXd& out) override;
  void tell(const Eigen::VectorXd& fitness) override;
  const Eigen::VectorXd& mean() const override { return mu_; }
  // The geometric mean of the coordinates' sigma (the log's and curve's sigma).
  double sigma() const override;
  void write_state(std::ostream& out) const override;
  void read_state(std::istream& in) override;

  const SnesOptions& options() const { return options_; }
  // The per-coordinate sigma (n).
  const Eigen::VectorXd& sigmas() const { return sigma_; }
  // The resolved eta_sigma.
  double eta_sigma() const { return eta_sigma_; }

 private:
  void read_fields(std::istream& in);
  std::string options_fingerprint() const;
  // s_k of the pending ask().
  Eigen::Map<const Eigen::VectorXf> noise(int k) const {
    return window(static_cast<std::size_t>(k), mu_.size());
  }

  SnesOptions options_;
  int population_ = 0;
  double eta_sigma_ = 0.0;
  Eigen::VectorXd mu_;     // (n)
  Eigen::VectorXd sigma_;  // (n)
};

// The registry entry "snes" (its only own flag: --eta-sigma; sigma0 is --sigma).
TrainerEntry snes_trainer_entry();

}  // namespace salsa
