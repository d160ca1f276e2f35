// sep-CMA-ES (Ros & Hansen 2008): CMA-ES with diagonal covariance, O(n lambda).
// Reads top to bottom: 1. parameters, 2. construction, 3. ask, 4. tell and the
// update, 5. stopping, 6. state (de)serialisation. The fitness-history stop tests
// are shared with CmaEs (cmaes.hpp).
#include "salsa/train/sep_cmaes.hpp"

#include "salsa/train/cmaes.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "salsa/train/search_trainer.hpp"
#include "salsa/train/trainer_registry.hpp"
#include "strategy_codec.hpp"
#include "salsa/core/validate.hpp"

namespace salsa {

namespace {

// Indices 0..size-1 sorted by ascending fitness (stable: ties keep column order).
std::vector<int> argsort(const Eigen::VectorXd& fitness) {
  std::vector<int> order(static_cast<std::size_t>(fitness.size()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return fitness(a) < fitness(b); });
  return order;
}

}  // namespace

// ---- 1. parameters ---------------------------------------------------------

bool SepCmaesOptions::is_valid(std::string* error) const {
  if (population != 0 && population < 2)
    return detail::option_fails(error, "SepCmaesOptions::population", population, "0 (auto) or >= 2");
  SALSA_OPTION_GT(SepCmaesOptions, sigma0, 0.0);
  SALSA_OPTION_GE(SepCmaesOptions, max_evaluations, 0);
  SALSA_OPTION_GE(SepCmaesOptions, max_generations, 0);
  if (std::isnan(target_fitness))
    return detail::option_fails(error, "SepCmaesOptions::target_fitness", target_fitness, "a number or -inf");
  SALSA_OPTION_GE(SepCmaesOptions, tol_fun, 0.0);
  SALSA_OPTION_GE(SepCmaesOptions, tol_x, 0.0);
  SALSA_OPTION_GE(SepCmaesOptions, tol_x_up, 0.0);
  SALSA_OPTION_GE(SepCmaesOptions, tol_condition, 0.0);
  SALSA_OPTION_GE(SepCmaesOptions, ipop_restarts, 0);
  SALSA_OPTION_GE(SepCmaesOptions, noise_table_size, 0);
  if (ipop_restarts > 0) SALSA_OPTION_GT(SepCmaesOptions, ipop_factor, 1.0);
  return true;
}

CmaParameters make_sep_cma_parameters(int n, int lambda) {
  CmaParameters p = make_cma_parameters(n, lambda);
  const double scale = (n + 2.0) / 3.0;
  p.c_1 *= scale;
  p.c_mu = std::min(1.0 - p.c_1, p.c_mu * scale);
  p.eigen_interval = 0;  // no eigendecomposition
  return p;
}

// ---- 2. construction -------------------------------------------------------

SepCmaEs::SepCmaEs(const Eigen::VectorXd& x0, const SepCmaesOptions& options)
    : NoiseTableSearch("SepCmaEs", options_error(options), "SepCmaesOptions", x0, options.seed,
                       options.noise_table_size, 0x7AB1E5EEDULL),
      options_(options),
      x0_(x0) {
  const int n = static_cast<int>(x0_.size());
  start_run(options_.population == 0 ? default_cma_population(n) : options_.population);
}

void SepCmaEs::start_run(int lambda) {
  const Eigen::Index n = x0_.size();
  params_ = make_sep_cma_parameters(static_cast<int>(n), lambda);
  mean_ = x0_;
  sigma_ = options_.sigma0;
  variances_ = Eigen::VectorXd::Ones(n);
  path_c_ = Eigen::VectorXd::Zero(n);
  path_sigma_ = Eigen::VectorXd::Zero(n);
  run_generation_ = 0;
  history_ = CmaFitnessHistory{};
  offsets_.clear();
  sample_scale_.resize(0);
  pending_ = false;
}

// ---- 3. ask ----------------------------------------------------------------

void SepCmaEs::ask_into(Eigen::MatrixXd& candidates) {
  // z_k ~ N(0, I), one offset each; a new generation fixes its sqrt(c).
  if (begin_ask(static_cast<std::size_t>(params_.lambda), x0_.size())) sample_scale_ = variances_.cwiseSqrt();
  // x_k = m + sigma sqrt(c) .* z_k, recomputed from the table.
  const Eigen::VectorXd scale = sigma_ * sample_scale_;
  candidates.resize(x0_.size(), params_.lambda);
  for (int k = 0; k < params_.lambda; ++k)
    candidates.col(k) = mean_ + scale.cwiseProduct(noise(k).cast<double>());
}

// ---- 4. tell and the update ------------------------------------------------

void SepCmaEs::tell(const Eigen::VectorXd& fitness) {
  const Eigen::Index k_best = begin_tell(fitness, params_.lambda, sigma_);
  if (k_best >= 0)
    progress_.best_x =
        mean_ + sigma_ * sample_scale_.cwiseProduct(noise(static_cast<int>(k_best)).cast<double>());

  const std::vector<int> order = argsort(fitness);
  update_distribution(order);
  pending_ = false;
  ++run_generation_;
  Eigen::VectorXd sorted(fitness.size());
  for (Eigen::Index k = 0; k < sorted.size(); ++k) sorted(k) = fitness(order[static_cast<std::size_t>(k)]);
  push_fitness_history(history_, sorted, fitness_history_capacity(params_.n, params_.lambda));

  // 5. stopping: budgets are final; convergence restarts while IPOP restarts remain.
  if (!std::isfinite(sigma_) || !mean_.allFinite() || !variances_.allFinite()) {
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

void SepCmaEs::update_distribution(const std::vector<int>& order) {
  const CmaParameters& p = params_;
  const Eigen::Index n = x0_.size();
  // 1. weighted means of the selected z and of their squares (O(n mu)).
  Eigen::VectorXd z_w = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd z2_w = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < p.mu; ++i) {
    const auto z = noise(order[static_cast<std::size_t>(i)]).cast<double>().array();
    z_w.array() += p.weights(i) * z;
    z2_w.array() += p.weights(i) * z.square();
  }
  const Eigen::VectorXd y_w = sample_scale_.cwiseProduct(z_w);  // sqrt(c) .* z_w
  // 2. mean (c_m = 1).
  mean_ += sigma_ * y_w;
  // 3. step-size path: C^{-1/2} y_w = z_w exactly for a diagonal C.
  path_sigma_ = (1.0 - p.c_sigma) * path_sigma_ + std::sqrt(p.c_sigma * (2.0 - p.c_sigma) * p.mueff) * z_w;
  const double ps_norm = path_sigma_.norm();
  const double decay = 1.0 - std::pow(1.0 - p.c_sigma, 2.0 * (run_generation_ + 1));
  const bool h_sigma = ps_norm / std::sqrt(decay) < (1.4 + 2.0 / (n + 1.0)) * p.chi_n;
  // 4. covariance path and diagonal covariance (rank-one + rank-mu, diagonal terms only).
  path_c_ = (1.0 - p.c_c) * path_c_ + (h_sigma ? std::sqrt(p.c_c * (2.0 - p.c_c) * p.mueff) : 0.0) * y_w;
  const double delta_h = h_sigma ? 0.0 : p.c_c * (2.0 - p.c_c);
  variances_ = (1.0 - p.c_1 - p.c_mu + p.c_1 * delta_h) * variances_ + p.c_1 * path_c_.cwiseAbs2() +
               p.c_mu * variances_.cwiseProduct(z2_w);
  // 5. step size (cumulative step-size adaptation).
  sigma_ *= std::exp(p.c_sigma / p.d_sigma * (ps_norm / p.chi_n - 1.0));
}

// ---- 5. stopping -----------------------------------------------------------

SearchTermination SepCmaEs::check_budget() const {
  return search_detail::budget_termination(progress_, options_.max_evaluations, options_.max_generations,
                                           options_.target_fitness);
}

SearchTermination SepCmaEs::check_convergence(const Eigen::VectorXd& fitness) const {
  const int n = params_.n;
  const double sigma0 = options_.sigma0;
  if (fitness_range_below(history_, fitness, n, params_.lambda, options_.tol_fun))
    return SearchTermination::tol_fun;
  const Eigen::VectorXd stddev = variances_.cwiseSqrt();
  if (options_.tol_x > 0.0) {
    const Eigen::VectorXd spread = path_c_.cwiseAbs().cwiseMax(stddev);
    if ((sigma_ * spread.array() < options_.tol_x * sigma0).all()) return SearchTermination::tol_x;
  }
  if (options_.tol_x_up > 0.0 && sigma_ * stddev.maxCoeff() > options_.tol_x_up * sigma0)
    return SearchTermination::tol_x_up;
  if (options_.tol_condition > 0.0 && variances_.maxCoeff() > options_.tol_condition * variances_.minCoeff())
    return SearchTermination::condition_cov;
  if (options_.stop_on_no_effect) {
    // The principal axes of a diagonal C are the coordinates.
    const Eigen::Index i = run_generation_ % n;
    if (mean_(i) + 0.1 * sigma_ * stddev(i) == mean_(i)) return SearchTermination::no_effect_axis;
    const Eigen::VectorXd coord = mean_ + 0.2 * sigma_ * stddev;
    if ((coord.array() == mean_.array()).any()) return SearchTermination::no_effect_coord;
  }
  if (options_.stop_on_stagnation && fitness_stagnates(history_, run_generation_, n, params_.lambda))
    return SearchTermination::stagnation;
  return SearchTermination::running;
}

// ---- 6. state (de)serialisation --------------------------------------------

std::string SepCmaEs::options_fingerprint() const {
  using namespace search_detail;
  std::ostringstream f;
  const SepCmaesOptions& o = options_;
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
  fingerprint_plain(f, "ipop_restarts", o.ipop_restarts);
  fingerprint(f, "ipop_factor", o.ipop_factor);
  fingerprint_plain(f, "seed", o.seed);
  fingerprint_plain(f, "noise_table_size", table_->size());
  return f.str();
}

void SepCmaEs::write_state(std::ostream& out) const {
  using namespace search_detail;
  put_header(out, name(), dimension(), options_fingerprint());
  put_matrix(out, x0_);
  put<std::int32_t>(out, params_.lambda);
  put_rng(out, rng_);
  put_matrix(out, mean_);
  put(out, sigma_);
  put_matrix(out, variances_);
  put_matrix(out, path_c_);
  put_matrix(out, path_sigma_);
  put(out, run_generation_);
  put_doubles(out, history_.best);
  put_doubles(out, history_.median);
  put_pending(out);
  if (pending_) put_matrix(out, sample_scale_);
  put_progress(out, progress_);
  put<std::uint64_t>(out, restart_causes_.size());
  for (SearchTermination t : restart_causes_) put<std::int32_t>(out, static_cast<std::int32_t>(t));
  put<std::int32_t>(out, static_cast<std::int32_t>(termination_));
  put_string(out, stop_reason_);
  if (!out) throw std::runtime_error("SepCmaEs::write_state: the output stream failed");
}

void SepCmaEs::read_state(std::istream& in) {
  SepCmaEs next = *this;  // all or nothing: *this is untouched when the stream is bad
  next.read_fields(in);
  *this = std::move(next);
}

void SepCmaEs::read_fields(std::istream& in) {
  using namespace search_detail;
  check_header(in, name(), dimension(), options_fingerprint());
  x0_ = get_matrix<Eigen::VectorXd>(in, "x0");
  start_run(get<std::int32_t>(in, "lambda"));
  rng_ = get_rng(in);
  mean_ = get_matrix<Eigen::VectorXd>(in, "mean");
  sigma_ = get<double>(in, "sigma");
  variances_ = get_matrix<Eigen::VectorXd>(in, "diag C");
  path_c_ = get_matrix<Eigen::VectorXd>(in, "p_c");
  path_sigma_ = get_matrix<Eigen::VectorXd>(in, "p_sigma");
  run_generation_ = get<long>(in, "run_generation");
  history_.best = get_doubles(in, "history.best");
  history_.median = get_doubles(in, "history.median");
  get_pending(in, static_cast<std::size_t>(params_.lambda), x0_.size());
  if (pending_) {
    sample_scale_ = get_matrix<Eigen::VectorXd>(in, "sample scale");
    if (sample_scale_.size() != x0_.size())
      throw std::runtime_error("search state corrupt: the pending sample scale has the wrong size");
  }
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

TrainerEntry sep_cmaes_trainer_entry() {
  SearchStrategyPlugin p = cma_family_plugin();
  p.make = [](const TrainerConfig& c, const SearchTrainerOptions& o,
              const StrategyStart& s) -> std::unique_ptr<SearchStrategy> {
    SepCmaesOptions x;
    x.population = o.population;
    x.sigma0 = s.sigma;
    x.ipop_restarts = cma_trainer_options(c).ipop_restarts;
    x.seed = s.seed;
    return std::make_unique<SepCmaEs>(s.z0, x);
  };
  return search_trainer_entry("sep-cmaes",
                              "sep-CMA-ES (Ros & Hansen 2008): diagonal covariance, O(d) per sample",
                              {cma_ipop_option()}, p);
}

}  // namespace salsa
