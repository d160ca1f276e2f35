// SNES (Schaul et al. 2011; Wierstra et al. 2014, Algorithm 6). Reads top to
// bottom: 1. options and utilities, 2. construction, 3. ask, 4. tell, 5. state,
// 6. the registry entry.
#include "salsa/train/snes.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "salsa/core/validate.hpp"
#include "salsa/train/cmaes.hpp"
#include "salsa/train/search_trainer.hpp"
#include "salsa/train/trainer_registry.hpp"
#include "strategy_codec.hpp"

namespace salsa {

// ---- 1. options and utilities ----------------------------------------------------

bool SnesOptions::is_valid(std::string* error) const {
  if (population != 0 && population < 2)
    return detail::option_fails(error, "SnesOptions::population", population, "0 (auto) or >= 2");
  SALSA_OPTION_GT(SnesOptions, sigma0, 0.0);
  if (!(sigma0 <= 1000.0))
    return detail::option_fails(error, "SnesOptions::sigma0", sigma0,
                                "<= 1000 (a step in parameter space; policy parameters are of order 1)");
  SALSA_OPTION_GT(SnesOptions, eta_mu, 0.0);
  SALSA_OPTION_GE(SnesOptions, eta_sigma, 0.0);
  SALSA_OPTION_GE(SnesOptions, max_evaluations, 0);
  SALSA_OPTION_GE(SnesOptions, max_generations, 0);
  if (std::isnan(target_fitness))
    return detail::option_fails(error, "SnesOptions::target_fitness", target_fitness, "a number or -inf");
  SALSA_OPTION_GE(SnesOptions, noise_table_size, 0);
  return true;
}

Eigen::VectorXd nes_utilities(const Eigen::VectorXd& fitness) {
  const Eigen::Index count = fitness.size();
  Eigen::VectorXd by_rank(count);
  for (Eigen::Index i = 0; i < count; ++i)
    by_rank(i) = std::max(0.0, std::log(count / 2.0 + 1.0) - std::log(static_cast<double>(i + 1)));
  by_rank = by_rank / by_rank.sum() - Eigen::VectorXd::Constant(count, 1.0 / static_cast<double>(count));
  std::vector<Eigen::Index> order(static_cast<std::size_t>(count));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return fitness(a) < fitness(b); });
  Eigen::VectorXd u(count);
  for (std::size_t first = 0; first < order.size();) {  // tie groups share their mean utility
    std::size_t last = first + 1;
    while (last < order.size() && fitness(order[last]) == fitness(order[first])) ++last;
    const double mean =
        by_rank.segment(static_cast<Eigen::Index>(first), static_cast<Eigen::Index>(last - first)).mean();
    for (std::size_t j = first; j < last; ++j) u(order[j]) = mean;
    first = last;
  }
  return u;
}

// ---- 2. construction -----------------------------------------------------------

Snes::Snes(const Eigen::VectorXd& x0, const SnesOptions& options)
    : NoiseTableSearch("Snes", options_error(options), "SnesOptions", x0, options.seed,
                       options.noise_table_size, 0x5E5EEDULL),
      options_(options),
      mu_(x0) {
  const long n = mu_.size();
  population_ = options_.population == 0 ? default_cma_population(static_cast<int>(n)) : options_.population;
  const double dn = static_cast<double>(n);
  eta_sigma_ = options_.eta_sigma > 0.0 ? options_.eta_sigma : (3.0 + std::log(dn)) / (5.0 * std::sqrt(dn));
  sigma_ = Eigen::VectorXd::Constant(n, options_.sigma0);
}

double Snes::sigma() const { return std::exp(sigma_.array().log().mean()); }

// ---- 3. ask ----------------------------------------------------------------------

void Snes::ask_into(Eigen::MatrixXd& candidates) {
  begin_ask(static_cast<std::size_t>(population_), mu_.size());
  candidates.resize(mu_.size(), population_);
  for (int k = 0; k < population_; ++k)
    candidates.col(k) = mu_ + sigma_.cwiseProduct(noise(k).cast<double>());
}

// ---- 4. tell ----------------------------------------------------------------------

