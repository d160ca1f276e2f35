// OpenAI-ES (Salimans et al. 2017): mirrored sampling, centred ranks, Adam, L2.
// Reads top to bottom: 1. options, 2. fitness shaping, 3. construction, 4. ask,
// 5. tell (gradient estimate and Adam step), 6. state (de)serialisation.
#include "salsa/train/openai_es.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "salsa/train/search_trainer.hpp"
#include "salsa/train/trainer_registry.hpp"
#include "strategy_codec.hpp"
#include "salsa/core/validate.hpp"

namespace salsa {

// ---- 1. options ------------------------------------------------------------

bool OpenAiEsOptions::is_valid(std::string* error) const {
  if (population != 0 && (population < 2 || population % 2 != 0))
    return detail::option_fails(error, "OpenAiEsOptions::population", population,
                                "0 (auto) or even and >= 2 (antithetic pairs)");
  SALSA_OPTION_GT(OpenAiEsOptions, sigma, 0.0);
  SALSA_OPTION_GT(OpenAiEsOptions, learning_rate, 0.0);
  if (!(sigma <= 1000.0))
    return detail::option_fails(error, "OpenAiEsOptions::sigma", sigma,
                                "<= 1000 (a step in parameter space; policy parameters are of order 1)");
  SALSA_OPTION_GE(OpenAiEsOptions, weight_decay, 0.0);
  SALSA_OPTION_GE(OpenAiEsOptions, adam_beta1, 0.0);
  if (!(adam_beta1 < 1.0))
    return detail::option_fails(error, "OpenAiEsOptions::adam_beta1", adam_beta1, "< 1");
  SALSA_OPTION_GE(OpenAiEsOptions, adam_beta2, 0.0);
  if (!(adam_beta2 < 1.0))
    return detail::option_fails(error, "OpenAiEsOptions::adam_beta2", adam_beta2, "< 1");
  SALSA_OPTION_GT(OpenAiEsOptions, adam_epsilon, 0.0);
  SALSA_OPTION_GE(OpenAiEsOptions, max_evaluations, 0);
  SALSA_OPTION_GE(OpenAiEsOptions, max_generations, 0);
  SALSA_OPTION_GE(OpenAiEsOptions, noise_table_size, 0);
  if (std::isnan(target_fitness))
    return detail::option_fails(error, "OpenAiEsOptions::target_fitness", target_fitness, "a number or -inf");
  return true;
}

int default_openai_es_population(int n) {
  const int base = 4 + static_cast<int>(std::floor(3.0 * std::log(static_cast<double>(n))));
  return std::max(8, base + base % 2);
}

// ---- 2. fitness shaping (Salimans 2017, sec. 2.2) --------------------------

Eigen::VectorXd centred_rank_utilities(const Eigen::VectorXd& fitness) {
  const Eigen::Index count = fitness.size();
  Eigen::VectorXd utility = Eigen::VectorXd::Zero(count);
  if (count < 2) return utility;
  std::vector<Eigen::Index> order(static_cast<std::size_t>(count));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return fitness(a) < fitness(b); });
  // Walk tie groups [first, last) of equal fitness; each gets the mean rank.
  for (std::size_t first = 0; first < order.size();) {
    std::size_t last = first + 1;
    while (last < order.size() && fitness(order[last]) == fitness(order[first])) ++last;
    const double mean_rank = 0.5 * static_cast<double>(first + last - 1);
    const double u = (static_cast<double>(count - 1) - mean_rank) / static_cast<double>(count - 1) - 0.5;
    for (std::size_t j = first; j < last; ++j) utility(order[j]) = u;
    first = last;
  }
  return utility;
}

// ---- 3. construction -------------------------------------------------------

OpenAiEs::OpenAiEs(const Eigen::VectorXd& x0, const OpenAiEsOptions& options)
    : NoiseTableSearch("OpenAiEs", options_error(options), "OpenAiEsOptions", x0, options.seed,
                       options.noise_table_size, 0x7AB1E5EEDULL),
      options_(options),
      theta_(x0) {
  const int n = static_cast<int>(theta_.size());
  population_ = options_.population == 0 ? default_openai_es_population(n) : options_.population;
  adam_m_ = Eigen::VectorXd::Zero(n);
  adam_v_ = Eigen::VectorXd::Zero(n);
}

