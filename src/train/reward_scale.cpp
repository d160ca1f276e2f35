// Reward-term scaling: the names of MODEL 6's terms and the weights they scale.
#include "salsa/train/reward_scale.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace salsa {

namespace {

// The weight of RewardWeights a term name scales.
double* weight_of(RewardWeights& w, std::string_view term) {
  if (term == "progress") return &w.progress_per_m;
  if (term == "speed") return &w.speed_deviation;
  if (term == "heading") return &w.heading_deviation;
  if (term == "input") return &w.input_magnitude;
  if (term == "input_change") return &w.input_change;
  if (term == "collision") return &w.collision;
  if (term == "out_of_bounds") return &w.out_of_bounds;
  if (term == "finish") return &w.finish;
  if (term == "timeout") return &w.timeout;
  if (term == "perceived_risk") return &w.perceived_risk;
  return nullptr;
}

// "progress, speed, ..." for messages.
std::string term_list() {
  std::string s;
  for (const std::string& t : reward_term_names()) s += (s.empty() ? "" : ", ") + t;
  return s;
}

}  // namespace

const std::vector<std::string>& reward_term_names() {
  static const std::vector<std::string> names = {"progress", "speed", "heading", "input", "input_change",
                                                 "collision", "out_of_bounds", "finish", "timeout",
                                                 "perceived_risk"};
  return names;
}

RewardScale parse_reward_scale(std::string_view text) {
  RewardScale scale;
  if (text.empty()) return scale;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item(text.substr(start, comma - start));
    const std::size_t eq = item.find('=');
    const std::string term = item.substr(0, eq);
    RewardWeights probe;
    if (eq == std::string::npos || weight_of(probe, term) == nullptr)
      throw std::invalid_argument("--reward-scale '" + std::string(text) + "': '" + item +
                                  "' is not TERM=FACTOR with a valid term; valid terms: " + term_list());
    double factor = 0.0;
    std::size_t used = 0;
    try {
      factor = std::stod(item.substr(eq + 1), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() - eq - 1 || !std::isfinite(factor))
      throw std::invalid_argument("--reward-scale '" + std::string(text) + "': the factor of '" + item +
                                  "' is not a finite number");
    for (const auto& [t, f] : scale)
      if (t == term)
        throw std::invalid_argument("--reward-scale '" + std::string(text) + "': term '" + term + "' is given twice");
    scale.emplace_back(term, factor);
    start = comma + 1;
  }
  return scale;
}

RewardWeights scale_reward_weights(RewardWeights weights, const RewardScale& scale) {
  for (const auto& [term, factor] : scale) {
    double* w = weight_of(weights, term);
    if (w == nullptr) throw std::invalid_argument("scale_reward_weights: unknown term '" + term + "'; valid: " + term_list());
    *w *= factor;
  }
  return weights;
}

}  // namespace salsa
