// Ask/tell interface shared by the gradient-free search strategies (CMA-ES,
// sep-CMA-ES, OpenAI-ES, NLopt), plus the bookkeeping helpers they all use (the
// state codec of the built-in strategies is private: src/train/strategy_codec.hpp;
// a strategy of your own writes its state with nn/binary_io.hpp). A strategy is a pure optimiser: it proposes
// candidates and receives their fitness; it never runs an episode (DESIGN "Ask/tell for search").
//
// Convention: MINIMISATION. The caller passes, e.g., minus the mean return.
//
// Protocol:
//   while (!s.stop()) {
//     Eigen::MatrixXd X = s.ask();       // dimension() x population(): one candidate per COLUMN
//     Eigen::VectorXd f(X.cols());       // f(k) = fitness of X.col(k)
//     ...
//     s.tell(f);
//   }
//   deploy s.mean() (or s.best()).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <istream>
#include <limits>
#include <ostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace salsa {

// Why a search stopped; `running` while it has not.
enum class SearchTermination {
  running,           // not stopped
  max_evaluations,   // evaluation budget used up (options' max_evaluations)
  max_generations,   // generation budget used up (options' max_generations)
  target_fitness,    // best fitness <= options' target_fitness
  tol_fun,           // CMA: range of recent fitness values < tol_fun (Hansen 2016, B.3)
  tol_x,             // CMA: all coordinate standard deviations and sigma*p_c < tol_x*sigma0
  tol_x_up,          // CMA: sigma*max(D) grew by more than tol_x_up (sigma0 far too small)
  condition_cov,     // CMA: condition number of C above tol_condition
  no_effect_axis,    // CMA: a 0.1-sigma step along a principal axis leaves the mean unchanged
  no_effect_coord,   // CMA: a 0.2-sigma step in a coordinate leaves the mean unchanged
  stagnation,        // CMA: median best and median fitness no longer improve
  solver_converged,  // NLopt returned success (ftol/xtol/stopval reached)
  solver_failure,    // NLopt failed (exception or negative result); see stop_reason()
};

// "running", "max_evaluations", ... (the enumerator's name).
std::string_view to_string(SearchTermination t);

// One row of the per-generation log (pagmo2's Gen/Fevals/Best/sigma, DESIGN curve.csv).
struct SearchLogRow {
  long generation = 0;        // [-] generations completed, this one included (1-based)
  long evaluations = 0;       // [-] candidates evaluated so far, this generation included
  double best_fitness = 0.0;  // [-] lowest fitness in this generation
  double mean_fitness = 0.0;  // [-] mean fitness of this generation
  double best_ever = 0.0;     // [-] lowest fitness seen so far (all generations, all restarts)
  double sigma = 0.0;         // [-] step size used to sample this generation (NaN: none, NLopt)
  double grad_norm = std::numeric_limits<double>::quiet_NaN();  // [-] OpenAI-ES gradient norm; NaN: n/a
};

// Header of the text log, pagmo2-style (printed every 50 rows by callers).
std::string format_log_header();
// One log row as fixed-width text, same columns as format_log_header().
std::string format_log_row(const SearchLogRow& row);

// Counters, best point and log, kept by every strategy (composition, not inheritance).
struct SearchProgress {
  long evaluations = 0;    // [-] candidates told so far
  long generations = 0;    // [-] tell() calls so far
  Eigen::VectorXd best_x;  // (n) best candidate so far; x0 before the first tell
  double best_fitness =
      std::numeric_limits<double>::infinity();  // [-] its fitness; +inf before the first tell
  std::vector<SearchLogRow> log;                // one row per generation
};

// Abstract ask/tell search strategy. Not thread-safe: call from one thread.
class SearchStrategy {
 public:
  virtual ~SearchStrategy() = default;

