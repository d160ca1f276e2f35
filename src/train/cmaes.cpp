// CMA-ES (Hansen 2016 tutorial) with IPOP restarts (Auger & Hansen 2005).
// Reads top to bottom: 1. parameters, 2. fitness-history stop tests (shared with
// sep-CMA-ES), 3. construction, 4. ask, 5. tell and the update, 6. stopping,
// 7. state (de)serialisation.
#include "salsa/train/cmaes.hpp"

#include "salsa/core/format.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "salsa/train/search_trainer.hpp"
#include "salsa/train/trainer_registry.hpp"
#include "strategy_codec.hpp"
#include "salsa/core/validate.hpp"
#include "salsa/core/normal.hpp"

namespace salsa {

namespace {

// Median of a sorted range [first, first + count).
double median_of_sorted(const double* first, std::size_t count) {
  const std::size_t h = count / 2;
  return count % 2 == 1 ? first[h] : 0.5 * (first[h - 1] + first[h]);
}

// Median of an unsorted slice (copied).
double median_of(std::vector<double>::const_iterator first, std::vector<double>::const_iterator last) {
  std::vector<double> v(first, last);
  std::sort(v.begin(), v.end());
  return median_of_sorted(v.data(), v.size());
}

// Indices 0..size-1 sorted by ascending fitness (stable: ties keep column order).
std::vector<int> argsort(const Eigen::VectorXd& fitness) {
  std::vector<int> order(static_cast<std::size_t>(fitness.size()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return fitness(a) < fitness(b); });
  return order;
}

// "0 (auto) or >= 2" rule of the population fields.
bool population_ok(int population) { return population == 0 || population >= 2; }

}  // namespace

// ---- 1. parameters (Hansen 2016, Table 1) ----------------------------------

bool CmaesOptions::is_valid(std::string* error) const {
  if (!population_ok(population))
    return detail::option_fails(error, "CmaesOptions::population", population, "0 (auto) or >= 2");
  SALSA_OPTION_GT(CmaesOptions, sigma0, 0.0);
  SALSA_OPTION_GE(CmaesOptions, max_evaluations, 0);
  SALSA_OPTION_GE(CmaesOptions, max_generations, 0);
  if (std::isnan(target_fitness))
    return detail::option_fails(error, "CmaesOptions::target_fitness", target_fitness, "a number or -inf");
  SALSA_OPTION_GE(CmaesOptions, tol_fun, 0.0);
  SALSA_OPTION_GE(CmaesOptions, tol_x, 0.0);
  SALSA_OPTION_GE(CmaesOptions, tol_x_up, 0.0);
  SALSA_OPTION_GE(CmaesOptions, tol_condition, 0.0);
  SALSA_OPTION_GE(CmaesOptions, eigen_interval, 0);
  SALSA_OPTION_GE(CmaesOptions, ipop_restarts, 0);
  if (ipop_restarts > 0) SALSA_OPTION_GT(CmaesOptions, ipop_factor, 1.0);
  return true;
}

int default_cma_population(int n) {
  return 4 + static_cast<int>(std::floor(3.0 * std::log(static_cast<double>(n))));
}

CmaParameters make_cma_parameters(int n, int lambda) {
  if (n < 1 || lambda < 2)
    throw std::invalid_argument("make_cma_parameters: need n >= 1 and lambda >= 2, got n = " +
                                std::to_string(n) + ", lambda = " + std::to_string(lambda));
  CmaParameters p;
  const double nd = n;
  p.n = n;
  p.lambda = lambda;
  p.mu = lambda / 2;
  p.weights.resize(p.mu);
  for (int i = 0; i < p.mu; ++i) p.weights(i) = std::log((lambda + 1) / 2.0) - std::log(i + 1.0);
  p.weights /= p.weights.sum();
  p.mueff = 1.0 / p.weights.squaredNorm();
  p.c_sigma = (p.mueff + 2.0) / (nd + p.mueff + 5.0);
  p.d_sigma = 1.0 + 2.0 * std::max(0.0, std::sqrt((p.mueff - 1.0) / (nd + 1.0)) - 1.0) + p.c_sigma;
  p.c_c = (4.0 + p.mueff / nd) / (nd + 4.0 + 2.0 * p.mueff / nd);
  p.c_1 = 2.0 / ((nd + 1.3) * (nd + 1.3) + p.mueff);
  p.c_mu = std::min(1.0 - p.c_1, 2.0 * (p.mueff - 2.0 + 1.0 / p.mueff) / ((nd + 2.0) * (nd + 2.0) + p.mueff));
  p.chi_n = std::sqrt(nd) * (1.0 - 1.0 / (4.0 * nd) + 1.0 / (21.0 * nd * nd));
  p.eigen_interval = std::max(1, static_cast<int>(std::floor(1.0 / (10.0 * nd * (p.c_1 + p.c_mu)))));
  return p;
}

// ---- 2. fitness-history stop tests (Hansen 2016 B.3; Hansen 2009 BBOB) -----

namespace {
// Generations TolFun looks back: 10 + ceil(30 n / lambda).
std::size_t tol_fun_window(int n, int lambda) {
  return 10 + static_cast<std::size_t>(std::ceil(30.0 * n / lambda));
}
// Shortest Stagnation window: 120 + ceil(30 n / lambda).
std::size_t stagnation_min_window(int n, int lambda) {
  return 120 + static_cast<std::size_t>(std::ceil(30.0 * n / lambda));
}
}  // namespace

std::size_t fitness_history_capacity(int n, int lambda) {
  return std::max<std::size_t>(20000, stagnation_min_window(n, lambda));
}

void push_fitness_history(CmaFitnessHistory& h, const Eigen::VectorXd& sorted_fitness, std::size_t capacity) {
  h.best.push_back(sorted_fitness(0));
  h.median.push_back(
      median_of_sorted(sorted_fitness.data(), static_cast<std::size_t>(sorted_fitness.size())));
  if (h.best.size() > capacity) {
    h.best.erase(h.best.begin());
    h.median.erase(h.median.begin());
  }
}

bool fitness_range_below(const CmaFitnessHistory& h, const Eigen::VectorXd& fitness, int n, int lambda,
                         double tol_fun) {
  const std::size_t window = tol_fun_window(n, lambda);
  if (tol_fun <= 0.0 || h.best.size() < window) return false;
  double lo = fitness.minCoeff(), hi = fitness.maxCoeff();
  for (auto it = h.best.end() - static_cast<std::ptrdiff_t>(window); it != h.best.end(); ++it) {
    lo = std::min(lo, *it);
    hi = std::max(hi, *it);
  }
  return hi - lo < tol_fun;
}

bool fitness_stagnates(const CmaFitnessHistory& h, long run_generations, int n, int lambda) {
  const std::size_t min_window = stagnation_min_window(n, lambda);
  if (h.best.size() < min_window) return false;
  const std::size_t window =
      std::clamp<std::size_t>(static_cast<std::size_t>(0.2 * run_generations), min_window, h.best.size());
  const auto part = static_cast<std::ptrdiff_t>(std::ceil(0.3 * static_cast<double>(window)));
  auto stalls = [&](const std::vector<double>& v) {
    const auto first = v.end() - static_cast<std::ptrdiff_t>(window);
    return median_of(v.end() - part, v.end()) >= median_of(first, first + part);
  };
  return stalls(h.best) && stalls(h.median);
}

// ---- 3. construction -------------------------------------------------------

CmaEs::CmaEs(const Eigen::VectorXd& x0, const CmaesOptions& options)
    : options_(options), x0_(x0), rng_(options.seed) {
  std::string error;
  if (!options_.is_valid(&error)) throw std::invalid_argument("CmaEs: " + error);
  if (x0_.size() < 1) throw std::invalid_argument("CmaEs: x0 is empty; pass the initial mean (n >= 1)");
  if (!x0_.allFinite())
    throw std::invalid_argument("CmaEs: x0 has a non-finite entry; pass a finite initial mean");
  if (x0_.size() > kMaxDimension)
    throw std::invalid_argument("CmaEs: dimension " + std::to_string(x0_.size()) + " exceeds " +
                                std::to_string(kMaxDimension) +
                                " (full covariance needs 2 n^2 doubles and O(n^3) eigendecompositions); "
                                "use SepCmaEs (diagonal covariance, O(n)) or OpenAiEs for large n");
  const int n = static_cast<int>(x0_.size());
  progress_.best_x = x0_;
  start_run(options_.population == 0 ? default_cma_population(n) : options_.population);
}

void CmaEs::start_run(int lambda) {
  const int n = static_cast<int>(x0_.size());
  params_ = make_cma_parameters(n, lambda);
  if (options_.eigen_interval > 0) params_.eigen_interval = options_.eigen_interval;
  mean_ = x0_;
  sigma_ = options_.sigma0;
  cov_ = Eigen::MatrixXd::Identity(n, n);
  basis_ = Eigen::MatrixXd::Identity(n, n);
  axis_ = Eigen::VectorXd::Ones(n);
  path_c_ = Eigen::VectorXd::Zero(n);
  path_sigma_ = Eigen::VectorXd::Zero(n);
  run_generation_ = 0;
  eigen_generation_ = 0;
  history_ = CmaFitnessHistory{};
  pending_ = false;
}

// ---- 4. ask ----------------------------------------------------------------

Eigen::MatrixXd CmaEs::ask() {
  if (stop()) search_detail::throw_stopped("CmaEs", stop_reason_);
  if (pending_) return candidates_;
  if (run_generation_ - eigen_generation_ >= params_.eigen_interval) update_eigensystem();
  const Eigen::Index n = x0_.size();
  // z ~ N(0, I), drawn column by column so the stream order is fixed.
  Eigen::MatrixXd z(n, params_.lambda);
  draw_standard_normals(z.data(), z.size(), rng_);
  // x_k = m + sigma B D z_k.
  const Eigen::MatrixXd y = basis_ * (axis_.asDiagonal() * z);
  candidates_ = (sigma_ * y).colwise() + mean_;
  pending_ = true;
  return candidates_;
}

void CmaEs::update_eigensystem() {
  cov_ = 0.5 * (cov_ + cov_.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov_);
  if (eig.info() != Eigen::Success)
    throw std::runtime_error("CmaEs: eigendecomposition of C failed at generation " +
                             std::to_string(progress_.generations) + " (C not finite?)");
  const double floor_value =
      std::max(eig.eigenvalues().maxCoeff(), 0.0) * 1e-20 + std::numeric_limits<double>::min();
  axis_ = eig.eigenvalues().cwiseMax(floor_value).cwiseSqrt();
  basis_ = eig.eigenvectors();
  eigen_generation_ = run_generation_;
}

// ---- 5. tell and the update (Hansen 2016, eqs. 41-47) ----------------------

void CmaEs::tell(const Eigen::VectorXd& fitness) {
  if (!pending_) throw std::logic_error("CmaEs::tell: no pending ask(); call ask() first");
  search_detail::check_fitness("CmaEs", fitness, candidates_.cols());
  const Eigen::Index k_best = search_detail::record_generation(progress_, fitness, sigma_);
  if (k_best >= 0) progress_.best_x = candidates_.col(k_best);
  pending_ = false;

  const std::vector<int> order = argsort(fitness);
  update_distribution(order);
  ++run_generation_;
  Eigen::VectorXd sorted(fitness.size());
  for (Eigen::Index k = 0; k < sorted.size(); ++k) sorted(k) = fitness(order[static_cast<std::size_t>(k)]);
  push_fitness_history(history_, sorted, fitness_history_capacity(params_.n, params_.lambda));

  // 6. stopping: budgets are final; convergence restarts while IPOP restarts remain.
  if (!std::isfinite(sigma_) || !mean_.allFinite() || !cov_.allFinite()) {
    termination_ = SearchTermination::solver_failure;
    stop_reason_ = "sigma, mean or C became non-finite at generation " +
                   std::to_string(progress_.generations) + "; check the fitness scale";
    return;
  }
  termination_ = check_budget();
  if (termination_ != SearchTermination::running) {
    stop_reason_ = search_detail::budget_stop_reason(termination_, progress_);
    return;
  }
  const SearchTermination converged = check_convergence(fitness);
  if (converged == SearchTermination::running) return;
  if (restarts() < options_.ipop_restarts) {
    restart_causes_.push_back(converged);
    const double grown = std::round(params_.lambda * options_.ipop_factor);
    start_run(static_cast<int>(std::max<double>(grown, params_.lambda + 1)));
    return;
  }
  termination_ = converged;
  stop_reason_ = std::string(to_string(converged)) + " after " + std::to_string(progress_.evaluations) +
                 " evaluations and " + std::to_string(restarts()) + " IPOP restarts";
}

void CmaEs::update_distribution(const std::vector<int>& order) {
  const CmaParameters& p = params_;
  const Eigen::Index n = x0_.size();
  // 1. selected steps y_i = (x_i:lambda - m) / sigma and their weighted mean y_w.
  Eigen::MatrixXd y_sel(n, p.mu);
  for (int i = 0; i < p.mu; ++i)
    y_sel.col(i) = (candidates_.col(order[static_cast<std::size_t>(i)]) - mean_) / sigma_;
  const Eigen::VectorXd y_w = y_sel * p.weights;
  // 2. mean (c_m = 1).
  mean_ += sigma_ * y_w;
  // 3. step-size path with C^{-1/2} y_w = B D^{-1} B^T y_w.
  const Eigen::VectorXd c_inv_sqrt_y =
      basis_ * (axis_.cwiseInverse().asDiagonal() * (basis_.transpose() * y_w));
  path_sigma_ =
      (1.0 - p.c_sigma) * path_sigma_ + std::sqrt(p.c_sigma * (2.0 - p.c_sigma) * p.mueff) * c_inv_sqrt_y;
  const double ps_norm = path_sigma_.norm();
  const double decay = 1.0 - std::pow(1.0 - p.c_sigma, 2.0 * (run_generation_ + 1));
  const bool h_sigma = ps_norm / std::sqrt(decay) < (1.4 + 2.0 / (n + 1.0)) * p.chi_n;
  // 4. covariance path and covariance (rank-one + rank-mu).
  path_c_ = (1.0 - p.c_c) * path_c_ + (h_sigma ? std::sqrt(p.c_c * (2.0 - p.c_c) * p.mueff) : 0.0) * y_w;
  const double delta_h = h_sigma ? 0.0 : p.c_c * (2.0 - p.c_c);
  const Eigen::MatrixXd y_weighted = y_sel * p.weights.cwiseSqrt().asDiagonal();
  cov_ *= 1.0 - p.c_1 - p.c_mu + p.c_1 * delta_h;
  cov_.noalias() += p.c_1 * path_c_ * path_c_.transpose();
  cov_.noalias() += p.c_mu * y_weighted * y_weighted.transpose();
  // 5. step size (cumulative step-size adaptation).
  sigma_ *= std::exp(p.c_sigma / p.d_sigma * (ps_norm / p.chi_n - 1.0));
}

// ---- 6. stopping (Hansen 2016, Appendix B.3) -------------------------------

SearchTermination CmaEs::check_budget() const {
  return search_detail::budget_termination(progress_, options_.max_evaluations, options_.max_generations,
                                           options_.target_fitness);
}

SearchTermination CmaEs::check_convergence(const Eigen::VectorXd& fitness) const {
  const int n = params_.n;
  const double sigma0 = options_.sigma0;
  if (fitness_range_below(history_, fitness, n, params_.lambda, options_.tol_fun))
    return SearchTermination::tol_fun;
  if (options_.tol_x > 0.0) {
    const Eigen::VectorXd spread = path_c_.cwiseAbs().cwiseMax(cov_.diagonal().cwiseSqrt());
    if ((sigma_ * spread.array() < options_.tol_x * sigma0).all()) return SearchTermination::tol_x;
  }
  if (options_.tol_x_up > 0.0 && sigma_ * axis_.maxCoeff() > options_.tol_x_up * sigma0)
    return SearchTermination::tol_x_up;
  if (options_.tol_condition > 0.0) {
    const double ratio = axis_.maxCoeff() / axis_.minCoeff();
    if (ratio * ratio > options_.tol_condition) return SearchTermination::condition_cov;
  }
  if (options_.stop_on_no_effect) {
    const Eigen::Index i = run_generation_ % n;
    const Eigen::VectorXd shifted = mean_ + 0.1 * sigma_ * axis_(i) * basis_.col(i);
    if ((shifted.array() == mean_.array()).all()) return SearchTermination::no_effect_axis;
    const Eigen::VectorXd coord = mean_ + 0.2 * sigma_ * cov_.diagonal().cwiseSqrt();
    if ((coord.array() == mean_.array()).any()) return SearchTermination::no_effect_coord;
  }
  if (options_.stop_on_stagnation && fitness_stagnates(history_, run_generation_, n, params_.lambda))
    return SearchTermination::stagnation;
  return SearchTermination::running;
}

// ---- 7. state (de)serialisation --------------------------------------------

std::string CmaEs::options_fingerprint() const {
  using namespace search_detail;
  std::ostringstream f;
  const CmaesOptions& o = options_;
  fingerprint_plain(f, "population", o.population);
  fingerprint(f, "sigma0", o.sigma0);
  fingerprint_plain(f, "max_evaluations", o.max_evaluations);
  fingerprint_plain(f, "max_generations", o.max_generations);
  fingerprint(f, "target_fitness", o.target_fitness);
  fingerprint(f, "tol_fun", o.tol_fun);
  fingerprint(f, "tol_x", o.tol_x);
  fingerprint(f, "tol_x_up", o.tol_x_up);
  fingerprint(f, "tol_condition", o.tol_condition);
  fingerprint_plain(f, "stop_on_no_effect", o.stop_on_no_effect);
  fingerprint_plain(f, "stop_on_stagnation", o.stop_on_stagnation);
  fingerprint_plain(f, "eigen_interval", o.eigen_interval);
  fingerprint_plain(f, "ipop_restarts", o.ipop_restarts);
  fingerprint(f, "ipop_factor", o.ipop_factor);
  fingerprint_plain(f, "seed", o.seed);
  return f.str();
}

void CmaEs::write_state(std::ostream& out) const {
  using namespace search_detail;
  put_header(out, name(), dimension(), options_fingerprint());
  put_matrix(out, x0_);
  put<std::int32_t>(out, params_.lambda);
  put_rng(out, rng_);
  put_matrix(out, mean_);
  put(out, sigma_);
  put_matrix(out, cov_);
  put_matrix(out, basis_);
  put_matrix(out, axis_);
  put_matrix(out, path_c_);
  put_matrix(out, path_sigma_);
  put(out, run_generation_);
  put(out, eigen_generation_);
  put_doubles(out, history_.best);
  put_doubles(out, history_.median);
  put(out, pending_);
  put_matrix(out, candidates_);
  put_progress(out, progress_);
  put<std::uint64_t>(out, restart_causes_.size());
  for (SearchTermination t : restart_causes_) put<std::int32_t>(out, static_cast<std::int32_t>(t));
  put<std::int32_t>(out, static_cast<std::int32_t>(termination_));
  put_string(out, stop_reason_);
  if (!out) throw std::runtime_error("CmaEs::write_state: the output stream failed");
}

void CmaEs::read_state(std::istream& in) {
  CmaEs next = *this;  // all or nothing: *this is untouched when the stream is bad
  next.read_fields(in);
  *this = std::move(next);
}

void CmaEs::read_fields(std::istream& in) {
  using namespace search_detail;
  check_header(in, name(), dimension(), options_fingerprint());
  x0_ = get_matrix<Eigen::VectorXd>(in, "x0");
  start_run(get<std::int32_t>(in, "lambda"));
  rng_ = get_rng(in);
  mean_ = get_matrix<Eigen::VectorXd>(in, "mean");
  sigma_ = get<double>(in, "sigma");
  cov_ = get_matrix<Eigen::MatrixXd>(in, "C");
  basis_ = get_matrix<Eigen::MatrixXd>(in, "B");
  axis_ = get_matrix<Eigen::VectorXd>(in, "D");
  path_c_ = get_matrix<Eigen::VectorXd>(in, "p_c");
  path_sigma_ = get_matrix<Eigen::VectorXd>(in, "p_sigma");
  run_generation_ = get<long>(in, "run_generation");
  eigen_generation_ = get<long>(in, "eigen_generation");
  history_.best = get_doubles(in, "history.best");
  history_.median = get_doubles(in, "history.median");
  pending_ = get<bool>(in, "pending");
  candidates_ = get_matrix<Eigen::MatrixXd>(in, "candidates");
  progress_ = get_progress(in);
  const auto restarts = get<std::uint64_t>(in, "restarts");
  if (restarts > 1000) throw std::runtime_error("search state corrupt: restart count");
  restart_causes_.clear();
  for (std::uint64_t i = 0; i < restarts; ++i)
    restart_causes_.push_back(get_termination(in, "restart cause"));
  termination_ = get_termination(in, "termination");
  stop_reason_ = get_string(in, "stop_reason");
}

// ---- The registry entry ----------------------------------------------------------

bool CmaTrainerOptions::is_valid(std::string* error) const {
  SALSA_OPTION_GE(CmaTrainerOptions, ipop_restarts, 0);
  return true;
}

CmaTrainerOptions cma_trainer_options(const TrainerConfig& config) {
  CmaTrainerOptions o;
  o.ipop_restarts = static_cast<int>(config.integer("ipop", o.ipop_restarts));
  return o;
}

TrainerOption cma_ipop_option() {
  return {"ipop", OptionKind::integer, "0",
          "cmaes, sep-cmaes: IPOP restarts with doubled population after a convergence stop"};
}

SearchStrategyPlugin cma_family_plugin() {
  SearchStrategyPlugin p;
  p.population = [](const TrainerConfig&, const SearchTrainerOptions& o, int d) {
    return o.population > 0 ? o.population : default_cma_population(d);
  };
  p.is_valid = [](const TrainerConfig& c) {
    std::string error;
    return cma_trainer_options(c).is_valid(&error) ? std::string() : error;
  };
  p.describe = [](const TrainerConfig& c, const StrategyStart&, nlohmann::json& j) {
    j["ipop_restarts"] = cma_trainer_options(c).ipop_restarts;
  };
  return p;
}

TrainerEntry cmaes_trainer_entry() {
  SearchStrategyPlugin p = cma_family_plugin();
  // The trainer owns the budget (episodes): the strategy's own limits stay off,
  // so a resumed run with a larger --episodes keeps the same options.
  p.feasibility = [](const TrainerConfig&, const SearchTrainerOptions& o, int d) -> std::string {
    const double bytes = 16.0 * static_cast<double>(d) * static_cast<double>(d);
    const int dmax =
        std::min<int>(CmaEs::kMaxDimension, static_cast<int>(std::sqrt(o.max_memory_mb * 1e6 / 16.0)));
    if (d <= dmax) return "";
    return "cmaes needs " + format_bytes(bytes) + " for d = " + std::to_string(d) +
           " (C and B: 16 d^2 bytes; an O(d^3) eigendecomposition; at most d = " + std::to_string(dmax) +
           ") in --space " + to_string(o.space) +
           "; use --space subspace:" + std::to_string(std::min(500, dmax)) + " or --trainer sep-cmaes";
  };
  p.make = [](const TrainerConfig& c, const SearchTrainerOptions& o,
              const StrategyStart& s) -> std::unique_ptr<SearchStrategy> {
    CmaesOptions x;
    x.population = o.population;
    x.sigma0 = s.sigma;
    x.ipop_restarts = cma_trainer_options(c).ipop_restarts;
    x.seed = s.seed;
    return std::make_unique<CmaEs>(s.z0, x);
  };
  return search_trainer_entry("cmaes", "CMA-ES (Hansen 2016): full covariance, IPOP restarts; d <= 4000",
                              {cma_ipop_option()}, p);
}

}  // namespace salsa
