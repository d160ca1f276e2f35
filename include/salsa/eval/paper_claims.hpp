// The paper's claims about its evaluation (MODEL 7 "The paper's result to
// reproduce"), each checked against the comparison of the three robots: what
// the paper reports, what this run measured, and whether the two agree. The
// robots are found by their role (their label in the comparison), never by
// their position. `salsa reproduce` writes the claims into report.md.
#pragma once

#include <string>
#include <vector>

#include "salsa/eval/evaluation_comparison.hpp"

namespace salsa {

// The paper's Kruskal-Wallis H on the normalised max risk (MODEL 7).
constexpr double kPaperRiskKruskalWallisH = 427.55;

// The labels of the three robots in an EvaluationComparison, by role.
struct PaperRobots {
  std::string social_forces = "social-forces";  // the social-forces baseline (MODEL 5.2)
  std::string basic = "basic";                  // REINFORCE with the basic reward (MODEL 6)
  std::string risk_averse = "risk-averse";      // REINFORCE with the risk-averse reward (MODEL 6)
};

// One claim of the paper, checked.
struct PaperClaim {
  std::string claim;           // what the paper says, e.g. "episodes finished"
  std::string paper;           // the paper's number, or "yes" for a qualitative claim
  std::string here;            // this run's numbers, as the report shows them
  std::vector<double> values;  // [unit of the claim] the numbers `here` shows, in its order
  bool agrees = false;         // this run's numbers support the claim
  std::string note;            // shown after the verdict, e.g. " (H differs by 3.1)"; "" for none
};

// The claims of MODEL 7, in the report's order: episodes finished; no collision
// or out of bounds; risk medians social forces > basic > risk-averse; social
// forces almost always at the threshold (>= 90 %); risk-averse almost never
// (<= 10 %); Kruskal-Wallis on the risk p < .001; every Dunn pair on the risk
// p < .001; CEI steering and sidestepping effort highest against social forces;
// CEI effort near zero (upper quartiles < 0.01 s) against risk-averse. Throws
// std::invalid_argument naming a robot label that `comparison` lacks, or a
// metric column it lacks.
std::vector<PaperClaim> check_paper_claims(const EvaluationComparison& comparison,
                                           const PaperRobots& robots = {});

// The "Beside the paper" section of report.md: the claims as a table, then how
// "near zero" and "almost all" are read.
std::string paper_claims_markdown(const std::vector<PaperClaim>& claims);

}  // namespace salsa
