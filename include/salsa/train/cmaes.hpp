// CMA-ES with full covariance matrix and optional IPOP restarts, ask/tell.
// Defaults follow N. Hansen, "The CMA Evolution Strategy: A Tutorial",
// arXiv:1604.00772 (2016), Table 1 (positive recombination weights only) and its
// Appendix B.3 stopping criteria; restarts follow A. Auger and N. Hansen, "A restart
// CMA evolution strategy with increasing population size", CEC 2005 (IPOP).
// Cost per generation: O(n^2 lambda) sampling plus an O(n^3) eigendecomposition
// every eigen_interval generations; memory O(n^2). For large n use SepCmaEs.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "salsa/train/search_strategy.hpp"

namespace salsa {

struct TrainerConfig;
struct TrainerEntry;
struct TrainerOption;
struct SearchStrategyPlugin;

// Options of CmaEs. Defaults: Hansen (2016) Table 1 and Appendix B.3.
struct CmaesOptions {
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
  double tol_x = 1e-12;    // [-] TolX: sigma * max(|p_c,i|, sqrt(C_ii)) < tol_x * sigma0 in every coordinate
                           // (Hansen 2016, B.3); 0: off
  double tol_x_up = 1e4;  // [-] TolXUp: sigma * max(D) > tol_x_up * sigma0, i.e. sigma0 far too small (Hansen
                          // 2016, B.3); 0: off
  double tol_condition =
      1e14;  // [-] ConditionCov: condition number of C above this (Hansen 2016, B.3); 0: off
  bool stop_on_no_effect = true;   // [-] NoEffectAxis and NoEffectCoord tests (Hansen 2016, B.3)
  bool stop_on_stagnation = true;  // [-] Stagnation test over the last 20% (>= 120 + 30 n / lambda)
                                   // generations (Hansen 2009, BBOB BIPOP)
  int eigen_interval = 0;  // [generations] between eigendecompositions of C; 0: auto = max(1, floor(1 / (10 n
                           // (c_1 + c_mu)))) (Hansen's purecma)
  int ipop_restarts = 0;   // [-] IPOP restarts after a convergence stop (tol_*, condition, no_effect,
                           // stagnation); 0: none (Auger & Hansen 2005)
  double ipop_factor = 2.0;  // [-] population multiplier per IPOP restart (Auger & Hansen 2005); checked when
                             // ipop_restarts > 0
  std::uint64_t seed = 1;    // [-] seed of the std::mt19937_64; every value (0 too) is a fixed seed

  // Ceres-style validation: false and a message naming CmaesOptions::field, value and rule.
  bool is_valid(std::string* error) const;
};

// Strategy parameters resolved from (n, lambda) (Hansen 2016, Table 1).
struct CmaParameters {
  int n = 0;                // [-] dimension
  int lambda = 0;           // [-] population size
  int mu = 0;               // [-] number of parents floor(lambda / 2)
  Eigen::VectorXd weights;  // (mu) recombination weights ln((lambda+1)/2) - ln i, normalised to sum 1
  double mueff = 0.0;       // [-] variance-effective selection mass 1 / sum w_i^2
  double c_sigma = 0.0;     // [-] step-size cumulation (mueff + 2) / (n + mueff + 5)
  double d_sigma = 0.0;     // [-] step-size damping 1 + 2 max(0, sqrt((mueff-1)/(n+1)) - 1) + c_sigma
  double c_c = 0.0;         // [-] covariance-path cumulation (4 + mueff/n) / (n + 4 + 2 mueff/n)
  double c_1 = 0.0;         // [-] rank-one learning rate 2 / ((n + 1.3)^2 + mueff)
  double c_mu = 0.0;  // [-] rank-mu learning rate min(1 - c_1, 2 (mueff - 2 + 1/mueff) / ((n + 2)^2 + mueff))
  double chi_n = 0.0;      // [-] E||N(0, I)|| ~ sqrt(n) (1 - 1/(4n) + 1/(21 n^2))
  int eigen_interval = 1;  // [generations] between eigendecompositions (auto value, see CmaesOptions)
};

// Default population 4 + floor(3 ln n) (Hansen 2016, Table 1).
int default_cma_population(int n);
// The Table 1 parameters for dimension n and population lambda >= 2.
CmaParameters make_cma_parameters(int n, int lambda);

// Fitness history of one CMA run, for TolFun and Stagnation (shared with SepCmaEs).
struct CmaFitnessHistory {
  std::vector<double> best;    // best fitness of each generation of this run, oldest first
  std::vector<double> median;  // median fitness of each generation of this run, oldest first
};
// Appends one generation (its sorted fitness), keeping at most `capacity` entries.
void push_fitness_history(CmaFitnessHistory& h, const Eigen::VectorXd& sorted_fitness, std::size_t capacity);
// History entries TolFun and Stagnation need for (n, lambda): the capacity to keep.
std::size_t fitness_history_capacity(int n, int lambda);
// TolFun: range of the last 10 + ceil(30 n / lambda) bests and of `fitness` < tol_fun.
bool fitness_range_below(const CmaFitnessHistory& h, const Eigen::VectorXd& fitness, int n, int lambda,
                         double tol_fun);
// Stagnation: medians of the newest 30% no better than of the oldest 30% (both histories).
bool fitness_stagnates(const CmaFitnessHistory& h, long run_generations, int n, int lambda);

// Full-covariance CMA-ES (MINIMISATION). One candidate per column of ask().
class CmaEs final : public SearchStrategy {
 public:
  // Largest accepted dimension: C and B take 2 n^2 doubles (256 MB at 4000) and an
  // eigendecomposition costs O(n^3). Above it, use SepCmaEs (O(n) memory).
  static constexpr int kMaxDimension = 4000;

