// The (1+1)-ES: ask, tell with the 1/5th success rule, its state, its entry.
#include "one_plus_one_es.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "salsa/core/binary_io.hpp"
#include "salsa/core/normal.hpp"
#include "salsa/train/search_trainer.hpp"

namespace custom {

OnePlusOneEs::OnePlusOneEs(const Eigen::VectorXd& x0, double sigma0, std::uint64_t seed)
    : parent_(x0), parent_fitness_(std::numeric_limits<double>::infinity()), sigma_(sigma0), rng_(seed) {
  if (x0.size() == 0 || !(sigma0 > 0.0))
    throw std::invalid_argument("OnePlusOneEs: needs a non-empty x0 and sigma0 > 0 (got " +
                                std::to_string(sigma0) + ")");
  progress_.best_x = x0;
}

Eigen::MatrixXd OnePlusOneEs::ask() {
  if (!pending_) {
    candidate_ = parent_;
    if (std::isfinite(parent_fitness_)) {  // the first generation evaluates the parent itself
      Eigen::MatrixXd z(parent_.size(), 1);
      salsa::draw_standard_normals(z.data(), static_cast<std::size_t>(z.size()), rng_);
      candidate_ += sigma_ * z.col(0);
    }
    pending_ = true;
  }
  return candidate_;
}

void OnePlusOneEs::tell(const Eigen::VectorXd& fitness) {
  if (!pending_) throw std::logic_error("OnePlusOneEs::tell: no ask() is pending");
  salsa::search_detail::check_fitness("OnePlusOneEs", fitness, 1);
  pending_ = false;
  if (salsa::search_detail::record_generation(progress_, fitness, sigma_) >= 0) progress_.best_x = candidate_;
  const bool first = !std::isfinite(parent_fitness_);
  if (first || fitness(0) <= parent_fitness_) {
    if (!first) sigma_ *= 1.5;
    parent_ = candidate_;
    parent_fitness_ = fitness(0);
  } else {
    sigma_ *= std::pow(1.5, -0.25);
  }
}

namespace {

// Writes a vector with its size.
void write_vector(salsa::BinaryWriter& w, const Eigen::VectorXd& v) {
  w.write_u64(static_cast<std::uint64_t>(v.size()));
  w.write_bytes(v.data(), sizeof(double) * static_cast<std::size_t>(v.size()));
}

// Reads what write_vector wrote (at most 1e8 entries).
Eigen::VectorXd read_vector(salsa::BinaryReader& r, const char* section) {
  const std::uint64_t n = r.read_u64(section);
  if (n > 100000000) r.fail_corrupt(std::string("implausible size of ") + section);
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  r.read_bytes(v.data(), sizeof(double) * n, section);
  return v;
}

}  // namespace

void OnePlusOneEs::write_state(std::ostream& out) const {
  salsa::BinaryWriter w(out);
  std::ostringstream rng;
  rng << rng_;
  const std::string text = rng.str();
  write_vector(w, parent_);
  w.write_f64(parent_fitness_);
  w.write_f64(sigma_);
  w.write_u64(text.size());
  w.write_bytes(text.data(), text.size());
  write_vector(w, pending_ ? candidate_ : Eigen::VectorXd());
  w.write_u64(static_cast<std::uint64_t>(progress_.evaluations));
  w.write_u64(static_cast<std::uint64_t>(progress_.generations));
  write_vector(w, progress_.best_x);
  w.write_f64(progress_.best_fitness);
  w.write_u64(progress_.log.size());
  for (const salsa::SearchLogRow& row : progress_.log) {
    w.write_u64(static_cast<std::uint64_t>(row.generation));
    w.write_u64(static_cast<std::uint64_t>(row.evaluations));
    for (double v : {row.best_fitness, row.mean_fitness, row.best_ever, row.sigma, row.grad_norm})
      w.write_f64(v);
  }
}

void OnePlusOneEs::read_state(std::istream& in) {
  salsa::BinaryReader r(in, "one-plus-one-es state");
  Eigen::VectorXd parent = read_vector(r, "parent");
  if (parent.size() != parent_.size())
    throw std::runtime_error("one-plus-one-es state has dimension " + std::to_string(parent.size()) +
                             ", not " + std::to_string(parent_.size()));
  parent_ = std::move(parent);
  parent_fitness_ = r.read_f64("parent fitness");
  sigma_ = r.read_f64("sigma");
  std::string text(r.read_u64("rng"), '\0');
  r.read_bytes(text.data(), text.size(), "rng");
  std::istringstream(text) >> rng_;
  candidate_ = read_vector(r, "candidate");
  pending_ = candidate_.size() > 0;
  progress_.evaluations = static_cast<long>(r.read_u64("progress"));
  progress_.generations = static_cast<long>(r.read_u64("progress"));
  progress_.best_x = read_vector(r, "best");
  progress_.best_fitness = r.read_f64("progress");
  progress_.log.resize(r.read_u64("log"));
  for (salsa::SearchLogRow& row : progress_.log) {
    row.generation = static_cast<long>(r.read_u64("log"));
    row.evaluations = static_cast<long>(r.read_u64("log"));
    for (double* v : {&row.best_fitness, &row.mean_fitness, &row.best_ever, &row.sigma, &row.grad_norm})
      *v = r.read_f64("log");
  }
}

salsa::TrainerEntry one_plus_one_es_entry() {
  salsa::SearchStrategyPlugin p;
  p.population = [](const salsa::TrainerConfig&, const salsa::SearchTrainerOptions&, int) { return 1; };
  p.make = [](const salsa::TrainerConfig&, const salsa::SearchTrainerOptions&,
              const salsa::StrategyStart& s) -> std::unique_ptr<salsa::SearchStrategy> {
    return std::make_unique<OnePlusOneEs>(s.z0, s.sigma, s.seed);
  };
  return salsa::search_trainer_entry("one-plus-one-es",
                                     "(1+1)-ES with the 1/5th success rule (examples/custom_trainer)", {}, p);
}

}  // namespace custom