void Snes::tell(const Eigen::VectorXd& fitness) {
  const long n = mu_.size();
  const Eigen::Index k_best = begin_tell(fitness, population_, sigma());
  if (k_best >= 0)
    progress_.best_x = mu_ + sigma_.cwiseProduct(noise(static_cast<int>(k_best)).cast<double>());
  // Natural gradients (Wierstra 2014, Algorithm 6): sum u_k s_k and sum u_k (s_k^2 - 1).
  const Eigen::VectorXd u = nes_utilities(fitness);
  Eigen::VectorXd grad_mu = Eigen::VectorXd::Zero(n), grad_sigma = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < population_; ++k) {
    const auto s = noise(k).cast<double>().array();
    grad_mu.array() += u(k) * s;
    grad_sigma.array() += u(k) * (s.square() - 1.0);
  }
  mu_ += options_.eta_mu * sigma_.cwiseProduct(grad_mu);
  sigma_ = sigma_.cwiseProduct((0.5 * eta_sigma_ * grad_sigma).array().exp().matrix());
  end_tell(mu_.allFinite() && sigma_.allFinite() && (sigma_.array() > 0.0).all(),
           "mu or sigma became non-finite or zero", options_.max_evaluations, options_.max_generations,
           options_.target_fitness);
}

// ---- 5. state ---------------------------------------------------------------------

std::string Snes::options_fingerprint() const {
  using namespace search_detail;
  std::ostringstream f;
  const SnesOptions& o = options_;
  fingerprint_plain(f, "population", o.population);
  fingerprint(f, "sigma0", o.sigma0);
  fingerprint(f, "eta_mu", o.eta_mu);
  fingerprint(f, "eta_sigma", o.eta_sigma);
  fingerprint_plain(f, "max_evaluations", o.max_evaluations);
  fingerprint_plain(f, "max_generations", o.max_generations);
  fingerprint(f, "target_fitness", o.target_fitness);
  fingerprint_plain(f, "seed", o.seed);
  fingerprint_plain(f, "noise_table_size", table_->size());
  return f.str();
}

void Snes::write_state(std::ostream& out) const {
  using namespace search_detail;
  put_header(out, name(), dimension(), options_fingerprint());
  put_rng(out, rng_);
  put_matrix(out, mu_);
  put_matrix(out, sigma_);
  put_pending(out);
  put_outcome(out);
  if (!out) throw std::runtime_error("Snes::write_state: the output stream failed");
}

void Snes::read_state(std::istream& in) {
  Snes next = *this;  // all or nothing
  next.read_fields(in);
  *this = std::move(next);
}

void Snes::read_fields(std::istream& in) {
  using namespace search_detail;
  check_header(in, name(), dimension(), options_fingerprint());
  rng_ = get_rng(in);
  mu_ = get_matrix<Eigen::VectorXd>(in, "mu");
  sigma_ = get_matrix<Eigen::VectorXd>(in, "sigma");
  if (mu_.size() != dimension() || sigma_.size() != dimension())
    throw std::runtime_error("search state corrupt: mu or sigma has the wrong size");
  get_pending(in, static_cast<std::size_t>(population_), mu_.size());
  get_outcome(in);
}

// ---- 6. The registry entry -----------------------------------------------------------

TrainerEntry snes_trainer_entry() {
  SearchStrategyPlugin p;
  p.population = [](const TrainerConfig&, const SearchTrainerOptions& o, int d) {
    return o.population > 0 ? o.population : default_cma_population(d);
  };
  p.is_valid = [](const TrainerConfig& c) {
    SnesOptions x;
    x.population = static_cast<int>(c.integer("population", 0));
    x.eta_sigma = c.real("eta-sigma", 0.0);
    std::string error;
    return x.is_valid(&error) ? std::string() : error;
  };
  p.make = [](const TrainerConfig& c, const SearchTrainerOptions& o,
              const StrategyStart& s) -> std::unique_ptr<SearchStrategy> {
    SnesOptions x;
    x.population = o.population;
    x.sigma0 = s.sigma;
    x.eta_sigma = c.real("eta-sigma", 0.0);
    x.seed = s.seed;
    return std::make_unique<Snes>(s.z0, x);
  };
  p.describe = [](const TrainerConfig& c, const StrategyStart& s, nlohmann::json& j) {
    const double d = static_cast<double>(s.z0.size());
    const double eta = c.real("eta-sigma", 0.0);
    j["eta_mu"] = SnesOptions{}.eta_mu;
    j["eta_sigma"] = eta > 0.0 ? eta : (3.0 + std::log(d)) / (5.0 * std::sqrt(d));
  };
  return search_trainer_entry(
      "snes", "SNES (Schaul et al. 2011): separable natural-gradient ES, learning rates set by d",
      {{"eta-sigma", OptionKind::real, "", "snes: sigma learning rate (default 0: (3 + ln d) / (5 sqrt d))"}},
      p);
}

}  // namespace salsa