  // Starts at mean x0 with step size options.sigma0. Throws std::invalid_argument
  // when options are invalid, x0 is empty or not finite, or n > kMaxDimension.
  explicit CmaEs(const Eigen::VectorXd& x0, const CmaesOptions& options = {});

  std::string name() const override { return "cmaes"; }
  int dimension() const override { return static_cast<int>(x0_.size()); }
  int population() const override { return params_.lambda; }
  // n x lambda, one candidate per column: mean + sigma * B D z, z ~ N(0, I).
  Eigen::MatrixXd ask() override;
  void tell(const Eigen::VectorXd& fitness) override;
  bool stop() const override { return termination_ != SearchTermination::running; }
  SearchTermination termination() const override { return termination_; }
  std::string stop_reason() const override { return stop_reason_; }
  const Eigen::VectorXd& mean() const override { return mean_; }
  double sigma() const override { return sigma_; }
  const SearchProgress& progress() const override { return progress_; }
  void write_state(std::ostream& out) const override;
  void read_state(std::istream& in) override;

  // The options given at construction.
  const CmaesOptions& options() const { return options_; }
  // Resolved strategy parameters of the current run (lambda grows with IPOP).
  const CmaParameters& parameters() const { return params_; }
  // Current covariance matrix C (n x n).
  const Eigen::MatrixXd& covariance() const { return cov_; }
  // Number of IPOP restarts done so far.
  int restarts() const { return static_cast<int>(restart_causes_.size()); }
  // The convergence criterion that triggered each restart, in order.
  const std::vector<SearchTermination>& restart_causes() const { return restart_causes_; }

 private:
  // Resets the distribution to (x0, sigma0, I) with population lambda.
  void start_run(int lambda);
  // Recomputes B and D from C (symmetrised); eigenvalues floored at 1e-20 max.
  void update_eigensystem();
  // Moves mean, paths, C and sigma from the told generation (Hansen 2016, eqs. 41-47).
  void update_distribution(const std::vector<int>& order);
  // Budget and target criteria (final whatever the restarts).
  SearchTermination check_budget() const;
  // Convergence criteria of Appendix B.3 (may lead to an IPOP restart).
  SearchTermination check_convergence(const Eigen::VectorXd& fitness) const;
  // The body of read_state(), on a copy.
  void read_fields(std::istream& in);
  // Fingerprint of options_ for the state header.
  std::string options_fingerprint() const;

  CmaesOptions options_;
  Eigen::VectorXd x0_;          // (n) initial mean, also the IPOP restart point
  CmaParameters params_;        // resolved parameters of the current run
  std::mt19937_64 rng_;         // the only random source
  Eigen::VectorXd mean_;        // (n) distribution mean m
  double sigma_ = 0.0;          // [-] step size
  Eigen::MatrixXd cov_;         // (n x n) covariance C
  Eigen::MatrixXd basis_;       // (n x n) eigenvectors B of C, as columns
  Eigen::VectorXd axis_;        // (n) D: square roots of the eigenvalues of C
  Eigen::VectorXd path_c_;      // (n) evolution path p_c
  Eigen::VectorXd path_sigma_;  // (n) conjugate evolution path p_sigma
  long run_generation_ = 0;     // [-] generations of the current run
  long eigen_generation_ = 0;   // [-] run generation of the last eigendecomposition
  CmaFitnessHistory history_;   // fitness history of the current run
  Eigen::MatrixXd candidates_;  // (n x lambda) the pending ask()
  bool pending_ = false;        // an ask() awaits its tell()
  SearchProgress progress_;
  std::vector<SearchTermination> restart_causes_;
  SearchTermination termination_ = SearchTermination::running;
  std::string stop_reason_;
};

// The trainer options of the CMA-ES family (cmaes, sep-cmaes) beyond the shared search options.
struct CmaTrainerOptions {
  int ipop_restarts =
      0;  // [-] --ipop: IPOP restarts with doubled population after a convergence stop; 0: none

  // Ceres-style validation: false and a message naming the field, value and rule.
  bool is_valid(std::string* error) const;
};

// The CMA trainer options of a config (--ipop); std::invalid_argument for an unreadable value.
CmaTrainerOptions cma_trainer_options(const TrainerConfig& config);
// The --ipop option both CMA entries read.
TrainerOption cma_ipop_option();
// What the CMA entries share: their population (0: default_cma_population),
// CmaTrainerOptions::is_valid and config.json's ipop_restarts; each adds `make`.
SearchStrategyPlugin cma_family_plugin();
// The registry entry "cmaes" (full covariance; refused above kMaxDimension or --max-memory-mb).
TrainerEntry cmaes_trainer_entry();

}  // namespace salsa
