// The paper's claims checked on small hand-made comparisons: every claim holds
// on one where the paper's picture is true, fails on one where it is not, and
// the robots are found by role, not by position.
#include "salsa/eval/paper_claims.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <stdexcept>

#include "test_util.hpp"

using namespace salsa;

namespace {

constexpr int kEpisodes = 30;  // per robot: enough for Dunn p < .001 between separated groups

// Values a + step * k, k = 0 .. kEpisodes - 1.
std::vector<double> ramp(double a, double step) {
  std::vector<double> v(kEpisodes);
  for (int k = 0; k < kEpisodes; ++k) v[k] = a + step * k;
  return v;
}

// One robot's evaluation: the risk, steering and sidestepping values given, the other metrics constant.
EvaluationSample sample(const std::string& label, int threshold_reached, std::vector<double> risk,
                        std::vector<double> steer, std::vector<double> side) {
  EvaluationSample s;
  s.label = label;
  s.episodes = s.finished = kEpisodes;
  s.threshold_reached = threshold_reached;
  for (const ComparedMetric& m : compared_metrics()) {
    if (m.column == "max_norm_risk_0") s.values.push_back(risk);
    else if (m.column == "steer_input_0") s.values.push_back(steer);
    else if (m.column == "sidestep_input_0") s.values.push_back(side);
    else s.values.push_back(ramp(1.0, 0.0));
  }
  return s;
}

// The paper's picture: social forces riskiest and costliest for the pedestrian, risk-averse harmless.
std::vector<EvaluationSample> paper_picture() {
  return {sample("social-forces", kEpisodes, ramp(1.0, 0.01), ramp(0.5, 0.01), ramp(0.4, 0.01)),
          sample("basic", 10, ramp(0.6, 0.001), ramp(0.1, 0.001), ramp(0.1, 0.001)),
          sample("risk-averse", 0, ramp(0.2, 0.001), ramp(0.0, 0.0), ramp(0.0, 0.0001))};
}

// The claim whose text starts with `start`.
const PaperClaim& claim(const std::vector<PaperClaim>& claims, const std::string& start) {
  for (const PaperClaim& k : claims)
    if (k.claim.rfind(start, 0) == 0) return k;
  throw std::out_of_range("no claim " + start);
}

}  // namespace

TEST_CASE("every claim holds where the paper's picture is true, with its numbers") {
  const std::vector<PaperClaim> claims = check_paper_claims(compare_evaluations(paper_picture()));
  REQUIRE(claims.size() == 10);
  for (const PaperClaim& k : claims) CHECK_MESSAGE(k.agrees, k.claim << ": " << k.here);
  CHECK(claim(claims, "episodes finished").here == "90/90");
  CHECK(claim(claims, "collisions").here == "0, 0");
  const PaperClaim& order = claim(claims, "normalised max risk");
  CHECK(order.here == "1.145 > 0.615 > 0.215");
  REQUIRE(order.values.size() == 3);
  CHECK(order.values[0] == doctest::Approx(1.145));
  CHECK(order.values[1] == doctest::Approx(0.6145));
  CHECK(order.values[2] == doctest::Approx(0.2145));
  CHECK(claim(claims, "social forces: almost all").here == "30/30");
  CHECK(claim(claims, "risk-averse: almost none").here == "0/30");
  const PaperClaim& kw = claim(claims, "Kruskal-Wallis");
  CHECK(kw.paper == "H(2) = 427.55, p < .001");
  CHECK(kw.here.rfind("H(2) = ", 0) == 0);
  CHECK(kw.values[1] < 1e-3);
  CHECK(claim(claims, "every Dunn pair").values.size() == 3);
  CHECK(claim(claims, "CEI effort near zero").here == "steering q75 0 s, sidestepping q75 0.00218 s");
}

