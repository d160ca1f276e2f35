// Comparing evaluations (MODEL 7 statistics): reading episodes.csv back, the
// per-robot medians and IQRs, and the Kruskal-Wallis and Dunn results wired to
// the right columns, labels, JSON fields and tables. The tests of the
// statistics themselves (other data sets, undefined cases) are in statistics_test.cpp.
#include "salsa/eval/evaluation_comparison.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "golden.hpp"
#include "test_util.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

constexpr double kRel = 1e-13;

// Writes dir/episodes.csv with the compared columns and one unrelated column.
fs::path write_episodes(const fs::path& dir, const std::vector<std::string>& rows) {
  fs::create_directories(dir);
  std::ofstream out(dir / "episodes.csv");
  out << "episode,end_state,max_norm_risk_0,steer_input_0,sidestep_input_0,robot_finish_s,min_distance,"
         "robot\n";
  for (const std::string& r : rows) out << r << "\n";
  return dir;
}

// Robots A, B, C with max_norm_risk_0 {1, 1, 0.9}, {1, 0.5, 0.6}, {0.2, 0.3, 0.5}
// (two tie groups across robots: three 1.0s and two 0.5s).
std::vector<EvaluationSample> three_robots(const fs::path& root) {
  const fs::path a =
      write_episodes(root / "a", {"0,finished,1.0,0.3,0.1,12.0,0.9,x", "1,finished,1.0,0.4,0.2,12.5,0.8,x",
                                  "2,collision,0.9,0.5,0.3,,0.1,x"});
  const fs::path b =
      write_episodes(root / "b", {"0,finished,1.0,0.1,0.0,11.0,1.2,x", "1,finished,0.5,0.2,0.0,11.5,1.1,x",
                                  "2,finished,0.6,0.1,0.1,11.2,1.3,x"});
  const fs::path c = write_episodes(
      root / "c",
      {"0,finished,0.2,0.0,0.0,10.5,1.5,x", "1,timeout,0.3,,,,1.4,x", "2,out_of_bounds,0.5,0.0,0.0,,1.6,x"});
  return {read_evaluation(a, "A"), read_evaluation(b / "episodes.csv", "B"), read_evaluation(c, "C")};
}

}  // namespace

TEST_CASE("compared_metrics: the five MODEL 7 metrics, then the three beside the paper's") {
  std::vector<std::string> columns, units;
  for (const ComparedMetric& m : compared_metrics()) {
    columns.push_back(m.column);
    units.push_back(m.unit);
  }
  CHECK(columns == std::vector<std::string>{"max_norm_risk_0", "steer_input_0", "sidestep_input_0",
                                            "robot_finish_s", "min_distance", "max_norm_risk_after_1s_0",
                                            "mean_norm_risk_until_pass_0", "max_norm_risk_recorded_0"});
  CHECK(units == std::vector<std::string>{"-", "s", "s", "s", "m", "-", "-", "-"});
  CHECK(is_beside_paper("max_norm_risk_recorded_0"));
  CHECK_FALSE(is_beside_paper("max_norm_risk_0"));
}

TEST_CASE("read_evaluation: end states, threshold count and applicable values in row order") {
  const std::vector<EvaluationSample> s = three_robots(test::fresh_dir("evaluation_comparison/read"));
  CHECK(s[0].label == "A");
  CHECK(s[0].source.ends_with("a/episodes.csv"));  // a folder is read as folder/episodes.csv
  CHECK(s[0].episodes == 3);
  CHECK(s[0].finished == 2);
  CHECK(s[0].collision == 1);
  CHECK(s[2].timeout == 1);
  CHECK(s[2].out_of_bounds == 1);
  CHECK(s[0].threshold_reached == 2);  // the two 1.0s; 0.9 is below
  CHECK(s[1].threshold_reached == 1);
  CHECK(s[2].threshold_reached == 0);
  REQUIRE(s[0].values.size() == 8);
  CHECK(s[0].values[5].empty());  // a file without the columns beside the paper's: no values
  CHECK(s[0].values[7].empty());
  CHECK(s[0].values[0] == std::vector<double>{1.0, 1.0, 0.9});
  CHECK(s[0].values[3] == std::vector<double>{12.0, 12.5});  // empty = not applicable
  CHECK(s[2].values[1] == std::vector<double>{0.0, 0.0});
  CHECK(s[2].values[4] == std::vector<double>{1.5, 1.4, 1.6});
}