// ---- 4. ask ----------------------------------------------------------------

void OpenAiEs::ask_into(Eigen::MatrixXd& candidates) {
  const Eigen::Index n = theta_.size(), pairs = population_ / 2;
  begin_ask(static_cast<std::size_t>(pairs), n);  // eps_k, pair by pair
  candidates.resize(n, population_);
  for (Eigen::Index k = 0; k < pairs; ++k) {
    const auto eps = window(static_cast<std::size_t>(k), n);
    candidates.col(2 * k) = theta_ + options_.sigma * eps.cast<double>();
    candidates.col(2 * k + 1) = theta_ - options_.sigma * eps.cast<double>();
  }
}

// ---- 5. tell: gradient estimate and Adam step -------------------------------

void OpenAiEs::tell(const Eigen::VectorXd& fitness) {
  const Eigen::Index n = theta_.size(), pairs = population_ / 2;
  // 1. best candidate, rebuilt from its noise window and sign.
  const Eigen::Index k_best = begin_tell(fitness, population_, options_.sigma);
  if (k_best >= 0)
    progress_.best_x = theta_ + (k_best % 2 == 0 ? 1.0 : -1.0) * options_.sigma *
                                    window(static_cast<std::size_t>(k_best / 2), n).cast<double>();
  // 2. search gradient of the utility: g = 1/N sum_k (u_k+ - u_k-) eps_k (starter code).
  const Eigen::VectorXd u = centred_rank_utilities(fitness);
  Eigen::VectorXd pair_weight(pairs);
  for (Eigen::Index k = 0; k < pairs; ++k) pair_weight(k) = u(2 * k) - u(2 * k + 1);
  Eigen::VectorXd ascent = Eigen::VectorXd::Zero(n);
  for (Eigen::Index k = 0; k < pairs; ++k)
    ascent += pair_weight(k) * window(static_cast<std::size_t>(k), n).cast<double>();
  ascent /= static_cast<double>(population_);
  // 3. Adam on the loss gradient -g + weight_decay theta.
  const Eigen::VectorXd grad = -ascent + options_.weight_decay * theta_;
  last_gradient_norm_ = grad.norm();
  progress_.log.back().grad_norm = last_gradient_norm_;
  ++adam_steps_;
  const double b1 = options_.adam_beta1, b2 = options_.adam_beta2;
  adam_m_ = b1 * adam_m_ + (1.0 - b1) * grad;
  adam_v_ = b2 * adam_v_ + (1.0 - b2) * grad.cwiseAbs2();
  const double t = static_cast<double>(adam_steps_);
  const double step = options_.learning_rate * std::sqrt(1.0 - std::pow(b2, t)) / (1.0 - std::pow(b1, t));
  theta_ -= step * (adam_m_.array() / (adam_v_.array().sqrt() + options_.adam_epsilon)).matrix();
  // 4. stopping: budgets and target only (sigma is fixed, so no convergence test).
  end_tell(theta_.allFinite(), "theta became non-finite", options_.max_evaluations, options_.max_generations,
           options_.target_fitness);
}

// ---- 6. state (de)serialisation --------------------------------------------

std::string OpenAiEs::options_fingerprint() const {
  using namespace search_detail;
  std::ostringstream f;
  const OpenAiEsOptions& o = options_;
  fingerprint_plain(f, "population", o.population);
  fingerprint(f, "sigma", o.sigma);
  fingerprint(f, "learning_rate", o.learning_rate);
  fingerprint(f, "weight_decay", o.weight_decay);
  fingerprint(f, "adam_beta1", o.adam_beta1);
  fingerprint(f, "adam_beta2", o.adam_beta2);
  fingerprint(f, "adam_epsilon", o.adam_epsilon);
  fingerprint_plain(f, "max_evaluations", o.max_evaluations);
  fingerprint_plain(f, "max_generations", o.max_generations);
  fingerprint(f, "target_fitness", o.target_fitness);
  fingerprint_plain(f, "seed", o.seed);
  fingerprint_plain(f, "noise_table_size", table_->size());
  return f.str();
}