  // Short name: "cmaes", "sep-cmaes", "openai-es", "nlopt:LN_BOBYQA".
  virtual std::string name() const = 0;
  // Dimension n of the search space (rows of ask()).
  virtual int dimension() const = 0;
  // Number of candidates the next ask() returns (columns); the resolved "0: auto" value.
  virtual int population() const = 0;

  // The candidates to evaluate, ONE CANDIDATE PER COLUMN: a dimension() x population()
  // matrix. Calling ask() again before tell() returns the same pending candidates.
  // Throws std::logic_error once stop() is true.
  virtual Eigen::MatrixXd ask() = 0;
  // ask() into `out` (resized when its shape differs): the same candidates, so a
  // caller that keeps `out` between generations allocates no n x population
  // matrix per generation (44 MB at the policy's n). The default moves ask() in.
  virtual void ask_into(Eigen::MatrixXd& out) { out = ask(); }
  // The fitness (to MINIMISE) of each column of the last ask(), in column order.
  // Throws std::invalid_argument when fitness.size() != columns of that ask() or a
  // value is NaN (+/-inf are accepted), std::logic_error when no ask() is pending.
  virtual void tell(const Eigen::VectorXd& fitness) = 0;
  // True once a termination criterion holds; ask() must not be called then.
  virtual bool stop() const = 0;
  // Which criterion stopped the search (`running` while none has).
  virtual SearchTermination termination() const = 0;
  // Human-readable reason of the stop ("" while running).
  virtual std::string stop_reason() const = 0;

  // The point to deploy: the distribution mean (CMA-ES, sep-CMA-ES, OpenAI-ES) or
  // the best point found (NLopt). Size n.
  virtual const Eigen::VectorXd& mean() const = 0;
  // Current step size (CMA sigma, OpenAI-ES noise sigma; NaN for NLopt).
  virtual double sigma() const = 0;
  // Counters, best candidate and log.
  virtual const SearchProgress& progress() const = 0;

  // Writes the complete state, so that read_state() on a strategy constructed with
  // the same options continues bit-identically (pending ask() included).
  virtual void write_state(std::ostream& out) const = 0;
  // Restores a state written by write_state(). Throws std::runtime_error when the
  // stream is truncated, of another strategy, dimension or options.
  virtual void read_state(std::istream& in) = 0;

  // Best candidate evaluated so far (x0 before the first tell()).
  const Eigen::VectorXd& best() const { return progress().best_x; }
  // Its fitness (+inf before the first tell()).
  double best_fitness() const { return progress().best_fitness; }
  // Candidates evaluated so far.
  long evaluations() const { return progress().evaluations; }
  // Generations (tell() calls) so far.
  long generations() const { return progress().generations; }
  // The per-generation log.
  const std::vector<SearchLogRow>& log() const { return progress().log; }
  // write_state() into a byte buffer.
  std::string save_state() const {
    std::ostringstream out(std::ios::binary);
    write_state(out);
    return std::move(out).str();
  }
  // read_state() from a byte buffer made by save_state().
  void load_state(const std::string& bytes) {
    std::istringstream in(bytes, std::ios::binary);
    read_state(in);
  }
};

