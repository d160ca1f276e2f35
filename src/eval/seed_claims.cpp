#include "salsa/eval/seed_claims.hpp"

#include <cstdio>
#include <stdexcept>

namespace salsa {

std::vector<ClaimTally> tally_claims(const std::vector<std::vector<PaperClaim>>& per_seed) {
  if (per_seed.empty()) throw std::invalid_argument("tally_claims: no seed to count");
  const auto& first = per_seed.front();
  std::vector<ClaimTally> out(first.size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    out[k].claim = first[k].claim;
    out[k].paper = first[k].paper;
  }
  for (std::size_t s = 0; s < per_seed.size(); ++s) {
    const auto& claims = per_seed[s];
    if (claims.size() != first.size())
      throw std::invalid_argument("tally_claims: seed " + std::to_string(s) + " has " +
                                  std::to_string(claims.size()) + " claims, seed 0 has " +
                                  std::to_string(first.size()));
    for (std::size_t k = 0; k < claims.size(); ++k) {
      if (claims[k].claim != first[k].claim)
        throw std::invalid_argument("tally_claims: claim " + std::to_string(k) + " of seed " +
                                    std::to_string(s) + " is '" + claims[k].claim + "', of seed 0 '" +
                                    first[k].claim + "'");
      out[k].holds += claims[k].agrees;
      ++out[k].seeds;
    }
  }
  for (auto& t : out) t.interval = wilson_interval(t.holds, t.seeds);
  return out;
}

EvaluationSample pool_samples(const std::vector<EvaluationSample>& samples, const std::string& label) {
  if (samples.empty()) throw std::invalid_argument("pool_samples: no sample to pool");
  EvaluationSample pooled;
  pooled.label = label;
  pooled.values.resize(samples.front().values.size());
  for (const EvaluationSample& s : samples) {
    if (s.values.size() != pooled.values.size())
      throw std::invalid_argument("pool_samples: " + s.source + " has " + std::to_string(s.values.size()) +
                                  " metrics, " + samples.front().source + " has " +
                                  std::to_string(pooled.values.size()));
    pooled.source += (pooled.source.empty() ? "" : ",") + s.source;
    pooled.episodes += s.episodes;
    pooled.finished += s.finished;
    pooled.collision += s.collision;
    pooled.out_of_bounds += s.out_of_bounds;
    pooled.timeout += s.timeout;
    pooled.threshold_reached += s.threshold_reached;
    for (std::size_t m = 0; m < s.values.size(); ++m)
      pooled.values[m].insert(pooled.values[m].end(), s.values[m].begin(), s.values[m].end());
  }
  return pooled;
}

std::string claim_tally_markdown(const std::vector<ClaimTally>& tallies) {
  std::string md = "| claim | paper | seeds where it holds | 95 % interval (Wilson) |\n|---|---|---|---|\n";
  for (const ClaimTally& t : tallies) {
    char interval[64];
    std::snprintf(interval, sizeof interval, "[%.0f %%, %.0f %%]", 100.0 * t.interval.lower,
                  100.0 * t.interval.upper);
    md += "| " + t.claim + " | " + t.paper + " | " + std::to_string(t.holds) + "/" + std::to_string(t.seeds) +
          " | " + interval + " |\n";
  }
  return md;
}

}  // namespace salsa
