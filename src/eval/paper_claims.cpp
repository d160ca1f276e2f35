#include "salsa/eval/paper_claims.hpp"

#include <cstdio>
#include <stdexcept>

namespace salsa {

namespace {

// printf-style formatting of one number (NaN shows as "nan").
std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string yes_no(bool b) { return b ? "yes" : "**no**"; }

// The index of the sample labelled `label`; throws std::invalid_argument when none is.
std::size_t role_index(const EvaluationComparison& c, const std::string& label, const char* role) {
  for (std::size_t i = 0; i < c.samples.size(); ++i)
    if (c.samples[i].label == label) return i;
  throw std::invalid_argument(std::string("check_paper_claims: no evaluation labelled '") + label +
                              "' (the " + role + " robot) in the comparison");
}

// The comparison of `column`; throws std::invalid_argument naming it when missing.
const MetricComparison& metric_of(const EvaluationComparison& c, const std::string& column) {
  try {
    return c.metric(column);
  } catch (const std::out_of_range&) {
    throw std::invalid_argument("check_paper_claims: the comparison has no metric '" + column + "'");
  }
}

// The three robots' positions in the comparison.
struct Roles {
  std::size_t sf = 0, basic = 0, averse = 0;
};

// The claims on end states and the risk threshold.
void add_outcome_claims(const EvaluationComparison& c, const Roles& r, std::vector<PaperClaim>& out) {
  int finished = 0, episodes = 0, collisions = 0, out_of_bounds = 0;
  for (const auto& s : c.samples) {
    finished += s.finished;
    episodes += s.episodes;
    collisions += s.collision;
    out_of_bounds += s.out_of_bounds;
  }
  out.push_back({"episodes finished",
                 "600/600",
                 std::to_string(finished) + "/" + std::to_string(episodes),
                 {double(finished), double(episodes)},
                 finished == episodes,
                 ""});
  out.push_back({"collisions, out of bounds",
                 "0, 0",
                 std::to_string(collisions) + ", " + std::to_string(out_of_bounds),
                 {double(collisions), double(out_of_bounds)},
                 collisions == 0 && out_of_bounds == 0,
                 ""});
  const MetricComparison& risk = metric_of(c, "max_norm_risk_0");
  const double m_sf = risk.median[r.sf], m_basic = risk.median[r.basic], m_averse = risk.median[r.averse];
  out.push_back({"normalised max risk: social forces > basic > risk-averse (medians)",
                 "yes",
                 fmt("%.3f", m_sf) + " > " + fmt("%.3f", m_basic) + " > " + fmt("%.3f", m_averse),
                 {m_sf, m_basic, m_averse},
                 m_sf > m_basic && m_basic > m_averse,
                 ""});
  const EvaluationSample& sf = c.samples[r.sf];
  out.push_back({"social forces: almost all at the threshold (1.0)",
                 "yes",
                 std::to_string(sf.threshold_reached) + "/" + std::to_string(sf.episodes),
                 {double(sf.threshold_reached), double(sf.episodes)},
                 sf.threshold_reached >= 0.9 * sf.episodes,
                 ""});
  const EvaluationSample& averse = c.samples[r.averse];
  out.push_back({"risk-averse: almost none at the threshold",
                 "yes",
                 std::to_string(averse.threshold_reached) + "/" + std::to_string(averse.episodes),
                 {double(averse.threshold_reached), double(averse.episodes)},
                 averse.threshold_reached <= 0.1 * averse.episodes,
                 ""});
}

// The claims on the statistics of the risk (Kruskal-Wallis, Dunn pairs).
void add_test_claims(const EvaluationComparison& c, std::vector<PaperClaim>& out) {
  const MetricComparison& risk = metric_of(c, "max_norm_risk_0");
  const KruskalWallisResult& kw = risk.kruskal_wallis;
  out.push_back(
      {"Kruskal-Wallis on the risk",
       "H(2) = 427.55, p < .001",
       kw.defined ? "H(2) = " + fmt("%.2f", kw.h) + ", p = " + format_p_value(kw.p_value) : "undefined",
       {kw.h, kw.p_value},
       kw.defined && kw.p_value < 1e-3,
       " (H differs by " + fmt("%.1f", kw.h - kPaperRiskKruskalWallisH) + ")"});
  bool all_pairs = risk.dunn.defined;
  std::string pair_ps;
  std::vector<double> ps;
  for (const auto& p : risk.dunn.pairs) {
    all_pairs = all_pairs && p.p_adjusted < 1e-3;
    pair_ps += (pair_ps.empty() ? "" : "; ") + c.samples[p.i].label + " vs " + c.samples[p.j].label + " " +
               format_p_value(p.p_adjusted);
    ps.push_back(p.p_adjusted);
  }
  out.push_back({"every Dunn pair on the risk p < .001", "yes", pair_ps, ps, all_pairs, ""});
}

// The claims on the CEI pedestrian's effort (steering, sidestepping).
void add_effort_claims(const EvaluationComparison& c, const Roles& r, std::vector<PaperClaim>& out) {
  const MetricComparison& steer = metric_of(c, "steer_input_0");
  const MetricComparison& side = metric_of(c, "sidestep_input_0");
  for (const MetricComparison* m : {&steer, &side}) {
    const double sf = m->median[r.sf], basic = m->median[r.basic], averse = m->median[r.averse];
    out.push_back(
        {std::string("CEI ") + (m == &steer ? "steering" : "sidestepping") +
             " effort highest against social forces",
         "yes",
         "medians " + fmt("%.3g", sf) + ", " + fmt("%.3g", basic) + ", " + fmt("%.3g", averse) + " s",
         {sf, basic, averse},
         sf >= basic && sf >= averse && sf > 0.0,
         ""});
  }
  const double steer_q75 = steer.q75[r.averse], side_q75 = side.q75[r.averse];
  out.push_back(
      {"CEI effort near zero against risk-averse",
       "yes",
       "steering q75 " + fmt("%.3g", steer_q75) + " s, sidestepping q75 " + fmt("%.3g", side_q75) + " s",
       {steer_q75, side_q75},
       steer_q75 < 0.01 && side_q75 < 0.01,
       ""});
}

}  // namespace

std::vector<PaperClaim> check_paper_claims(const EvaluationComparison& c, const PaperRobots& robots) {
  const Roles r{role_index(c, robots.social_forces, "social-forces"), role_index(c, robots.basic, "basic"),
                role_index(c, robots.risk_averse, "risk-averse")};
  std::vector<PaperClaim> claims;
  add_outcome_claims(c, r, claims);
  add_test_claims(c, claims);
  add_effort_claims(c, r, claims);
  return claims;
}

std::string paper_claims_markdown(const std::vector<PaperClaim>& claims) {
  std::string md = "## Beside the paper\n\n| claim | paper | here | agrees |\n|---|---|---|---|\n";
  for (const PaperClaim& k : claims)
    md += "| " + k.claim + " | " + k.paper + " | " + k.here + " | " + yes_no(k.agrees) + k.note + " |\n";
  md +=
      "\nMedians are in the order social forces, basic, risk-averse. \"Near zero\" is read as an upper "
      "quartile "
      "below 0.01 s, \"almost all\" as at least 90 % of the episodes.\n\n";
  return md;
}

}  // namespace salsa