TEST_CASE("read_evaluation: the metrics beside the paper's are read from their columns when present") {
  const fs::path dir = test::fresh_dir("evaluation_comparison/beside");
  std::ofstream(dir / "episodes.csv")
      << "episode,end_state,max_norm_risk_0,steer_input_0,sidestep_input_0,robot_finish_s,min_distance,"
         "max_norm_risk_after_1s_0,mean_norm_risk_until_pass_0,max_norm_risk_recorded_0\n"
         "0,finished,1.0,0.3,0.1,12.0,0.9,0.7,0.4,0.98\n"
         "1,finished,0.8,0.3,0.1,12.0,0.9,,0.5,0.8\n";
  const EvaluationSample s = read_evaluation(dir, "A");
  REQUIRE(s.values.size() == 8);
  CHECK(s.values[5] == std::vector<double>{0.7});  // empty: an episode shorter than 1 s
  CHECK(s.values[6] == std::vector<double>{0.4, 0.5});
  CHECK(s.values[7] == std::vector<double>{0.98, 0.8});
  const EvaluationComparison c = compare_evaluations({s});
  CHECK(c.metric("mean_norm_risk_until_pass_0").median[0] == doctest::Approx(0.45));
}

TEST_CASE("read_evaluation: errors name the file, and the line and column of a bad value") {
  const fs::path dir = test::fresh_dir("evaluation_comparison/errors");
  CHECK(test::message_of<std::runtime_error>([&] {
          read_evaluation(dir / "nothing", "x");
        }).find((dir / "nothing").string() + ": no such folder or file") == 0);
  write_episodes(dir / "header_only", {});
  CHECK(test::message_of<std::runtime_error>([&] {
          read_evaluation(dir / "header_only", "x");
        }).find("no episodes (only a header)") != std::string::npos);
  write_episodes(dir / "bad_end", {"0,finished,1,0,0,1,1,x", "1,crashed,1,0,0,1,1,x"});
  CHECK(test::message_of<std::runtime_error>([&] { read_evaluation(dir / "bad_end", "x"); }) ==
        (dir / "bad_end" / "episodes.csv").string() +
            " line 3, column 'end_state': 'crashed' is not an end state; valid: finished, collision, "
            "out_of_bounds, timeout");
  write_episodes(dir / "bad_value", {"0,finished,high,0,0,1,1,x"});
  const std::string bad_value =
      test::message_of<std::runtime_error>([&] { read_evaluation(dir / "bad_value", "x"); });
  CHECK(bad_value.find("line 2") != std::string::npos);
  CHECK(bad_value.find("max_norm_risk_0") != std::string::npos);
  CHECK(bad_value.find("high") != std::string::npos);
  fs::create_directories(dir / "no_column");
  std::ofstream(dir / "no_column" / "episodes.csv") << "end_state,max_norm_risk_0\nfinished,1\n";
  CHECK(test::message_of<std::runtime_error>([&] {
          read_evaluation(dir / "no_column", "x");
        }).find("steer_input_0") != std::string::npos);
}

TEST_CASE("compare_evaluations: per-robot medians and IQR of each column, NaN for no value") {
  const EvaluationComparison c =
      compare_evaluations(three_robots(test::fresh_dir("evaluation_comparison/medians")));
  REQUIRE(c.metrics.size() == 8);
  const MetricComparison& risk = c.metric("max_norm_risk_0");
  CHECK(risk.count == std::vector<int>{3, 3, 3});
  CHECK(risk.median == std::vector<double>{1.0, 0.6, 0.3});
  CHECK(risk.q25[0] == doctest::Approx(0.95).epsilon(kRel));  // sorted 0.9, 1, 1: h = 0.5
  CHECK(risk.q75[1] == doctest::Approx(0.8).epsilon(kRel));   // sorted 0.5, 0.6, 1: h = 1.5
  const MetricComparison& finish = c.metric("robot_finish_s");
  CHECK(finish.count == std::vector<int>{2, 3, 1});
  CHECK(finish.median[0] == 12.25);
  CHECK(finish.median[2] == 10.5);
  CHECK(finish.q25[2] == 10.5);
  CHECK_THROWS_AS(c.metric("return"), std::out_of_range);
}

