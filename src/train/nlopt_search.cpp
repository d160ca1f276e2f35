// NLopt derivative-free algorithms as an ask/tell strategy (see nlopt_search.hpp).
// Reads top to bottom: 1. algorithm table and footprints, 2. options, 3. the run:
// worker thread, objective callback and hand-over, 4. NloptSearch (preamble, ask,
// tell), 5. state (de)serialisation by replay.
#include "salsa/train/nlopt_search.hpp"

#include "salsa/core/format.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <new>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "salsa/train/search_trainer.hpp"
#include "salsa/train/trainer_registry.hpp"
#include "strategy_codec.hpp"
#include "salsa/core/validate.hpp"
#include "salsa/core/hash.hpp"

namespace salsa {

// ---- 1. algorithm table and footprints -------------------------------------

namespace {

struct AlgorithmEntry {
  const char* name;
  nlopt::algorithm id;
};

constexpr AlgorithmEntry kAlgorithms[] = {
    {"GN_ESCH", nlopt::GN_ESCH},     {"GN_CRS2_LM", nlopt::GN_CRS2_LM},       {"GN_ISRES", nlopt::GN_ISRES},
    {"LN_SBPLX", nlopt::LN_SBPLX},   {"LN_NELDERMEAD", nlopt::LN_NELDERMEAD}, {"LN_BOBYQA", nlopt::LN_BOBYQA},
    {"LN_COBYLA", nlopt::LN_COBYLA},
};

// The entry of a supported name, or nullptr.
const AlgorithmEntry* find_algorithm(const std::string& name) {
  for (const AlgorithmEntry& a : kAlgorithms)
    if (name == a.name) return &a;
  return nullptr;
}

// Throws the "unknown algorithm" error listing the valid names.
[[noreturn]] void throw_unknown_algorithm(const std::string& name) {
  throw std::invalid_argument("NloptSearchOptions::algorithm = '" + name + "': must be one of " +
                              nlopt_search_algorithm_list());
}

}  // namespace

const std::vector<std::string>& nlopt_search_algorithms() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const AlgorithmEntry& a : kAlgorithms) v.emplace_back(a.name);
    return v;
  }();
  return names;
}

std::string nlopt_search_algorithm_list() {
  std::string list;
  for (const AlgorithmEntry& a : kAlgorithms) list += (list.empty() ? "" : ", ") + std::string(a.name);
  return list;
}

NloptFootprint nlopt_footprint(const std::string& algorithm, int n_int, int population) {
  if (find_algorithm(algorithm) == nullptr) throw_unknown_algorithm(algorithm);
  const double n = n_int, pop = population;
  NloptFootprint f;
  double doubles = 0.0;
  // Array sizes read off NLopt 2.7.1's sources (esch.c, crs.c, isres.c, sbplx.c,
  // nldrmd.c, bobyqa.c, cobyla.c); rb-tree nodes and small scratch are rounded up.
  if (algorithm == "GN_ESCH") {
    const double parents = pop > 0 ? pop : 40.0;
    doubles = 2.5 * parents * (n + 2.0);
    f.evaluations_before_first_step = static_cast<long>(parents);
    f.memory_formula = "8 (np + 1.5 np) (n + 2) bytes, np = " + std::to_string(static_cast<long>(parents));
  } else if (algorithm == "GN_CRS2_LM") {
    const double points = pop > 0 ? pop : 10.0 * (n + 1.0);
    doubles = (points + 1.0) * (n + 1.0) + 6.0 * points;
    f.evaluations_before_first_step = static_cast<long>(points);
    f.memory_formula = "8 ((N + 1) (n + 1) + 6 N) bytes, N = " + std::to_string(static_cast<long>(points));
  } else if (algorithm == "GN_ISRES") {
    const double points = pop > 0 ? pop : 20.0 * (n + 1.0);
    doubles = 2.0 * points * n + 3.0 * points + n;
    f.evaluations_before_first_step = static_cast<long>(points);
    f.memory_formula = "8 (2 P n + 3 P + n) bytes, P = " + std::to_string(static_cast<long>(points));
  } else if (algorithm == "LN_SBPLX") {
    doubles = 8.0 * n + 64.0;
    f.evaluations_before_first_step = static_cast<long>(std::min(n, 5.0) + 1.0);
    f.memory_formula = "8 (8 n + 64) bytes";
  } else if (algorithm == "LN_NELDERMEAD") {
    doubles = (n + 1.0) * (n + 1.0) + 9.0 * n + 6.0;
    f.evaluations_before_first_step = static_cast<long>(n + 1.0);
    f.memory_formula = "8 ((n + 1)^2 + 9 n + 6) bytes";
  } else if (algorithm == "LN_BOBYQA") {
    const double npt = 2.0 * n + 1.0;
    doubles = (npt + 5.0) * (npt + n) + 1.5 * n * (n + 5.0);
    f.evaluations_before_first_step = static_cast<long>(npt);
    f.memory_formula = "8 ((npt + 5) (npt + n) + 1.5 n (n + 5)) bytes, npt = 2 n + 1";
  } else {  // LN_COBYLA, with the 2 n bound constraints NLopt adds
    const double m = 2.0 * n;
    doubles = n * (3.0 * n + 2.0 * m + 11.0) + 4.0 * m + 6.0 + m;
    f.evaluations_before_first_step = static_cast<long>(n + 1.0);
    f.memory_formula = "8 (n (3 n + 2 m + 11) + 5 m + 6) bytes, m = 2 n bound constraints";
  }
  f.memory_bytes = 8.0 * doubles;
  return f;
}