TEST_CASE("each claim fails where the numbers contradict it") {
  // Basic as risky as social forces, risk-averse often at its threshold and
  // costly for the pedestrian, one collision, social forces rarely at the threshold.
  std::vector<EvaluationSample> s = {
      sample("social-forces", 20, ramp(1.0, 0.001), ramp(0.1, 0.001), ramp(0.1, 0.001)),
      sample("basic", 10, ramp(1.0, 0.001), ramp(0.5, 0.01), ramp(0.5, 0.01)),
      sample("risk-averse", 4, ramp(1.0, 0.001), ramp(0.2, 0.001), ramp(0.2, 0.001))};
  s[1].finished = kEpisodes - 1;
  s[1].collision = 1;
  const std::vector<PaperClaim> claims = check_paper_claims(compare_evaluations(s));
  REQUIRE(claims.size() == 10);
  for (const PaperClaim& k : claims) CHECK_MESSAGE(!k.agrees, k.claim << ": " << k.here);
  CHECK(claim(claims, "episodes finished").here == "89/90");
  CHECK(claim(claims, "collisions").here == "1, 0");
  CHECK(claim(claims, "social forces: almost all").here == "20/30");  // 20 < 0.9 * 30
  CHECK(claim(claims, "risk-averse: almost none").here == "4/30");    // 4 > 0.1 * 30
}

TEST_CASE("the thresholds of \"almost all\" and \"almost none\" are 90 % and 10 %") {
  std::vector<EvaluationSample> s = paper_picture();
  s[0].threshold_reached = 27;  // exactly 90 %
  s[2].threshold_reached = 3;   // exactly 10 %
  std::vector<PaperClaim> claims = check_paper_claims(compare_evaluations(s));
  CHECK(claim(claims, "social forces: almost all").agrees);
  CHECK(claim(claims, "risk-averse: almost none").agrees);
  s[0].threshold_reached = 26;
  s[2].threshold_reached = 4;
  claims = check_paper_claims(compare_evaluations(s));
  CHECK_FALSE(claim(claims, "social forces: almost all").agrees);
  CHECK_FALSE(claim(claims, "risk-averse: almost none").agrees);
}

TEST_CASE("robots are found by role: another order of the evaluations gives the same verdicts") {
  std::vector<EvaluationSample> s = paper_picture();
  const std::vector<PaperClaim> ordered = check_paper_claims(compare_evaluations(s));
  std::reverse(s.begin(), s.end());
  const std::vector<PaperClaim> reversed = check_paper_claims(compare_evaluations(s));
  REQUIRE(reversed.size() == ordered.size());
  for (std::size_t i = 0; i < ordered.size(); ++i) {
    CHECK(reversed[i].agrees == ordered[i].agrees);
    if (ordered[i].claim.rfind("every Dunn pair", 0) != 0)  // pairs are listed in comparison order
      CHECK(reversed[i].here == ordered[i].here);
  }
  PaperRobots renamed;
  renamed.basic = "reinforce-basic";
  s[1].label = "reinforce-basic";  // reversed: basic stays in the middle
  CHECK(check_paper_claims(compare_evaluations(s), renamed)[2].agrees);
}

TEST_CASE("a missing robot is an error naming its label and role") {
  std::vector<EvaluationSample> s = paper_picture();
  s[2].label = "averse";
  CHECK(test::error_of([&] { check_paper_claims(compare_evaluations(s)); }) ==
        "check_paper_claims: no evaluation labelled 'risk-averse' (the risk-averse robot) in the comparison");
}

TEST_CASE("the report section: header, one row per claim, the verdict and its note, the reading notes") {
  PaperClaim a{"episodes finished", "600/600", "5/6", {5, 6}, false, ""};
  PaperClaim b{
      "Kruskal-Wallis on the risk", "H(2) = 427.55, p < .001", "H(2) = 4.00, p = 0.135", {4, 0.135}, false,
      " (H differs by -423.6)"};
  PaperClaim c{"collisions, out of bounds", "0, 0", "0, 0", {0, 0}, true, ""};
  CHECK(paper_claims_markdown({a, b, c}) ==
        "## Beside the paper\n\n| claim | paper | here | agrees |\n|---|---|---|---|\n"
        "| episodes finished | 600/600 | 5/6 | **no** |\n"
        "| Kruskal-Wallis on the risk | H(2) = 427.55, p < .001 | H(2) = 4.00, p = 0.135 | **no** (H differs "
        "by -423.6) |\n"
        "| collisions, out of bounds | 0, 0 | 0, 0 | yes |\n"
        "\nMedians are in the order social forces, basic, risk-averse. \"Near zero\" is read as an upper "
        "quartile "
        "below 0.01 s, \"almost all\" as at least 90 % of the episodes.\n\n");
}
