// NLopt's derivative-free algorithms behind the ask/tell interface.
//
// NLopt calls its objective one point at a time from inside optimize(), so
// optimize() runs on a worker std::thread: its objective callback posts the point
// it wants and blocks on a condition variable until tell() hands the value back.
// ask() therefore returns a population of ONE column (the point NLopt asks for);
// tell() returns after NLopt has computed its next point or finished, so stop() is
// exact at all times. The worker is cancelled (force_stop) and joined by the
// destructor, also mid-run. Every NLopt exception or negative result becomes
// stop() with termination() == solver_failure and a reason; nothing escapes the
// worker. NLopt's random generator (GN_* algorithms) is thread-local in NLopt 2.7
// and is seeded from options.seed on the worker before optimize(), so runs are
// reproducible and independent of other threads.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "salsa/train/search_strategy.hpp"

namespace salsa {

struct TrainerConfig;
struct TrainerEntry;

// Options of NloptSearch.
struct NloptSearchOptions {
  std::string algorithm = "LN_SBPLX";  // [-] one of nlopt_search_algorithms(); see docs/search.md
  double box_half_width =
      1.0;  // [-] bounds x0 -/+ this in every coordinate (NLopt's GN_* algorithms need finite bounds)
  double initial_step = 0.0;  // [-] initial step of the LN_* algorithms; 0: NLopt's default (half the box
                              // half-width here); else <= box_half_width
  int population = 0;         // [-] GN_* population; 0: NLopt's default (GN_ESCH 40 parents + 60 offspring,
                              // GN_CRS2_LM 10 (n+1), GN_ISRES 20 (n+1))
  long max_evaluations = 0;   // [-] evaluation budget: the callback calls force_stop() on reaching it (NLopt
                              // maxeval as backstop); 0: no limit
  double target_fitness = -std::numeric_limits<double>::infinity();  // [-] NLopt stopval: stop once a fitness
                                                                     // <= this; -inf: never
  double ftol_rel = 0.0;    // [-] NLopt ftol_rel (relative change of the best fitness); 0: off
  double ftol_abs = 0.0;    // [-] NLopt ftol_abs; 0: off
  double xtol_rel = 1e-10;  // [-] NLopt xtol_rel (relative change of x); 0: off
  double xtol_abs = 0.0;    // [-] NLopt xtol_abs (same in every coordinate); 0: off
  double max_memory_mb =
      1024.0;  // [MB] refuse at construction when the algorithm's estimated working memory exceeds this
  std::uint64_t seed =
      1;  // [-] seed of NLopt's (thread-local) generator, set on the worker before optimize()

  // Ceres-style validation (also rejects an unknown algorithm, listing the valid ones).
  bool is_valid(std::string* error) const;
};

// The supported algorithm names: GN_ESCH, GN_CRS2_LM, GN_ISRES, LN_SBPLX,
// LN_NELDERMEAD, LN_BOBYQA, LN_COBYLA.
const std::vector<std::string>& nlopt_search_algorithms();
// "GN_ESCH, GN_CRS2_LM, ..." (for error messages).
std::string nlopt_search_algorithm_list();

// What an algorithm needs at dimension n (population 0: NLopt's default).
struct NloptFootprint {
  double memory_bytes = 0.0;  // [B] estimated working memory of NLopt's implementation
  long evaluations_before_first_step =
      0;  // [-] evaluations of the initial design (simplex, interpolation set, population)
  std::string memory_formula;  // [-] the estimate, e.g. "8 (7.5 n^2 + 7.5 n) bytes"
};
// The footprint of a supported algorithm; throws std::invalid_argument for another name.
NloptFootprint nlopt_footprint(const std::string& algorithm, int n, int population);
// Largest n whose estimated memory fits max_memory_mb (0 if none does).
int nlopt_max_dimension(const std::string& algorithm, int population, double max_memory_mb);

struct NloptRun;  // the worker thread and its hand-over channel (nlopt_search.cpp)

// NLopt derivative-free search (MINIMISATION). ask() is dimension x 1.
class NloptSearch final : public SearchStrategy {
 public:
  // Starts NLopt at x0 inside the box x0 -/+ box_half_width. Throws
  // std::invalid_argument when the options are invalid, x0 is empty or not finite,
  // or the algorithm is infeasible at this dimension: estimated memory above
  // max_memory_mb, a budget smaller than the initial design, a GN_CRS2_LM population
  // below n + 1, or LN_BOBYQA with n < 2. The message names the limit and what
  // would work.
  explicit NloptSearch(const Eigen::VectorXd& x0, const NloptSearchOptions& options = {});
  // Cancels the worker (force_stop) and joins it, even mid-run.
  ~NloptSearch() override;
  NloptSearch(const NloptSearch&) = delete;
  NloptSearch& operator=(const NloptSearch&) = delete;

  std::string name() const override { return "nlopt:" + options_.algorithm; }
  int dimension() const override { return static_cast<int>(x0_.size()); }
  // Always 1: NLopt evaluates one point at a time.
  int population() const override { return 1; }
  // dimension x 1: the point NLopt waits for. Repeated before tell(): the same point.
  Eigen::MatrixXd ask() override;
  // Hands the value (size 1) to NLopt and waits for its next point or its end.
  void tell(const Eigen::VectorXd& fitness) override;
  bool stop() const override;
  SearchTermination termination() const override;
  std::string stop_reason() const override;
  // NLopt has no distribution: the point to deploy is the best point found (best()).
  const Eigen::VectorXd& mean() const override { return best(); }
  // NaN: NLopt exposes no step size.
  double sigma() const override { return std::numeric_limits<double>::quiet_NaN(); }
  const SearchProgress& progress() const override;
  // Writes x0, the told values and a hash of each point; read_state() replays them
  // through a fresh NLopt run (no fitness is recomputed) and checks every point.
  void write_state(std::ostream& out) const override;
  void read_state(std::istream& in) override;

  // The options given at construction.
  const NloptSearchOptions& options() const { return options_; }
  // Lower and upper bounds (n each).
  const Eigen::VectorXd& lower_bounds() const { return lower_; }
  const Eigen::VectorXd& upper_bounds() const { return upper_; }

 private:
  // Checks options, x0 and the feasibility limits; throws std::invalid_argument.
  void check_preamble() const;
  // Fingerprint of options_ for the state header.
  std::string options_fingerprint() const;

  NloptSearchOptions options_;
  Eigen::VectorXd x0_;             // (n) initial point, centre of the box
  Eigen::VectorXd lower_;          // (n) x0 - box_half_width
  Eigen::VectorXd upper_;          // (n) x0 + box_half_width
  std::unique_ptr<NloptRun> run_;  // worker, channel and main-thread view of the run
};

// The trainer options of the nlopt family beyond the shared search options.
struct NloptTrainerOptions {
  double box_half_width = 0.0;  // [-] --box: bounds z0 -/+ this; 0: auto = 10 sigma

  // Ceres-style validation: false and a message naming the field, value and rule.
  bool is_valid(std::string* error) const;
};

// The NLopt trainer options of a config (--box); std::invalid_argument for an unreadable value.
NloptTrainerOptions nlopt_trainer_options(const TrainerConfig& config);
// The resolved box half-width: box_half_width, or 10 sigma.
double resolved_box(const NloptTrainerOptions& options, double sigma);
// The registry family "nlopt" (nlopt:ALGORITHM, one of nlopt_search_algorithms()).
TrainerEntry nlopt_trainer_entry();

}  // namespace salsa