int nlopt_max_dimension(const std::string& algorithm, int population, double max_memory_mb) {
  const double limit = max_memory_mb * 1048576.0;
  auto fits = [&](int n) { return nlopt_footprint(algorithm, n, population).memory_bytes <= limit; };
  if (!fits(1)) return 0;
  int lo = 1, hi = 2;
  while (hi < (1 << 30) && fits(hi)) {
    lo = hi;
    hi *= 2;
  }
  if (fits(hi)) return hi;
  while (hi - lo > 1) {  // fits(lo), !fits(hi)
    const int mid = lo + (hi - lo) / 2;
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

// ---- 2. options ------------------------------------------------------------

bool NloptSearchOptions::is_valid(std::string* error) const {
  if (find_algorithm(algorithm) == nullptr)
    return detail::option_fails(error, "NloptSearchOptions::algorithm", "'" + algorithm + "'",
                                ("one of " + nlopt_search_algorithm_list()).c_str());
  SALSA_OPTION_GT(NloptSearchOptions, box_half_width, 0.0);
  SALSA_OPTION_GE(NloptSearchOptions, initial_step, 0.0);
  if (initial_step > box_half_width)
    return detail::option_fails(error, "NloptSearchOptions::initial_step", initial_step,
                                "<= box_half_width (the first steps must stay in the box)");
  SALSA_OPTION_GE(NloptSearchOptions, population, 0);
  SALSA_OPTION_GE(NloptSearchOptions, max_evaluations, 0);
  if (max_evaluations > std::numeric_limits<int>::max())
    return detail::option_fails(error, "NloptSearchOptions::max_evaluations", max_evaluations,
                                "<= 2147483647 (NLopt counts in int)");
  if (std::isnan(target_fitness))
    return detail::option_fails(error, "NloptSearchOptions::target_fitness", target_fitness,
                                "a number or -inf");
  SALSA_OPTION_GE(NloptSearchOptions, ftol_rel, 0.0);
  SALSA_OPTION_GE(NloptSearchOptions, ftol_abs, 0.0);
  SALSA_OPTION_GE(NloptSearchOptions, xtol_rel, 0.0);
  SALSA_OPTION_GE(NloptSearchOptions, xtol_abs, 0.0);
  SALSA_OPTION_GT(NloptSearchOptions, max_memory_mb, 0.0);
  return true;
}

// ---- 3. the run: worker thread, callback, hand-over ------------------------

// One NLopt run: the worker thread, the channel it shares with the main thread
// (guarded by `mutex`) and the main thread's view of the run.
struct NloptRun {
  // Shared with the worker, guarded by mutex.
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<double> request;  // (n) the point NLopt waits for
  bool has_request = false;     // request is valid and unanswered
  double reply = 0.0;           // the value for request
  bool has_reply = false;       // reply is valid and not yet taken
  bool cancel = false;          // destructor: stop as soon as possible
  bool done = false;            // optimize() has returned or thrown
  long told = 0;                // values handed to NLopt
  long budget = 0;              // max_evaluations (0: none)
  bool budget_hit = false;      // force_stop() called for the budget
  SearchTermination outcome = SearchTermination::running;
  std::string outcome_reason;
  // Used by the worker only while it runs.
  nlopt::opt opt;
  std::vector<double> start;  // x0 in, NLopt's best x out
  std::uint64_t seed = 0;
  std::thread worker;
  // Main thread only.
  Eigen::VectorXd next_point;  // copy of request once it arrived
  bool pending = false;        // an ask() awaits its tell()
  SearchProgress progress;
  std::vector<double> fitness_history;      // every told value, in order
  std::vector<std::uint64_t> point_hashes;  // FNV-1a of every told point
  SearchTermination termination = SearchTermination::running;
  std::string reason;

  ~NloptRun();
};

namespace {

// FNV-1a 64 over the bytes of a point, to check a replay asks for the same points.
std::uint64_t hash_point(const Eigen::VectorXd& x) {
  return fnv1a64(x.data(), sizeof(double) * static_cast<std::size_t>(x.size()));
}

// NLopt's objective: posts x, blocks until the main thread replies (or cancels).
double objective(unsigned n, const double* x, double* /*grad: derivative-free*/, void* data) {
  NloptRun& run = *static_cast<NloptRun*>(data);
  std::unique_lock<std::mutex> lock(run.mutex);
  if (run.cancel || run.budget_hit) {  // some loops (CRS2 init) ignore force_stop: answer at once
    run.opt.force_stop();
    return HUGE_VAL;
  }
  run.request.assign(x, x + n);
  run.has_request = true;
  run.changed.notify_all();
  run.changed.wait(lock, [&] { return run.has_reply || run.cancel; });
  if (!run.has_reply) {
    run.opt.force_stop();
    return HUGE_VAL;
  }
  run.has_reply = false;
  ++run.told;
  if (run.budget > 0 && run.told >= run.budget) {
    run.budget_hit = true;
    run.opt.force_stop();
  }
  return run.reply;
}

// Maps a positive NLopt result to a termination and reason.
void describe_result(nlopt::result r, SearchTermination& t, std::string& reason) {
  switch (r) {
    case nlopt::STOPVAL_REACHED:
      t = SearchTermination::target_fitness;
      reason = "NLopt: stopval (target_fitness) reached";
      return;
    case nlopt::FTOL_REACHED:
      t = SearchTermination::solver_converged;
      reason = "NLopt: ftol reached";
      return;
    case nlopt::XTOL_REACHED:
      t = SearchTermination::solver_converged;
      reason = "NLopt: xtol reached";
      return;
    case nlopt::MAXEVAL_REACHED:
      t = SearchTermination::max_evaluations;
      reason = "NLopt: maxeval reached";
      return;
    case nlopt::SUCCESS:
      t = SearchTermination::solver_converged;
      reason = "NLopt: success";
      return;
    default:
      t = SearchTermination::solver_failure;
      reason = "NLopt returned unexpected result " + std::to_string(static_cast<int>(r));
  }
}

// Body of the worker thread: seeds NLopt's generator, runs optimize(), records
// the outcome; no exception leaves it.
void run_worker(NloptRun& run) {
  SearchTermination t = SearchTermination::solver_failure;
  std::string reason;
  try {
    nlopt::srand(static_cast<unsigned long>(run.seed));  // thread-local in NLopt 2.7
    double f = 0.0;
    describe_result(run.opt.optimize(run.start, f), t, reason);
  } catch (const nlopt::forced_stop&) {
    const std::lock_guard<std::mutex> lock(run.mutex);
    if (run.budget_hit) {
      t = SearchTermination::max_evaluations;
      reason = "evaluation budget of " + std::to_string(run.budget) + " reached (force_stop)";
    } else {
      reason = run.cancel ? "cancelled" : "NLopt forced stop";
    }
  } catch (const nlopt::roundoff_limited&) {
    t = SearchTermination::solver_converged;
    reason = "NLopt: roundoff-limited (no further progress possible in double precision)";
  } catch (const std::bad_alloc&) {
    reason = "NLopt ran out of memory; lower the dimension or the population";
  } catch (const std::invalid_argument& e) {
    reason = std::string("NLopt rejected its arguments: ") + e.what();
  } catch (const std::exception& e) {
    reason = std::string("NLopt failed: ") + e.what();
  } catch (...) {
    reason = "NLopt failed with an unknown exception";
  }
  const std::lock_guard<std::mutex> lock(run.mutex);
  run.outcome = t;
  run.outcome_reason = reason;
  run.done = true;
  run.has_request = false;
  run.changed.notify_all();
}

// Main thread: waits for the next request or the end of the run, then mirrors it.
void await_worker(NloptRun& run) {
  std::unique_lock<std::mutex> lock(run.mutex);
  run.changed.wait(lock, [&] { return run.has_request || run.done; });
  if (run.has_request) {
    run.next_point =
        Eigen::Map<const Eigen::VectorXd>(run.request.data(), static_cast<Eigen::Index>(run.request.size()));
    return;
  }
  run.termination = run.outcome;
  run.reason = run.outcome_reason;
  lock.unlock();
  if (run.worker.joinable()) run.worker.join();
}

// Main thread: records the value of next_point, hands it to NLopt, awaits its next move.
void hand_value(NloptRun& run, double value) {
  Eigen::VectorXd f(1);
  f(0) = value;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (search_detail::record_generation(run.progress, f, nan) >= 0) run.progress.best_x = run.next_point;
  run.fitness_history.push_back(value);
  run.point_hashes.push_back(hash_point(run.next_point));
  {
    const std::lock_guard<std::mutex> lock(run.mutex);
    run.reply = value;
    run.has_reply = true;
    run.has_request = false;
  }
  run.changed.notify_all();
  await_worker(run);
}

}  // namespace

NloptRun::~NloptRun() {
  if (!worker.joinable()) return;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    cancel = true;
  }
  changed.notify_all();
  worker.join();
}

namespace {

// Builds the NLopt object, starts the worker and waits for its first request.
std::unique_ptr<NloptRun> start_run(const NloptSearchOptions& o, const Eigen::VectorXd& x0,
                                    const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  auto run = std::make_unique<NloptRun>();
  const auto n = static_cast<unsigned>(x0.size());
  try {
    run->opt = nlopt::opt(find_algorithm(o.algorithm)->id, n);
    run->opt.set_lower_bounds(std::vector<double>(lower.data(), lower.data() + n));
    run->opt.set_upper_bounds(std::vector<double>(upper.data(), upper.data() + n));
    run->opt.set_min_objective(objective, run.get());
    if (o.max_evaluations > 0) run->opt.set_maxeval(static_cast<int>(o.max_evaluations));  // backstop
    run->opt.set_stopval(o.target_fitness);
    run->opt.set_ftol_rel(o.ftol_rel);
    run->opt.set_ftol_abs(o.ftol_abs);
    run->opt.set_xtol_rel(o.xtol_rel);
    run->opt.set_xtol_abs(o.xtol_abs);
    if (o.initial_step > 0.0) run->opt.set_initial_step(o.initial_step);
    if (o.population > 0) run->opt.set_population(static_cast<unsigned>(o.population));
  } catch (const std::exception& e) {
    throw std::invalid_argument("NloptSearch: NLopt rejected the setup of " + o.algorithm + ": " + e.what());
  }
  run->budget = o.max_evaluations;
  run->seed = o.seed;
  run->start.assign(x0.data(), x0.data() + n);
  run->progress.best_x = x0;
  NloptRun* raw = run.get();
  run->worker = std::thread([raw] { run_worker(*raw); });
  await_worker(*run);
  return run;
}

}  // namespace

// ---- 4. NloptSearch --------------------------------------------------------

NloptSearch::NloptSearch(const Eigen::VectorXd& x0, const NloptSearchOptions& options)
    : options_(options), x0_(x0) {
  check_preamble();
  lower_ = x0_.array() - options_.box_half_width;
  upper_ = x0_.array() + options_.box_half_width;
  run_ = start_run(options_, x0_, lower_, upper_);
}

NloptSearch::~NloptSearch() = default;  // ~NloptRun cancels and joins the worker

void NloptSearch::check_preamble() const {
  std::string error;
  if (!options_.is_valid(&error)) throw std::invalid_argument("NloptSearch: " + error);
  if (x0_.size() < 1)
    throw std::invalid_argument("NloptSearch: x0 is empty; pass the initial point (n >= 1)");
  if (!x0_.allFinite())
    throw std::invalid_argument("NloptSearch: x0 has a non-finite entry; pass a finite initial point");
  const int n = static_cast<int>(x0_.size());
  const std::string& alg = options_.algorithm;
  const std::string at = "NloptSearch: " + alg + " at n = " + std::to_string(n);
  if (alg == "LN_BOBYQA" && n < 2)
    throw std::invalid_argument(at +
                                ": BOBYQA needs n >= 2 (Powell's quadratic model); use LN_SBPLX or "
                                "LN_NELDERMEAD for n = 1");
  if (alg == "GN_CRS2_LM" && options_.population > 0 && options_.population < n + 1)
    throw std::invalid_argument(at +
                                ": NloptSearchOptions::population = " + std::to_string(options_.population) +
                                " is below n + 1 = " + std::to_string(n + 1) +
                                " (CRS2 reflects through simplices); set 0 (10 (n + 1)) or >= n + 1");
  const NloptFootprint fp = nlopt_footprint(alg, n, options_.population);
  if (fp.memory_bytes > options_.max_memory_mb * 1048576.0) {
    std::ostringstream m;
    m << at << " needs about " << fp.memory_bytes / 1048576.0 << " MB (" << fp.memory_formula
      << "), above NloptSearchOptions::max_memory_mb = " << options_.max_memory_mb
      << "; it fits up to n = " << nlopt_max_dimension(alg, options_.population, options_.max_memory_mb)
      << ". For this n use LN_SBPLX or GN_ESCH (O(n) memory), SepCmaEs or OpenAiEs, or raise max_memory_mb";
    throw std::invalid_argument(m.str());
  }
  if (options_.max_evaluations > 0 && options_.max_evaluations < fp.evaluations_before_first_step) {
    std::ostringstream m;
    m << at << " evaluates " << fp.evaluations_before_first_step
      << " points (its initial simplex, interpolation set or population) before its first step, but "
         "NloptSearchOptions::max_evaluations = "
      << options_.max_evaluations << "; raise the budget well above " << fp.evaluations_before_first_step
      << " or use LN_SBPLX, SepCmaEs or OpenAiEs";
    throw std::invalid_argument(m.str());
  }
}

Eigen::MatrixXd NloptSearch::ask() {
  if (stop()) search_detail::throw_stopped("NloptSearch", run_->reason);
  run_->pending = true;
  return run_->next_point;  // n x 1
}

void NloptSearch::tell(const Eigen::VectorXd& fitness) {
  if (!run_->pending) throw std::logic_error("NloptSearch::tell: no pending ask(); call ask() first");
  search_detail::check_fitness("NloptSearch", fitness, 1);
  run_->pending = false;
  hand_value(*run_, fitness(0));
}

bool NloptSearch::stop() const { return run_->termination != SearchTermination::running; }
SearchTermination NloptSearch::termination() const { return run_->termination; }
std::string NloptSearch::stop_reason() const { return run_->reason; }
const SearchProgress& NloptSearch::progress() const { return run_->progress; }

// ---- 5. state (de)serialisation by replay ----------------------------------

std::string NloptSearch::options_fingerprint() const {
  using namespace search_detail;
  std::ostringstream f;
  const NloptSearchOptions& o = options_;
  fingerprint_plain(f, "algorithm", o.algorithm);
  fingerprint(f, "box_half_width", o.box_half_width);
  fingerprint(f, "initial_step", o.initial_step);
  fingerprint_plain(f, "population", o.population);
  fingerprint_plain(f, "max_evaluations", o.max_evaluations);
  fingerprint(f, "target_fitness", o.target_fitness);
  fingerprint(f, "ftol_rel", o.ftol_rel);
  fingerprint(f, "ftol_abs", o.ftol_abs);
  fingerprint(f, "xtol_rel", o.xtol_rel);
  fingerprint(f, "xtol_abs", o.xtol_abs);
  fingerprint_plain(f, "seed", o.seed);
  return f.str();
}

void NloptSearch::write_state(std::ostream& out) const {
  using namespace search_detail;
  put_header(out, name(), dimension(), options_fingerprint());
  put_matrix(out, x0_);
  put_doubles(out, run_->fitness_history);
  put<std::uint64_t>(out, run_->point_hashes.size());
  for (std::uint64_t h : run_->point_hashes) put(out, h);
  // The point NLopt waits for (0 once it has finished), so the replay also checks
  // values that have not yet moved any recorded point.
  const bool running = run_->termination == SearchTermination::running;
  put<std::uint64_t>(out, running ? hash_point(run_->next_point) : 0);
  put(out, run_->pending);
  if (!out) throw std::runtime_error("NloptSearch::write_state: the output stream failed");
}

void NloptSearch::read_state(std::istream& in) {
  using namespace search_detail;
  check_header(in, name(), dimension(), options_fingerprint());
  const auto x0 = get_matrix<Eigen::VectorXd>(in, "x0");
  const std::vector<double> values = get_doubles(in, "fitness history");
  const auto count = get<std::uint64_t>(in, "hash count");
  if (count != values.size() || x0.size() != x0_.size())
    throw std::runtime_error("search state corrupt: NLopt history sizes disagree");
  std::vector<std::uint64_t> hashes(count);
  for (std::uint64_t& h : hashes) h = get<std::uint64_t>(in, "point hash");
  const auto next_hash = get<std::uint64_t>(in, "next point hash");
  const bool pending = get<bool>(in, "pending");
  // Replay through a fresh run; *this is untouched unless it succeeds.
  const Eigen::VectorXd lower = x0.array() - options_.box_half_width;
  const Eigen::VectorXd upper = x0.array() + options_.box_half_width;
  std::unique_ptr<NloptRun> fresh = start_run(options_, x0, lower, upper);
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (fresh->termination != SearchTermination::running || hash_point(fresh->next_point) != hashes[k])
      throw std::runtime_error(
          "NloptSearch::read_state: the replay diverged at evaluation " + std::to_string(k + 1) +
          " (NLopt asked for another point); resume with the same NLopt build, options and x0");
    hand_value(*fresh, values[k]);
  }
  const bool running = fresh->termination == SearchTermination::running;
  if ((running ? hash_point(fresh->next_point) : 0) != next_hash)
    throw std::runtime_error(
        "NloptSearch::read_state: the replay diverged after evaluation " + std::to_string(values.size()) +
        " (NLopt's next point or end differs); resume with the same NLopt build, options and x0");
  fresh->pending = pending && fresh->termination == SearchTermination::running;
  x0_ = x0;
  lower_ = lower;
  upper_ = upper;
  run_ = std::move(fresh);  // the old run is cancelled and joined here
}