TEST_CASE("compare_evaluations: Kruskal-Wallis H with ties and Dunn with Bonferroni, by hand") {
  const EvaluationComparison c =
      compare_evaluations(three_robots(test::fresh_dir("evaluation_comparison/kw")));
  // Pooled ranks of max_norm_risk_0: 0.2 -> 1, 0.3 -> 2, 0.5 -> 3.5 (x2), 0.6 -> 5,
  // 0.9 -> 6, 1.0 -> 8 (x3). Rank sums A 22, B 16.5, C 6.5; N = 9.
  // H0 = 12/(9 * 10) (22^2 + 16.5^2 + 6.5^2)/3 - 30 = 5.48889; ties (2^3 - 2) + (3^3 - 3)
  // = 30, C = 1 - 30/720; H = H0 / C = 5.727536; p = exp(-H/2) (df 2).
  const KruskalWallisResult& kw = c.metric("max_norm_risk_0").kruskal_wallis;
  REQUIRE(kw.defined);
  CHECK(kw.mean_ranks[0] == doctest::Approx(22.0 / 3).epsilon(kRel));
  CHECK(kw.tie_sum == 30.0);
  CHECK_GOLDEN(kw.h_uncorrected, 5.488888888888888888888889, kRel, 0.0, "H uncorrected");
  CHECK_GOLDEN(kw.h, 5.727536231884057971014493, kRel, 0.0, "H");
  CHECK_GOLDEN(kw.p_value, 0.05705337099765157285498454, 1e-12, 0.0, "p");
  CHECK(kw.df == 2);
  // Dunn: sigma^2 = 9 * 10/12 - 30/(12 * 8) = 7.1875; A vs C: (22 - 6.5)/3 / sqrt(7.1875 * 2/3).
  const DunnResult& dunn = c.metric("max_norm_risk_0").dunn;
  REQUIRE(dunn.pairs.size() == 3);
  const DunnPair& ac = dunn.pairs[1];
  CHECK(ac.i == 0);
  CHECK(ac.j == 2);
  CHECK_GOLDEN(ac.z, 2.360299661643331081466423, kRel, 0.0, "z A-C");
  CHECK_GOLDEN(ac.p_value, 0.01826017818674760175652229, 1e-12, 0.0, "p A-C");
  CHECK_GOLDEN(ac.p_adjusted, 0.05478053456024280526956687, 1e-12, 0.0, "p_bonf A-C");
  CHECK_GOLDEN(ac.median_difference, 0.7, kRel, 0.0, "median A - C");
  CHECK_GOLDEN(dunn.pairs[2].z, 1.522773975253761988042853, kRel, 0.0, "z B-C");
  CHECK(dunn.pairs[0].p_adjusted == 1.0);  // 3 * 0.4023 capped at 1
  // Each metric is tested on its own column: steering gives another H.
  CHECK(c.metric("steer_input_0").kruskal_wallis.h != kw.h);
  CHECK(c.metric("steer_input_0").kruskal_wallis.total == 8);  // one steering value is n/a
}

TEST_CASE("compare_evaluations: refuses no sample, a repeated label and unread samples") {
  CHECK_THROWS_WITH_AS(compare_evaluations({}), "compare_evaluations: no evaluation given",
                       std::invalid_argument);
  std::vector<EvaluationSample> s = three_robots(test::fresh_dir("evaluation_comparison/refuse"));
  s[2].label = "A";
  CHECK_THROWS_WITH_AS(compare_evaluations(s), doctest::Contains("the label 'A' is given twice"),
                       std::invalid_argument);
  EvaluationSample hand_made;
  hand_made.label = "hand";
  CHECK_THROWS_WITH_AS(compare_evaluations({hand_made}),
                       doctest::Contains("'hand' was not read by read_evaluation"), std::invalid_argument);
}

