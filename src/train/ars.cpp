// Augmented Random Search (Mania, Guy & Recht 2018, Algorithm 2). Reads top to
// bottom: 1. options, 2. construction, 3. ask, 4. tell (top-b directions, step
// normalised by the returns' std), 5. state, 6. the registry entry.
#include "salsa/train/ars.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "salsa/core/validate.hpp"
#include "salsa/train/openai_es.hpp"
#include "salsa/train/search_trainer.hpp"
#include "salsa/train/trainer_registry.hpp"
#include "strategy_codec.hpp"

namespace salsa {

// ---- 1. options ------------------------------------------------------------

bool ArsOptions::is_valid(std::string* error) const {
  if (population != 0 && (population < 2 || population % 2 != 0))
    return detail::option_fails(error, "ArsOptions::population", population,
                                "0 (auto) or even and >= 2 (each direction in both signs)");
  SALSA_OPTION_GE(ArsOptions, top_directions, 0);
  if (population != 0 && top_directions > population / 2)
    return detail::option_fails(error, "ArsOptions::top_directions", top_directions,
                                "at most the N = population / 2 directions");
  SALSA_OPTION_GT(ArsOptions, step_size, 0.0);
  SALSA_OPTION_GT(ArsOptions, noise, 0.0);
  if (!(noise <= 1000.0))
    return detail::option_fails(error, "ArsOptions::noise", noise,
                                "<= 1000 (a step in parameter space; policy parameters are of order 1)");
  SALSA_OPTION_GE(ArsOptions, max_evaluations, 0);
  SALSA_OPTION_GE(ArsOptions, max_generations, 0);
  if (std::isnan(target_fitness))
    return detail::option_fails(error, "ArsOptions::target_fitness", target_fitness, "a number or -inf");
  SALSA_OPTION_GE(ArsOptions, noise_table_size, 0);
  return true;
}

// ---- 2. construction -------------------------------------------------------

Ars::Ars(const Eigen::VectorXd& x0, const ArsOptions& options)
    : NoiseTableSearch("Ars", options_error(options), "ArsOptions", x0, options.seed,
                       options.noise_table_size, 0xA125EEDULL),
      options_(options),
      theta_(x0) {
  population_ = options_.population == 0 ? default_openai_es_population(static_cast<int>(theta_.size()))
                                         : options_.population;
  const int directions = population_ / 2;
  top_ = options_.top_directions == 0 ? std::max(1, directions / 2) : options_.top_directions;
  if (top_ > directions)
    throw std::invalid_argument("Ars: ArsOptions::top_directions = " + std::to_string(top_) +
                                " exceeds the " + std::to_string(directions) +
                                " directions; pass at most population / 2");
}

// ---- 3. ask ----------------------------------------------------------------

void Ars::ask_into(Eigen::MatrixXd& candidates) {
  const long n = theta_.size();
  const int directions = population_ / 2;
  begin_ask(static_cast<std::size_t>(directions), n);
  candidates.resize(n, population_);
  for (int k = 0; k < directions; ++k) {
    const auto delta = window(static_cast<std::size_t>(k), n);
    candidates.col(2 * k) = theta_ + options_.noise * delta.cast<double>();
    candidates.col(2 * k + 1) = theta_ - options_.noise * delta.cast<double>();
  }
}

// ---- 4. tell -----------------------------------------------------------------

namespace {

// Returns r = -fitness, an infinite fitness replaced by the worst finite return (all infinite: empty).
Eigen::VectorXd finite_returns(const Eigen::VectorXd& fitness) {
  const Eigen::VectorXd r = -fitness;
  double worst = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < r.size(); ++k)
    if (std::isfinite(r(k))) worst = std::min(worst, r(k));
  if (!std::isfinite(worst)) return {};
  return r.unaryExpr([worst](double v) { return std::isfinite(v) ? v : worst; });
}

}  // namespace

void Ars::tell(const Eigen::VectorXd& fitness) {
  const long n = theta_.size();
  const Eigen::Index k_best = begin_tell(fitness, population_, options_.noise);
  if (k_best >= 0)
    progress_.best_x = theta_ + (k_best % 2 == 0 ? 1.0 : -1.0) * options_.noise *
                                    window(static_cast<std::size_t>(k_best / 2), n).cast<double>();
  const Eigen::VectorXd r = finite_returns(fitness);
  last_return_std_ = 0.0;
  if (r.size() > 0) {
    // 1. the b directions with the largest max(r+, r-), ties in direction order.
    std::vector<int> order(static_cast<std::size_t>(population_ / 2));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return std::max(r(2 * a), r(2 * a + 1)) > std::max(r(2 * b), r(2 * b + 1));
    });
    // 2. sigma_R: the (population) standard deviation of the 2b returns used.
    double sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < top_; ++i)
      for (int s = 0; s < 2; ++s) sum += r(2 * order[static_cast<std::size_t>(i)] + s);
    const double mean = sum / (2.0 * top_);
    for (int i = 0; i < top_; ++i)
      for (int s = 0; s < 2; ++s) sum2 += std::pow(r(2 * order[static_cast<std::size_t>(i)] + s) - mean, 2);
    last_return_std_ = std::sqrt(sum2 / (2.0 * top_));
    // 3. M += alpha / (b sigma_R) sum_top (r+ - r-) delta_k; equal returns give no step.
    if (last_return_std_ > 0.0) {
      Eigen::VectorXd step = Eigen::VectorXd::Zero(n);
      for (int i = 0; i < top_; ++i) {
        const int k = order[static_cast<std::size_t>(i)];
        step += (r(2 * k) - r(2 * k + 1)) * window(static_cast<std::size_t>(k), n).cast<double>();
      }
      theta_ += options_.step_size / (top_ * last_return_std_) * step;
    }
  }
  end_tell(theta_.allFinite(), "M became non-finite", options_.max_evaluations, options_.max_generations,
           options_.target_fitness);
}

