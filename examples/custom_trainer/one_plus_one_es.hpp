// A (1+1)-ES (Rechenberg 1973; Beyer & Schwefel 2002) with the 1/5th success
// rule, added to salsa out of tree: an ask/tell SearchStrategy (the public
// salsa/train/search_strategy.hpp) and its registry entry, built with
// search_trainer_entry (salsa/train/search_trainer.hpp). One candidate per
// generation: the parent first (to know its fitness), then one mutant
// x + sigma N(0, I) per generation that replaces the parent when it is not
// worse; sigma grows by 1.5 on success and shrinks by 1.5^(-1/4) otherwise.
#pragma once

#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Core>

#include "salsa/train/search_strategy.hpp"
#include "salsa/train/trainer_registry.hpp"

namespace custom {

// The (1+1)-ES. Minimises, like every SearchStrategy.
class OnePlusOneEs final : public salsa::SearchStrategy {
 public:
  // Starts at x0 with step sigma0 (> 0) and a generator seeded with `seed`.
  OnePlusOneEs(const Eigen::VectorXd& x0, double sigma0, std::uint64_t seed);

  std::string name() const override { return "one-plus-one-es"; }
  int dimension() const override { return static_cast<int>(parent_.size()); }
  int population() const override { return 1; }
  Eigen::MatrixXd ask() override;
  void tell(const Eigen::VectorXd& fitness) override;
  bool stop() const override { return false; }  // the trainer's budget ends it
  salsa::SearchTermination termination() const override { return salsa::SearchTermination::running; }
  std::string stop_reason() const override { return ""; }
  const Eigen::VectorXd& mean() const override { return parent_; }
  double sigma() const override { return sigma_; }
  const salsa::SearchProgress& progress() const override { return progress_; }
  // Every field, through salsa's checksum-free BinaryWriter (numbers as raw bytes: bit-exact).
  void write_state(std::ostream& out) const override;
  void read_state(std::istream& in) override;

 private:
  Eigen::VectorXd parent_;     // (n) the current parent
  double parent_fitness_;      // [-] its fitness; +inf before the first tell
  double sigma_;               // [-] step size
  std::mt19937_64 rng_;        // the only random source
  Eigen::VectorXd candidate_;  // (n) the pending ask()
  bool pending_ = false;       // an ask() awaits its tell()
  salsa::SearchProgress progress_;
};

// The registry entry "one-plus-one-es": the shared search options (--space,
// --eval-episodes, --sigma, ...) and this strategy.
salsa::TrainerEntry one_plus_one_es_entry();

}  // namespace custom