TEST_CASE("format_p_value: underflow, small and ordinary p-values") {
  CHECK(format_p_value(0.0) == "< 1e-300");
  CHECK(format_p_value(0.000607824094682786) == "0.000608");
  CHECK(format_p_value(1.234e-50) == "1.23e-50");
  CHECK(format_p_value(0.05478053456024280) == "0.0548");
  CHECK(format_p_value(0.001) == "0.0010");
  CHECK(format_p_value(1.0) == "1.0000");
}

TEST_CASE("EvaluationComparison::to_json: labels, numbers, Bonferroni pairs and nulls") {
  const EvaluationComparison c =
      compare_evaluations(three_robots(test::fresh_dir("evaluation_comparison/json")));
  const nlohmann::json j = c.to_json();
  REQUIRE(j.at("robots").size() == 3);
  CHECK(j["robots"][2]["label"] == "C");
  CHECK(j["robots"][2]["timeout"] == 1);
  CHECK(j["robots"][0]["threshold_reached"] == 2);
  const nlohmann::json& risk = j.at("metrics").at(0);
  CHECK(risk["column"] == "max_norm_risk_0");
  CHECK(risk["robots"][1]["median"] == 0.6);
  CHECK(risk["kruskal_wallis"]["H"].get<double>() == c.metric("max_norm_risk_0").kruskal_wallis.h);
  CHECK(risk["kruskal_wallis"]["N"] == 9);
  CHECK(risk["dunn"]["correction"] == "bonferroni");
  CHECK(risk["dunn"]["pairs"][1]["a"] == "A");
  CHECK(risk["dunn"]["pairs"][1]["b"] == "C");
  CHECK_GOLDEN(risk["dunn"]["pairs"][1]["p_bonferroni"].get<double>(), 0.05478053456024280526956687, 1e-12,
               0.0, "p_bonferroni in JSON");
  // One robot alone: a single group gives no test, written as nulls (JSON has no NaN).
  std::vector<EvaluationSample> one = {c.samples[0]};
  const nlohmann::json single = compare_evaluations(one).to_json();
  const nlohmann::json& kw = single["metrics"][0]["kruskal_wallis"];
  CHECK(kw["defined"] == false);
  CHECK(kw["H"].is_null());
  CHECK(kw["p"].is_null());
  CHECK(kw["message"].get<std::string>() != "ok");
  CHECK(single["metrics"][0]["dunn"]["pairs"].empty());
}

TEST_CASE("EvaluationComparison: a robot without any value of a metric has null median") {
  const fs::path root = test::fresh_dir("evaluation_comparison/no_values");
  std::vector<EvaluationSample> s = three_robots(root);
  s.push_back(read_evaluation(write_episodes(root / "d", {"0,collision,0.4,0.1,0.1,,0.1,x"}), "D"));
  const EvaluationComparison c = compare_evaluations(s);
  const MetricComparison& finish = c.metric("robot_finish_s");
  CHECK(finish.count[3] == 0);
  CHECK(std::isnan(finish.median[3]));
  CHECK(c.to_json()["metrics"][3]["robots"][3]["median"].is_null());
  CHECK_FALSE(finish.kruskal_wallis.defined);  // an empty group: undefined, not NaN
}

TEST_CASE("EvaluationComparison::markdown: end states, medians, the H line and the Dunn table") {
  const std::string md =
      compare_evaluations(three_robots(test::fresh_dir("evaluation_comparison/markdown"))).markdown();
  CHECK(md.find("| A | 3 | 2 | 1 | 0 | 0 | 2 |\n") != std::string::npos);
  CHECK(md.find("### normalised max risk (`max_norm_risk_0`)") != std::string::npos);
  CHECK(md.find("### robot time to finish [s] (`robot_finish_s`)") != std::string::npos);
  CHECK(md.find("| B | 3 | 0.6 | 0.55 | 0.8 |\n") != std::string::npos);
  CHECK(md.find("Kruskal-Wallis H(2) = 5.73, p = 0.0571, epsilon^2 = 0.716, N = 9.") != std::string::npos);
  CHECK(md.find("| A vs C | 2.36 | 0.0548 | 0.7 |\n") != std::string::npos);
  CHECK(md.find("| A vs B | 0.84 | 1.0000 | 0.4 |\n") != std::string::npos);
}