// ---- 5. state ------------------------------------------------------------------

std::string Ars::options_fingerprint() const {
  using namespace search_detail;
  std::ostringstream f;
  const ArsOptions& o = options_;
  fingerprint_plain(f, "population", o.population);
  fingerprint_plain(f, "top_directions", o.top_directions);
  fingerprint(f, "step_size", o.step_size);
  fingerprint(f, "noise", o.noise);
  fingerprint_plain(f, "max_evaluations", o.max_evaluations);
  fingerprint_plain(f, "max_generations", o.max_generations);
  fingerprint(f, "target_fitness", o.target_fitness);
  fingerprint_plain(f, "seed", o.seed);
  fingerprint_plain(f, "noise_table_size", table_->size());
  return f.str();
}

void Ars::write_state(std::ostream& out) const {
  using namespace search_detail;
  put_header(out, name(), dimension(), options_fingerprint());
  put_rng(out, rng_);
  put_matrix(out, theta_);
  put_pending(out);
  put(out, last_return_std_);
  put_outcome(out);
  if (!out) throw std::runtime_error("Ars::write_state: the output stream failed");
}

void Ars::read_state(std::istream& in) {
  Ars next = *this;  // all or nothing
  next.read_fields(in);
  *this = std::move(next);
}

void Ars::read_fields(std::istream& in) {
  using namespace search_detail;
  check_header(in, name(), dimension(), options_fingerprint());
  rng_ = get_rng(in);
  theta_ = get_matrix<Eigen::VectorXd>(in, "M");
  if (theta_.size() != dimension()) throw std::runtime_error("search state corrupt: M has the wrong size");
  get_pending(in, static_cast<std::size_t>(population_ / 2), theta_.size());
  last_return_std_ = get<double>(in, "last_return_std");
  get_outcome(in);
}

// ---- 6. The registry entry -------------------------------------------------------

namespace {

// ArsOptions from the config's own flags and the trainer's resolved start.
ArsOptions ars_options(const TrainerConfig& c, const SearchTrainerOptions& o, const StrategyStart& s) {
  ArsOptions x;
  x.population = o.population;
  x.top_directions = static_cast<int>(c.integer("top-directions", 0));
  x.step_size = c.real("step-size", x.step_size);
  x.noise = s.sigma;
  x.seed = s.seed;
  return x;
}

}  // namespace

TrainerEntry ars_trainer_entry() {
  SearchStrategyPlugin p;
  p.population = [](const TrainerConfig&, const SearchTrainerOptions& o, int d) {
    return o.population > 0 ? o.population : default_openai_es_population(d);
  };
  p.is_valid = [](const TrainerConfig& c) {
    ArsOptions x;
    x.population = static_cast<int>(c.integer("population", 0));
    x.top_directions = static_cast<int>(c.integer("top-directions", 0));
    x.step_size = c.real("step-size", x.step_size);
    std::string error;
    return x.is_valid(&error) ? std::string() : error;
  };
  p.make = [](const TrainerConfig& c, const SearchTrainerOptions& o,
              const StrategyStart& s) -> std::unique_ptr<SearchStrategy> {
    return std::make_unique<Ars>(s.z0, ars_options(c, o, s));
  };
  p.describe = [](const TrainerConfig& c, const StrategyStart& s, nlohmann::json& j) {
    j["step_size"] = c.real("step-size", ArsOptions{}.step_size);
    j["top_directions"] = c.integer("top-directions", 0);
    j["noise"] = s.sigma;
  };
  return search_trainer_entry(
      "ars",
      "Augmented Random Search (Mania et al. 2018): top-b directions, step / reward std (V1-t; V2-t with "
      "--obs-norm)",
      {{"step-size", OptionKind::real, "", "ars: step size alpha (default 0.02)"},
       {"top-directions", OptionKind::integer, "",
        "ars: b, directions in the step (default 0: N / 2 with N = population / 2; N: V1/V2 without -t)"}},
      p);
}

}  // namespace salsa
