// sep-CMA-ES: CMA-ES with a diagonal covariance matrix, ask/tell.
// R. Ros and N. Hansen, "A Simple Modification in CMA-ES Achieving Linear Time and
// Space Complexity", PPSN X (2008): the covariance learning rates c_1 and c_mu of
// Hansen (2016, Table 1) are multiplied by (n + 2) / 3, everything else is as in
// CmaEs. Sampling and update cost O(n lambda) time, O(n lambda) memory (the pending
// population); no eigendecomposition. Meant for the policy's ~1.4e5 parameters.
// z_k is a window of the shared noise table (noise_table.hpp): a candidate is one offset.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "salsa/train/cmaes.hpp"
#include "salsa/train/noise_table_search.hpp"

namespace salsa {

struct TrainerConfig;
struct TrainerEntry;

// Options of SepCmaEs. Defaults: Hansen (2016) Table 1 and B.3, Ros & Hansen (2008).
struct SepCmaesOptions {
  int population = 0;   // [-] lambda, candidates per generation; 0: auto = 4 + floor(3 ln n) (Hansen 2016,
                        // Table 1); else >= 2
  double sigma0 = 0.3;  // [-] initial step size sigma(0) in parameter units; about 1/4 of the expected
                        // distance to the optimum (Hansen 2016, App. A)
  long max_evaluations = 0;  // [-] stop after the generation that reaches this many evaluations (may
                             // overshoot by < lambda); 0: no limit
  long max_generations = 0;  // [-] stop after this many generations (all restarts together); 0: no limit
  double target_fitness =
      -std::numeric_limits<double>::infinity();  // [-] stop once the best fitness <= this; -inf: never
  double tol_fun = 1e-12;  // [-] TolFun: range of the last 10 + ceil(30 n / lambda) generation bests and of
                           // the current generation below this (Hansen 2016, B.3); 0: off
  double tol_x = 1e-12;    // [-] TolX: sigma * max(|p_c,i|, sqrt(c_ii)) < tol_x * sigma0 in every coordinate
                           // (Hansen 2016, B.3); 0: off
  double tol_x_up = 1e4;  // [-] TolXUp: sigma * max sqrt(c_ii) > tol_x_up * sigma0, i.e. sigma0 far too small
                          // (Hansen 2016, B.3); 0: off
  double tol_condition = 1e14;  // [-] ConditionCov: max c_ii / min c_ii above this (Hansen 2016, B.3); 0: off
  bool stop_on_no_effect = true;   // [-] NoEffectAxis and NoEffectCoord tests (Hansen 2016, B.3)
  bool stop_on_stagnation = true;  // [-] Stagnation test over the last 20% (>= 120 + 30 n / lambda)
                                   // generations (Hansen 2009, BBOB BIPOP)
  int ipop_restarts = 0;     // [-] IPOP restarts after a convergence stop; 0: none (Auger & Hansen 2005)
  double ipop_factor = 2.0;  // [-] population multiplier per IPOP restart (Auger & Hansen 2005); checked when
                             // ipop_restarts > 0
  std::uint64_t seed = 1;    // [-] seed of the std::mt19937_64; every value (0 too) is a fixed seed
  long noise_table_size = 0;  // [-] floats in the noise table (seeded by mix_seed(seed)); 0: auto =
                              // default_noise_table_size(n); else >= n

  // Ceres-style validation: false and a message naming SepCmaesOptions::field, value and rule.
  bool is_valid(std::string* error) const;
};

// Table 1 parameters with c_1 and c_mu scaled by (n + 2) / 3 (Ros & Hansen 2008):
// c_1' = c_1 (n + 2) / 3, c_mu' = min(1 - c_1', c_mu (n + 2) / 3).
CmaParameters make_sep_cma_parameters(int n, int lambda);

// Diagonal-covariance CMA-ES (MINIMISATION). One candidate per column of ask().
class SepCmaEs final : public NoiseTableSearch {
 public:
  // Starts at mean x0 with step size options.sigma0. Throws std::invalid_argument
  // when options are invalid or x0 is empty or not finite.
  explicit SepCmaEs(const Eigen::VectorXd& x0, const SepCmaesOptions& options = {});

  std::string name() const override { return "sep-cmaes"; }
  int dimension() const override { return static_cast<int>(x0_.size()); }
  int population() const override { return params_.lambda; }
  // ask()'s n x lambda candidates written into `out` (no allocation when it has the shape
  // already): mean + sigma * sqrt(diag C) .* z_k, z_k ~ N(0, I) the table window at offset k.
  void ask_into(Eigen::MatrixXd& out) override;
  void tell(const Eigen::VectorXd& fitness) override;
  const Eigen::VectorXd& mean() const override { return mean_; }
  double sigma() const override { return sigma_; }
  void write_state(std::ostream& out) const override;
  void read_state(std::istream& in) override;

  // The options given at construction.
  const SepCmaesOptions& options() const { return options_; }
  // Resolved parameters of the current run (c_1, c_mu already scaled).
  const CmaParameters& parameters() const { return params_; }
  // Diagonal of the covariance matrix C (n).
  const Eigen::VectorXd& variances() const { return variances_; }
  // Number of IPOP restarts done so far.
  int restarts() const { return static_cast<int>(restart_causes_.size()); }
  // The convergence criterion that triggered each restart, in order.
  const std::vector<SearchTermination>& restart_causes() const { return restart_causes_; }

 private:
  // Resets the distribution to (x0, sigma0, I) with population lambda.
  void start_run(int lambda);
  // Moves mean, paths, diag C and sigma from the told generation.
  void update_distribution(const std::vector<int>& order);
  // Budget and target criteria (final whatever the restarts).
  SearchTermination check_budget() const;
  // Convergence criteria of Hansen (2016) B.3 for a diagonal C.
  SearchTermination check_convergence(const Eigen::VectorXd& fitness) const;
  // The body of read_state(), on a copy.
  void read_fields(std::istream& in);
  // Fingerprint of options_ for the state header.
  std::string options_fingerprint() const;
  // z_k of the pending ask(): the table window at offsets_[k].
  Eigen::Map<const Eigen::VectorXf> noise(int k) const {
    return window(static_cast<std::size_t>(k), x0_.size());
  }

  SepCmaesOptions options_;
  Eigen::VectorXd x0_;            // (n) initial mean, also the IPOP restart point
  CmaParameters params_;          // resolved parameters of the current run
  Eigen::VectorXd mean_;          // (n) distribution mean m
  double sigma_ = 0.0;            // [-] step size
  Eigen::VectorXd variances_;     // (n) diagonal of C
  Eigen::VectorXd path_c_;        // (n) evolution path p_c
  Eigen::VectorXd path_sigma_;    // (n) conjugate evolution path p_sigma
  long run_generation_ = 0;       // [-] generations of the current run
  CmaFitnessHistory history_;     // fitness history of the current run
  Eigen::VectorXd sample_scale_;  // (n) sqrt(c) used by the pending ask()
  std::vector<SearchTermination> restart_causes_;
};

// The registry entry "sep-cmaes" (diagonal covariance; --ipop as cmaes).
TrainerEntry sep_cmaes_trainer_entry();

}  // namespace salsa
