// OpenAI-ES, ask/tell: T. Salimans, J. Ho, X. Chen, S. Sidor, I. Sutskever,
// "Evolution Strategies as a Scalable Alternative to Reinforcement Learning",
// arXiv:1703.03864 (2017), as in their evolution-strategies-starter code:
// antithetic (mirrored) Gaussian perturbations, centred-rank fitness shaping, Adam
// (Kingma & Ba 2015) on the search gradient, L2 weight decay. sigma is fixed.
// eps_k is a window of the shared noise table (noise_table.hpp, Salimans et al.
// sec. 2.1): a pair is one offset. Cost per generation O(n lambda); memory the table.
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

// Options of OpenAiEs. Defaults: Salimans et al. (2017) and their starter code.
struct OpenAiEsOptions {
  int population = 0;  // [-] candidates per generation, even (antithetic pairs); 0: auto = max(8, 4 + floor(3
                       // ln n) rounded up to even)
  double sigma =
      0.02;  // [-] perturbation standard deviation, in parameter units, <= 1000 (Salimans 2017: 0.02)
  double learning_rate = 0.01;  // [-] Adam step size alpha (starter code: stepsize 0.01)
  double weight_decay = 0.005;  // [-] L2 coefficient: the gradient given to Adam is -g + weight_decay * theta
                                // (starter code: l2coeff 0.005); 0: off
  double adam_beta1 = 0.9;      // [-] Adam first-moment decay (Kingma & Ba 2015)
  double adam_beta2 = 0.999;    // [-] Adam second-moment decay (Kingma & Ba 2015)
  double adam_epsilon = 1e-8;   // [-] Adam denominator guard (Kingma & Ba 2015)
  long max_evaluations = 0;  // [-] stop after the generation that reaches this many evaluations; 0: no limit
  long max_generations = 0;  // [-] stop after this many generations; 0: no limit
  double target_fitness = -std::numeric_limits<double>::infinity();  // [-] stop once the best candidate's
                                                                     // fitness <= this; -inf: never
  std::uint64_t seed = 1;     // [-] seed of the std::mt19937_64; every value (0 too) is a fixed seed
  long noise_table_size = 0;  // [-] floats in the noise table (seeded by mix_seed(seed)); 0: auto =
                              // default_noise_table_size(n); else >= n

  // Ceres-style validation: false and a message naming OpenAiEsOptions::field, value and rule.
  bool is_valid(std::string* error) const;
};

// Default population: max(8, 4 + floor(3 ln n) rounded up to an even number).
int default_openai_es_population(int n);

// Centred-rank utilities of fitness values to MINIMISE (Salimans 2017, sec. 2.2):
// rank r = 0 for the lowest fitness, utility (N-1-r)/(N-1) - 0.5 in [-0.5, 0.5];
// tied values share their average rank (the starter code breaks ties by index,
// which biases the gradient when many rollouts score the same). N = 1 gives 0.
Eigen::VectorXd centred_rank_utilities(const Eigen::VectorXd& fitness);

// OpenAI-ES (MINIMISATION). ask() returns theta +/- sigma eps_k as column pairs.
class OpenAiEs final : public NoiseTableSearch {
 public:
  // Starts at theta = x0. Throws std::invalid_argument when options are invalid or
  // x0 is empty or not finite.
  explicit OpenAiEs(const Eigen::VectorXd& x0, const OpenAiEsOptions& options = {});

  std::string name() const override { return "openai-es"; }
  int dimension() const override { return static_cast<int>(theta_.size()); }
  int population() const override { return population_; }
  // ask()'s n x population candidates written into `out` (no allocation when it has the
  // shape already), in mirrored pairs: column 2k = theta + sigma eps_k, column 2k+1 =
  // theta - sigma eps_k, eps_k ~ N(0, I) the noise-table window at offset k (noise_offsets()).
  void ask_into(Eigen::MatrixXd& out) override;
  void tell(const Eigen::VectorXd& fitness) override;
  // theta, the unperturbed parameters (never evaluated by the strategy itself).
  const Eigen::VectorXd& mean() const override { return theta_; }
  double sigma() const override { return options_.sigma; }
  void write_state(std::ostream& out) const override;
  void read_state(std::istream& in) override;

  // The options given at construction.
  const OpenAiEsOptions& options() const { return options_; }
  // Norm of the last gradient handed to Adam (-g + weight_decay theta); NaN before the first tell.
  double last_gradient_norm() const { return last_gradient_norm_; }

 private:
  // The body of read_state(), on a copy.
  void read_fields(std::istream& in);
  // Fingerprint of options_ for the state header.
  std::string options_fingerprint() const;

  OpenAiEsOptions options_;
  int population_ = 0;      // [-] resolved population (even)
  Eigen::VectorXd theta_;   // (n) current parameters
  Eigen::VectorXd adam_m_;  // (n) Adam first moment
  Eigen::VectorXd adam_v_;  // (n) Adam second moment
  long adam_steps_ = 0;     // [-] Adam step counter t
  double last_gradient_norm_ = std::numeric_limits<double>::quiet_NaN();
};

// The trainer options of openai-es beyond the shared search options.
struct OpenAiEsTrainerOptions {
  double learning_rate = OpenAiEsOptions{}.learning_rate;  // [-] --lr: Adam step size (starter code: 0.01)
  double weight_decay =
      OpenAiEsOptions{}.weight_decay;  // [-] --weight-decay: L2 coefficient (starter code: 0.005)

  // Ceres-style validation: false and a message naming the field, value and rule.
  bool is_valid(std::string* error) const;
};

// The OpenAI-ES trainer options of a config; std::invalid_argument for an unreadable value.
OpenAiEsTrainerOptions openai_es_trainer_options(const TrainerConfig& config);
// The registry entry "openai-es".
TrainerEntry openai_es_trainer_entry();

}  // namespace salsa