void OpenAiEs::write_state(std::ostream& out) const {
  using namespace search_detail;
  put_header(out, name(), dimension(), options_fingerprint());
  put_rng(out, rng_);
  put_matrix(out, theta_);
  put_matrix(out, adam_m_);
  put_matrix(out, adam_v_);
  put(out, adam_steps_);
  put_pending(out);
  put(out, last_gradient_norm_);
  put_outcome(out);
  if (!out) throw std::runtime_error("OpenAiEs::write_state: the output stream failed");
}

void OpenAiEs::read_state(std::istream& in) {
  OpenAiEs next = *this;  // all or nothing: *this is untouched when the stream is bad
  next.read_fields(in);
  *this = std::move(next);
}

void OpenAiEs::read_fields(std::istream& in) {
  using namespace search_detail;
  check_header(in, name(), dimension(), options_fingerprint());
  rng_ = get_rng(in);
  theta_ = get_matrix<Eigen::VectorXd>(in, "theta");
  adam_m_ = get_matrix<Eigen::VectorXd>(in, "adam_m");
  adam_v_ = get_matrix<Eigen::VectorXd>(in, "adam_v");
  adam_steps_ = get<long>(in, "adam_steps");
  get_pending(in, static_cast<std::size_t>(population_ / 2), theta_.size());
  last_gradient_norm_ = get<double>(in, "last_gradient_norm");
  get_outcome(in);
}

// ---- The registry entry ----------------------------------------------------------

bool OpenAiEsTrainerOptions::is_valid(std::string* error) const {
  SALSA_OPTION_GT(OpenAiEsTrainerOptions, learning_rate, 0.0);
  SALSA_OPTION_GE(OpenAiEsTrainerOptions, weight_decay, 0.0);
  return true;
}

OpenAiEsTrainerOptions openai_es_trainer_options(const TrainerConfig& config) {
  OpenAiEsTrainerOptions o;
  o.learning_rate = config.real("lr", o.learning_rate);
  o.weight_decay = config.real("weight-decay", o.weight_decay);
  return o;
}

TrainerEntry openai_es_trainer_entry() {
  SearchStrategyPlugin p;
  p.population = [](const TrainerConfig&, const SearchTrainerOptions& o, int d) {
    return o.population > 0 ? o.population : default_openai_es_population(d);
  };
  p.is_valid = [](const TrainerConfig& c) {
    std::string error;
    return openai_es_trainer_options(c).is_valid(&error) ? std::string() : error;
  };
  p.make = [](const TrainerConfig& c, const SearchTrainerOptions& o,
              const StrategyStart& s) -> std::unique_ptr<SearchStrategy> {
    const OpenAiEsTrainerOptions t = openai_es_trainer_options(c);
    OpenAiEsOptions x;
    x.population = o.population;
    x.sigma = s.sigma;
    x.learning_rate = t.learning_rate;
    x.weight_decay = t.weight_decay;
    x.seed = s.seed;
    return std::make_unique<OpenAiEs>(s.z0, x);
  };
  p.describe = [](const TrainerConfig& c, const StrategyStart&, nlohmann::json& j) {
    const OpenAiEsTrainerOptions t = openai_es_trainer_options(c);
    j["learning_rate"] = t.learning_rate;
    j["weight_decay"] = t.weight_decay;
  };
  return search_trainer_entry(
      "openai-es", "OpenAI-ES (Salimans et al. 2017): antithetic sampling, rank shaping, Adam",
      {{"lr", OptionKind::real, "", "openai-es: Adam step size (default 0.01)"},
       {"weight-decay", OptionKind::real, "", "openai-es: L2 coefficient (default 0.005)"}},
      p);
}

}  // namespace salsa
