// Augmented Random Search, ask/tell: H. Mania, A. Guy, B. Recht, "Simple random
// search of static linear policies is competitive for reinforcement learning",
// NeurIPS 2018, Algorithm 2. Each generation perturbs M along N directions
// delta_k (windows of the shared noise table, noise_table.hpp) in both signs,
// keeps the b directions with the largest max(r+, r-) ("-t", V1-t/V2-t) and steps
// M += alpha / (b sigma_R) sum_top (r+ - r-) delta_k, sigma_R the standard
// deviation of the 2b returns used. V2's observation normalisation is the search
// trainer's --obs-norm (search_trainer.hpp), shared with every search trainer.
// Cost per generation O(n N); memory the table.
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

// Options of Ars. Defaults: Mania et al. (2018), Table 9 (HalfCheetah: alpha 0.02, nu 0.03).
struct ArsOptions {
  int population = 0;  // [-] 2 N candidates per generation, even (each direction in both signs); 0: auto =
                       // max(8, 4 + floor(3 ln n) rounded up to even) as OpenAI-ES
  int top_directions = 0;    // [-] b, directions used in the step (V1-t/V2-t); 0: auto = max(1, N / 2);
                             // N: every direction (V1/V2); else 1 .. N
  double step_size = 0.02;   // [-] alpha (Mania 2018, Table 9: 0.02 on HalfCheetah)
  double noise = 0.02;       // [-] nu, the perturbation scale in parameter units, <= 1000
  long max_evaluations = 0;  // [-] stop after the generation that reaches this many evaluations; 0: no limit
  long max_generations = 0;  // [-] stop after this many generations; 0: no limit
  double target_fitness = -std::numeric_limits<double>::infinity();  // [-] stop once the best candidate's
                                                                     // fitness <= this; -inf: never
  std::uint64_t seed = 1;  // [-] seed of the std::mt19937_64 that draws the offsets
  long noise_table_size =
      0;  // [-] floats in the noise table; 0: auto = default_noise_table_size(n); else >= n

  // Ceres-style validation: false and a message naming ArsOptions::field, value and rule.
  bool is_valid(std::string* error) const;
};

// ARS (MINIMISATION: the return is minus the fitness). ask() returns M +/- nu delta_k as column pairs.
class Ars final : public NoiseTableSearch {
 public:
  // Starts at M = x0. Throws std::invalid_argument when options are invalid or x0 is empty or not finite.
  explicit Ars(const Eigen::VectorXd& x0, const ArsOptions& options = {});

  std::string name() const override { return "ars"; }
  int dimension() const override { return static_cast<int>(theta_.size()); }
  int population() const override { return population_; }
  // n x 2N: column 2k = M + nu delta_k, column 2k+1 = M - nu delta_k.
  // ask() written into `out` (no allocation when it has the shape already).
  void ask_into(Eigen::MatrixXd& out) override;
  // Returns r = -fitness; an infinite fitness (a failed rollout) counts as the generation's worst finite one.
  void tell(const Eigen::VectorXd& fitness) override;
  // M, the unperturbed parameters.
  const Eigen::VectorXd& mean() const override { return theta_; }
  double sigma() const override { return options_.noise; }
  void write_state(std::ostream& out) const override;
  void read_state(std::istream& in) override;

  const ArsOptions& options() const { return options_; }
  // The resolved b.
  int top_directions() const { return top_; }
  // sigma_R of the last step (NaN before the first tell; 0: all returns equal, no step).
  double last_return_std() const { return last_return_std_; }

 private:
  void read_fields(std::istream& in);
  std::string options_fingerprint() const;

  ArsOptions options_;
  int population_ = 0;     // [-] 2N
  int top_ = 0;            // [-] b
  Eigen::VectorXd theta_;  // (n) M
  double last_return_std_ = std::numeric_limits<double>::quiet_NaN();
};

// The registry entry "ars" (--step-size, --top-directions; nu is --sigma).
TrainerEntry ars_trainer_entry();

}  // namespace salsa
