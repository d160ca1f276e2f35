// The common ground of the strategies that perturb along windows of the shared
// noise table (noise_table.hpp): OpenAI-ES, ARS, SNES and sep-CMA-ES. Each
// generation draws its offsets once (they are the pending ask()'s state), tells
// record the generation, and the state file carries the pending offsets and the
// outcome in one layout. What differs (the update) stays in each strategy's file.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <random>
#include <string>
#include <vector>

#include "salsa/train/noise_table.hpp"
#include "salsa/train/search_strategy.hpp"

namespace salsa {

class NoiseTableSearch : public SearchStrategy {
 public:
  Eigen::MatrixXd ask() final;  // ask_into() on a fresh matrix
  bool stop() const final { return termination_ != SearchTermination::running; }
  SearchTermination termination() const final { return termination_; }
  std::string stop_reason() const final { return stop_reason_; }
  const SearchProgress& progress() const final { return progress_; }
  // The noise table the perturbations are windows of.
  const NoiseTable& noise_table() const { return *table_; }
  // The table offsets of the pending (or last) ask().
  const std::vector<long>& noise_offsets() const { return offsets_; }

  // The message of options.is_valid(), empty when valid (for the constructor below).
  template <class Options>
  static std::string options_error(const Options& options) {
    std::string error;
    return options.is_valid(&error) ? std::string() : error;
  }

 protected:
  // Throws std::invalid_argument, each message led by `who`, when options_error is
  // not empty, x0 is empty or not finite, or table_size (0: auto) is below n;
  // then seeds the offset generator with `seed` and draws the table from
  // mix_seed(seed ^ table_salt). `options_name` names the options struct in messages.
  NoiseTableSearch(const char* who, const std::string& options_error, const char* options_name,
                   const Eigen::VectorXd& x0, std::uint64_t seed, long table_size, std::uint64_t table_salt);

  // ask_into()'s start: throws once the search has stopped; without a pending ask()
  // draws `count` offsets for windows of length n and returns true (a new generation).
  bool begin_ask(std::size_t count, long n);
  // The window of offset k of the pending ask().
  Eigen::Map<const Eigen::VectorXf> window(std::size_t k, long n) const {
    return table_->window(offsets_[k], n);
  }
  // tell()'s start: a pending ask() and `population` valid values are required;
  // records the generation and returns the column that improved the best-ever, or -1.
  Eigen::Index begin_tell(const Eigen::VectorXd& fitness, Eigen::Index population, double sigma);
  // tell()'s end: the ask() is answered; a non-finite state (`finite` false) stops
  // with solver_failure and `failure` + " at generation G", else the budgets and target may stop it.
  void end_tell(bool finite, const std::string& failure, long max_evaluations, long max_generations,
                double target_fitness);

  // State layout: the pending flag, then the offsets while an ask() is pending.
  void put_pending(std::ostream& out) const;
  // Reads put_pending()'s fields; throws std::runtime_error unless there are `count`
  // offsets, each a window of length n inside the table.
  void get_pending(std::istream& in, std::size_t count, long n);
  // State layout: progress, termination and stop reason (the file's tail).
  void put_outcome(std::ostream& out) const;
  void get_outcome(std::istream& in);

  const char* who_;            // the class name that leads every message
  std::mt19937_64 rng_;        // draws the offsets: the only random source
  SharedNoiseTable table_;     // immutable, shared by copies
  std::vector<long> offsets_;  // the offsets of the pending (or last) ask()
  bool pending_ = false;       // an ask() awaits its tell()
  SearchProgress progress_;
  SearchTermination termination_ = SearchTermination::running;
  std::string stop_reason_;
};

}  // namespace salsa
