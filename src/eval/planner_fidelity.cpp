#include "salsa/eval/planner_fidelity.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace salsa {
namespace {

// A count column of episodes.csv: whole numbers >= 0 in every row.
std::vector<long> count_column(const CsvTable& t, std::string_view column) {
  const std::vector<std::optional<double>> values = t.numeric_column(column);
  std::vector<long> out(values.size());
  for (std::size_t row = 0; row < values.size(); ++row) {
    const std::optional<double>& v = values[row];
    if (!v || *v < 0.0 || *v != std::floor(*v))
      throw std::runtime_error(t.source() + ":" + std::to_string(t.line_of_row(row)) + ": column " +
                               std::string(column) + " must be a whole number >= 0");
    out[row] = static_cast<long>(*v);
  }
  return out;
}

}  // namespace

void ScenarioOutcomes::add_episode(std::string_view end_state, std::array<long, 2> side_switches,
                                   std::array<long, 2> replan_counts, std::array<long, 2> failures) {
  if (end_state == "finished") ++finished;
  else if (end_state == "collision") ++collisions;
  else if (end_state == "out_of_bounds") ++out_of_bounds;
  else if (end_state == "timeout") ++timeouts;
  else throw std::invalid_argument("unknown end_state '" + std::string(end_state) + "'");
  ++episodes;
  salsas += (side_switches[0] >= 2 && side_switches[1] >= 2) ? 1 : 0;
  for (const long s : side_switches) ++switches[static_cast<std::size_t>(std::min(s, 3L))];
  replans += replan_counts[0] + replan_counts[1];
  solves += replan_counts[0] + replan_counts[1] + 2;  // + each pedestrian's first plan
  solver_failures += failures[0] + failures[1];
}

std::vector<ScenarioOutcomes> scenario_outcomes(const CsvTable& episodes) {
  for (const char* c : {"scenario", "end_state", "switches_0", "switches_1", "replans_0", "replans_1",
                        "solver_failures_0", "solver_failures_1"})
    if (!episodes.has_column(c))
      throw std::runtime_error(episodes.source() + ": no column " + c +
                               " (is this the episodes.csv of `salsa simulate`?)");
  std::vector<ScenarioOutcomes> out;
  const auto& scenario = episodes.column("scenario");
  const auto& end = episodes.column("end_state");
  const std::vector<long> s0 = count_column(episodes, "switches_0"),
                          s1 = count_column(episodes, "switches_1");
  const std::vector<long> r0 = count_column(episodes, "replans_0"), r1 = count_column(episodes, "replans_1");
  const std::vector<long> f0 = count_column(episodes, "solver_failures_0");
  const std::vector<long> f1 = count_column(episodes, "solver_failures_1");
  for (std::size_t row = 0; row < episodes.row_count(); ++row) {
    auto it =
        std::find_if(out.begin(), out.end(), [&](const auto& o) { return o.scenario == scenario[row]; });
    if (it == out.end()) {
      out.push_back(ScenarioOutcomes{});
      out.back().scenario = scenario[row];
      it = out.end() - 1;
    }
    try {
      it->add_episode(end[row], {s0[row], s1[row]}, {r0[row], r1[row]}, {f0[row], f1[row]});
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(episodes.source() + ":" + std::to_string(episodes.line_of_row(row)) + ": " +
                               e.what());
    }
  }
  return out;
}

FidelityVerdict compare_fidelity(const std::vector<ScenarioOutcomes>& reference,
                                 const std::vector<ScenarioOutcomes>& candidate, double alpha) {
  if (!(alpha > 0.0 && alpha < 1.0))
    throw std::invalid_argument("compare_fidelity: alpha must be in (0, 1), got " + std::to_string(alpha));
  if (reference.empty()) throw std::invalid_argument("compare_fidelity: the reference holds no scenario");
  FidelityVerdict v;
  v.alpha = alpha;
  v.comparisons_count = 2 * static_cast<int>(reference.size());
  for (const ScenarioOutcomes& r : reference) {
    const auto c = std::find_if(candidate.begin(), candidate.end(),
                                [&](const auto& o) { return o.scenario == r.scenario; });
    if (c == candidate.end())
      throw std::invalid_argument("compare_fidelity: the candidate has no scenario " + r.scenario);
    if (c->episodes != r.episodes)
      throw std::invalid_argument("compare_fidelity: scenario " + r.scenario + " has " +
                                  std::to_string(r.episodes) + " reference episodes but " +
                                  std::to_string(c->episodes) + " candidate episodes");
    for (const bool salsa : {true, false}) {
      RateComparison rc;
      rc.scenario = r.scenario;
      rc.rate = salsa ? "salsa" : "collision";
      rc.reference_k = salsa ? r.salsas : r.collisions;
      rc.candidate_k = salsa ? c->salsas : c->collisions;
      rc.reference_n = r.episodes;
      rc.candidate_n = c->episodes;
      rc.z = two_proportion_z_test(rc.candidate_k, rc.candidate_n, rc.reference_k, rc.reference_n);
      rc.fisher = fisher_exact_test(rc.candidate_k, rc.candidate_n, rc.reference_k, rc.reference_n);
      rc.p_bonferroni = std::min(1.0, rc.z.p_value * v.comparisons_count);
      rc.agrees = rc.p_bonferroni >= alpha;
      v.agrees = v.agrees && rc.agrees;
      v.comparisons.push_back(rc);
    }
  }
  return v;
}

}  // namespace salsa
