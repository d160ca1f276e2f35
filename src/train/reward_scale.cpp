// Reward-term scaling: MODEL 6's terms (rl/reward_terms) and the weights they scale.
#include "salsa/train/reward_scale.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "salsa/rl/reward_terms.hpp"

namespace salsa {

const std::vector<std::string>& reward_term_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const RewardTerm& t : reward_terms()) v.emplace_back(t.name);
    return v;
  }();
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
    if (eq == std::string::npos || find_reward_term(term) == nullptr)
      throw std::invalid_argument(
          "--reward-scale '" + std::string(text) + "': '" + item +
          "' is not TERM=FACTOR with a valid term; valid terms: " + reward_term_list());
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
        throw std::invalid_argument("--reward-scale '" + std::string(text) + "': term '" + term +
                                    "' is given twice");
    scale.emplace_back(term, factor);
    start = comma + 1;
  }
  return scale;
}

RewardWeights scale_reward_weights(RewardWeights weights, const RewardScale& scale) {
  for (const auto& [term, factor] : scale) {
    const RewardTerm* t = find_reward_term(term);
    if (t == nullptr)
      throw std::invalid_argument("scale_reward_weights: unknown term '" + term +
                                  "'; valid: " + reward_term_list());
    weights.*t->weight *= factor;
  }
  return weights;
}

}  // namespace salsa
