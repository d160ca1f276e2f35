// Fidelity of a replan backend: the outcomes of the pedestrian-pedestrian
// scenarios (MODEL 4) per backend, and whether a candidate's salsa and
// collision rates agree with a reference backend's (IPOPT, the original
// model's solver) in every scenario. Read from `salsa simulate` outputs;
// `salsa fidelity` writes the table. The rule: docs/planner.md.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "salsa/eval/csv.hpp"
#include "salsa/eval/proportions.hpp"

namespace salsa {

// The outcomes of one scenario under one backend.
struct ScenarioOutcomes {
  std::string scenario;
  long episodes = 0;
  long finished = 0, collisions = 0, out_of_bounds = 0, timeouts = 0;
  long salsas = 0;                           // episodes where both pedestrians switched side >= 2 times
  std::array<long, 4> switches{0, 0, 0, 0};  // pedestrians with 0, 1, 2, 3+ switches (2 per episode)
  long replans = 0;                          // replans of both pedestrians (first plans excluded)
  long solves = 0;                           // replans + each pedestrian's first plan
  long solver_failures = 0;

  // Counts one episode: its end state by its episodes.csv name and, per
  // pedestrian, its side switches, replans and solver failures. Throws
  // std::invalid_argument for an unknown end state.
  void add_episode(std::string_view end_state, std::array<long, 2> side_switches,
                   std::array<long, 2> replan_counts, std::array<long, 2> failures);
};

// Groups the rows of a simulate episodes.csv by scenario, in order of first
// appearance. Throws std::runtime_error naming the file when a needed column
// is missing, a count is not a whole number >= 0, or an end state is unknown.
std::vector<ScenarioOutcomes> scenario_outcomes(const CsvTable& episodes);

// One candidate-vs-reference comparison of one rate in one scenario.
struct RateComparison {
  std::string scenario, rate;  // rate: "salsa" or "collision"
  long reference_k = 0, reference_n = 0, candidate_k = 0, candidate_n = 0;
  ProportionTest z;           // pooled two-proportion z-test (the decision)
  ProportionTest fisher;      // Fisher's exact test (the check at small counts)
  double p_bonferroni = 1.0;  // min(1, z.p_value * comparisons)
  bool agrees = true;         // p_bonferroni >= alpha
};

// The verdict for one candidate backend.
struct FidelityVerdict {
  std::vector<RateComparison> comparisons;  // per scenario: salsa, then collision
  int comparisons_count = 0;                // the Bonferroni factor (2 x scenarios)
  double alpha = 0.05;
  bool agrees = true;  // every comparison agrees
};

// Compares the candidate's salsa and collision rates with the reference's in
// every scenario of the reference (the candidate must hold the same scenarios
// with the same episode counts; std::invalid_argument otherwise).
FidelityVerdict compare_fidelity(const std::vector<ScenarioOutcomes>& reference,
                                 const std::vector<ScenarioOutcomes>& candidate, double alpha = 0.05);

}  // namespace salsa
