// The shared part of the noise-table strategies: start checks, offsets, tell's
// bookkeeping and the common state fields.
#include "salsa/train/noise_table_search.hpp"

#include <algorithm>
#include <stdexcept>

#include "salsa/rl/seeding.hpp"
#include "strategy_codec.hpp"

namespace salsa {

NoiseTableSearch::NoiseTableSearch(const char* who, const std::string& options_error,
                                   const char* options_name, const Eigen::VectorXd& x0, std::uint64_t seed,
                                   long table_size, std::uint64_t table_salt)
    : who_(who), rng_(seed) {
  const std::string w(who);
  if (!options_error.empty()) throw std::invalid_argument(w + ": " + options_error);
  if (x0.size() < 1) throw std::invalid_argument(w + ": x0 is empty; pass the initial point (n >= 1)");
  if (!x0.allFinite())
    throw std::invalid_argument(w + ": x0 has a non-finite entry; pass a finite initial point");
  const long n = x0.size();
  if (table_size > 0 && table_size < n)
    throw std::invalid_argument(w + ": " + options_name +
                                "::noise_table_size = " + std::to_string(table_size) +
                                " is below n = " + std::to_string(n) + "; pass 0 (auto) or at least n");
  table_ = make_noise_table(table_size, n, mix_seed(seed ^ table_salt));
  progress_.best_x = x0;
}

Eigen::MatrixXd NoiseTableSearch::ask() {
  Eigen::MatrixXd candidates;
  ask_into(candidates);
  return candidates;
}

bool NoiseTableSearch::begin_ask(std::size_t count, long n) {
  if (stop()) search_detail::throw_stopped(who_, stop_reason_);
  if (pending_) return false;  // the same generation asked again: the same offsets
  offsets_.resize(count);
  for (long& o : offsets_) o = table_->draw_offset(rng_, n);
  pending_ = true;
  return true;
}

Eigen::Index NoiseTableSearch::begin_tell(const Eigen::VectorXd& fitness, Eigen::Index population,
                                          double sigma) {
  if (!pending_) throw std::logic_error(std::string(who_) + "::tell: no pending ask(); call ask() first");
  search_detail::check_fitness(who_, fitness, population);
  return search_detail::record_generation(progress_, fitness, sigma);
}

void NoiseTableSearch::end_tell(bool finite, const std::string& failure, long max_evaluations,
                                long max_generations, double target_fitness) {
  pending_ = false;
  if (!finite) {
    termination_ = SearchTermination::solver_failure;
    stop_reason_ = failure + " at generation " + std::to_string(progress_.generations);
    return;
  }
  termination_ =
      search_detail::budget_termination(progress_, max_evaluations, max_generations, target_fitness);
  if (stop() && stop_reason_.empty())
    stop_reason_ = search_detail::budget_stop_reason(termination_, progress_);
}

void NoiseTableSearch::put_pending(std::ostream& out) const {
  search_detail::put(out, pending_);
  if (pending_)
    search_detail::put_longs(out, offsets_);  // the offsets are state only while an ask() is pending
}

void NoiseTableSearch::get_pending(std::istream& in, std::size_t count, long n) {
  using namespace search_detail;
  pending_ = get<bool>(in, "pending");
  if (!pending_) return;
  offsets_ = get_longs(in, "noise offsets");
  if (offsets_.size() != count ||
      std::any_of(offsets_.begin(), offsets_.end(), [&](long o) { return o < 0 || o > table_->size() - n; }))
    throw std::runtime_error("search state corrupt: pending noise offsets have the wrong count or range");
}

void NoiseTableSearch::put_outcome(std::ostream& out) const {
  using namespace search_detail;
  put_progress(out, progress_);
  put<std::int32_t>(out, static_cast<std::int32_t>(termination_));
  put_string(out, stop_reason_);
}

void NoiseTableSearch::get_outcome(std::istream& in) {
  using namespace search_detail;
  progress_ = search_detail::get_progress(in);
  termination_ = get_termination(in, "termination");
  stop_reason_ = get_string(in, "stop_reason");
}

}  // namespace salsa