// ---------------------------------------------------------------------------
// Helpers for the implementations (inline: shared by the strategy sources).
namespace search_detail {

// Throws unless fitness has `expected` finite-or-infinite values (no NaN).
inline void check_fitness(const char* who, const Eigen::VectorXd& fitness, Eigen::Index expected) {
  if (fitness.size() != expected) {
    std::ostringstream m;
    m << who << "::tell: fitness has " << fitness.size() << " values but the last ask() returned " << expected
      << " candidates (one per column); pass one fitness value per column";
    throw std::invalid_argument(m.str());
  }
  for (Eigen::Index k = 0; k < fitness.size(); ++k) {
    if (std::isnan(fitness(k))) {
      std::ostringstream m;
      m << who << "::tell: fitness(" << k << ") is NaN; score failed candidates with a large "
        << "finite value or +inf instead";
      throw std::invalid_argument(m.str());
    }
  }
}

// Updates counters, best and log for one told generation. Returns the column of
// the generation's best when it improves the best-ever (caller copies it), else -1.
inline Eigen::Index record_generation(SearchProgress& p, const Eigen::VectorXd& fitness, double sigma,
                                      double grad_norm = std::numeric_limits<double>::quiet_NaN()) {
  Eigen::Index k_best = 0;
  const double gen_best = fitness.minCoeff(&k_best);
  p.evaluations += fitness.size();
  p.generations += 1;
  const bool improved = gen_best < p.best_fitness;
  if (improved) p.best_fitness = gen_best;
  SearchLogRow row;
  row.generation = p.generations;
  row.evaluations = p.evaluations;
  row.best_fitness = gen_best;
  row.mean_fitness = fitness.mean();
  row.best_ever = p.best_fitness;
  row.sigma = sigma;
  row.grad_norm = grad_norm;
  p.log.push_back(row);
  return improved ? k_best : -1;
}

// True when a target is set (> -inf) and the best fitness reached it; with the
// default -inf a fitness of -inf does not count as reaching it.
inline bool reached_target(double best_fitness, double target) {
  return target > -std::numeric_limits<double>::infinity() && best_fitness <= target;
}

// The budget and target tests every strategy shares, in this order: the
// evaluation budget, the generation budget (0: no limit), the target; running
// when none holds.
inline SearchTermination budget_termination(const SearchProgress& p, long max_evaluations,
                                            long max_generations, double target_fitness) {
  if (max_evaluations > 0 && p.evaluations >= max_evaluations) return SearchTermination::max_evaluations;
  if (max_generations > 0 && p.generations >= max_generations) return SearchTermination::max_generations;
  if (reached_target(p.best_fitness, target_fitness)) return SearchTermination::target_fitness;
  return SearchTermination::running;
}

// The stop reason of a strategy that stopped for a budget or its target,
// e.g. "max_generations after 120 evaluations" (defined below to_string).
inline std::string budget_stop_reason(SearchTermination t, const SearchProgress& p);

// Throws std::logic_error for ask() after stop().
inline void throw_stopped(const std::string& who, const std::string& reason) {
  throw std::logic_error(who + "::ask: the search has stopped (" + reason +
                         "); check stop() before ask(), or construct a new strategy");
}

}  // namespace search_detail

// Inline definitions of the free functions above (no search_strategy.cpp).
inline std::string_view to_string(SearchTermination t) {
  switch (t) {
    case SearchTermination::running: return "running";
    case SearchTermination::max_evaluations: return "max_evaluations";
    case SearchTermination::max_generations: return "max_generations";
    case SearchTermination::target_fitness: return "target_fitness";
    case SearchTermination::tol_fun: return "tol_fun";
    case SearchTermination::tol_x: return "tol_x";
    case SearchTermination::tol_x_up: return "tol_x_up";
    case SearchTermination::condition_cov: return "condition_cov";
    case SearchTermination::no_effect_axis: return "no_effect_axis";
    case SearchTermination::no_effect_coord: return "no_effect_coord";
    case SearchTermination::stagnation: return "stagnation";
    case SearchTermination::solver_converged: return "solver_converged";
    case SearchTermination::solver_failure: return "solver_failure";
  }
  return "unknown";
}

inline std::string format_log_header() {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%8s %10s %14s %14s %14s %11s %11s", "gen", "evals", "best", "mean",
                "best_ever", "sigma", "grad_norm");
  return buf;
}

inline std::string format_log_row(const SearchLogRow& r) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%8ld %10ld %14.7g %14.7g %14.7g %11.4g %11.4g", r.generation, r.evaluations,
                r.best_fitness, r.mean_fitness, r.best_ever, r.sigma, r.grad_norm);
  return buf;
}

inline std::string search_detail::budget_stop_reason(SearchTermination t, const SearchProgress& p) {
  return std::string(to_string(t)) + " after " + std::to_string(p.evaluations) + " evaluations";
}

}  // namespace salsa