// ---- The registry entry ----------------------------------------------------------

bool NloptTrainerOptions::is_valid(std::string* error) const {
  SALSA_OPTION_GE(NloptTrainerOptions, box_half_width, 0.0);
  return true;
}

NloptTrainerOptions nlopt_trainer_options(const TrainerConfig& config) {
  NloptTrainerOptions o;
  o.box_half_width = config.real("box", o.box_half_width);
  return o;
}

double resolved_box(const NloptTrainerOptions& options, double sigma) {
  return options.box_half_width > 0.0 ? options.box_half_width : 10.0 * sigma;
}

namespace {

// Why NLopt cannot run at dimension d ("" when it can).
std::string nlopt_problem(const TrainerConfig& c, const SearchTrainerOptions& o, int d) {
  const NloptFootprint f = nlopt_footprint(c.variant(), d, o.population);
  if (f.memory_bytes > o.max_memory_mb * 1e6)
    return "needs " + format_bytes(f.memory_bytes) + " for d = " + std::to_string(d) + " (" +
           f.memory_formula + "), above --max-memory-mb " +
           std::to_string(static_cast<long>(o.max_memory_mb));
  const double episodes = static_cast<double>(f.evaluations_before_first_step) * o.eval_episodes;
  if (episodes > static_cast<double>(o.episodes))
    return "needs " + std::to_string(f.evaluations_before_first_step) + " evaluations (" +
           std::to_string(static_cast<long>(episodes)) + " episodes at --eval-episodes " +
           std::to_string(o.eval_episodes) + ") before its first step at d = " + std::to_string(d) +
           ", more than the budget of " + std::to_string(o.episodes) + " episodes";
  return "";
}

// Largest D in [1, hi] for which NLopt is feasible (0: none); feasibility falls with D.
int largest_nlopt_dimension(const TrainerConfig& c, const SearchTrainerOptions& o, int hi) {
  if (!nlopt_problem(c, o, 1).empty()) return 0;
  int lo = 1;
  while (lo < hi) {
    const int mid = lo + (hi - lo + 1) / 2;
    if (nlopt_problem(c, o, mid).empty()) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

}  // namespace

TrainerEntry nlopt_trainer_entry() {
  SearchStrategyPlugin p;
  p.population = [](const TrainerConfig&, const SearchTrainerOptions&, int) { return 1; };
  p.is_valid = [](const TrainerConfig& c) {
    std::string error;
    return nlopt_trainer_options(c).is_valid(&error) ? std::string() : error;
  };
  p.feasibility = [](const TrainerConfig& c, const SearchTrainerOptions& o, int d) -> std::string {
    const std::string why = nlopt_problem(c, o, d);
    if (why.empty()) return "";
    const int dmax = largest_nlopt_dimension(c, o, d);
    return c.trainer + " " + why + " in --space " + to_string(o.space) + "; " +
           (dmax > 0 ? "use --space subspace:" + std::to_string(dmax) + " (or smaller)"
                     : std::string("raise --episodes or lower --eval-episodes")) +
           " or --trainer sep-cmaes";
  };
  p.make = [](const TrainerConfig& c, const SearchTrainerOptions& o,
              const StrategyStart& s) -> std::unique_ptr<SearchStrategy> {
    NloptSearchOptions n;
    n.algorithm = c.variant();
    n.box_half_width = resolved_box(nlopt_trainer_options(c), s.sigma);
    n.initial_step = std::min(s.sigma, n.box_half_width);
    n.population = o.population;
    n.max_memory_mb = o.max_memory_mb;
    n.seed = s.seed;
    return std::make_unique<NloptSearch>(s.z0, n);
  };
  p.describe = [](const TrainerConfig& c, const StrategyStart& s, nlohmann::json& j) {
    j["box_half_width"] = resolved_box(nlopt_trainer_options(c), s.sigma);
  };
  return search_trainer_entry(
      "nlopt", "NLopt's derivative-free algorithms (nlopt:ALGORITHM) behind ask/tell",
      {{"box", OptionKind::real, "0", "nlopt: bounds z0 -/+ this (0: auto, 10 sigma)"}}, p,
      nlopt_search_algorithms());
}

}  // namespace salsa
