// The paper's claims over several training seeds (`salsa reproduce --seeds N`):
// in how many seeds each claim holds, with a Wilson 95 % interval, and the
// evaluations of all seeds pooled per robot. A claim that holds for one seed
// is an example; the tally says how often it holds.
#pragma once

#include <string>
#include <vector>

#include "salsa/eval/evaluation_comparison.hpp"
#include "salsa/eval/paper_claims.hpp"
#include "salsa/eval/proportions.hpp"

namespace salsa {

// One claim of check_paper_claims, counted over seeds.
struct ClaimTally {
  std::string claim;            // as in PaperClaim::claim
  std::string paper;            // the paper's number
  int holds = 0;                // [-] seeds whose run supports the claim
  int seeds = 0;                // [-] seeds checked
  ProportionInterval interval;  // Wilson 95 % interval of holds / seeds
};

// Counts, claim by claim, the seeds in which each holds. `per_seed[s]` is the
// check_paper_claims result of seed s; every seed must list the same claims in
// the same order (std::invalid_argument naming the first that differs), and
// there must be at least one seed.
std::vector<ClaimTally> tally_claims(const std::vector<std::vector<PaperClaim>>& per_seed);

// The samples of one robot from several seeds as one sample labelled `label`:
// the counts added, the values of every metric concatenated in seed order.
// Throws std::invalid_argument when `samples` is empty or the samples hold
// different numbers of metrics.
EvaluationSample pool_samples(const std::vector<EvaluationSample>& samples, const std::string& label);

// The report's claim table: per claim the paper's number, "k/N" seeds and the
// interval in percent.
std::string claim_tally_markdown(const std::vector<ClaimTally>& tallies);

}  // namespace salsa
