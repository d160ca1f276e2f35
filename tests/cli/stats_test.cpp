// End-to-end tests of `salsa stats` on hand-made episodes.csv files whose
// statistics are worked out by hand below.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace fs = std::filesystem;
using namespace salsa;

namespace {

const char* const kHeader =
    "episode,end_state,max_norm_risk_0,steer_input_0,sidestep_input_0,robot_finish_s,min_distance\n";

// An evaluation folder with one episode per risk value; every other metric is
// the same in every episode (so its Kruskal-Wallis test is undefined).
fs::path write_evaluation(const fs::path& dir, const std::vector<double>& risks,
                          const std::string& end_state = "finished") {
  fs::create_directories(dir);
  std::ofstream out(dir / "episodes.csv");
  out << kHeader;
  for (std::size_t i = 0; i < risks.size(); ++i)
    out << i << "," << end_state << "," << risks[i] << ",0.5,0.25," << (i == 0 ? "" : "8") << ",0.6\n";
  return dir;
}

void write_text(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

}  // namespace

TEST_CASE("stats: Kruskal-Wallis and Dunn of three evaluations match the values worked out by hand") {
  const fs::path dir = test::scratch_dir("stats_ok");
  // Ranks equal the values, mean ranks 2, 5, 8 of N = 9:
  // H = 12 / (N (N + 1)) sum n_i (R_i - 5)^2 = 12/90 * 3 * (9 + 0 + 9) = 7.2; df 2, p = exp(-7.2 / 2).
  // Dunn: se = sqrt(N (N + 1) / 12 * (1/3 + 1/3)) = sqrt(5); z(a, b) = -3 / sqrt(5), z(a, c) = -6 / sqrt(5).
  write_evaluation(dir / "a", {1, 2, 3});
  write_evaluation(dir / "b", {4, 5, 6});
  write_evaluation(dir / "c", {7, 8, 9}, "collision");
  const auto r =
      test::run_salsa("stats '" + (dir / "a").string() + "' '" + (dir / "b").string() + "' '" +
                          (dir / "c" / "episodes.csv").string() + "' --out '" + (dir / "out").string() + "'",
                      dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("max_norm_risk_0          Kruskal-Wallis H(2) = 7.20") != std::string::npos);
  std::ifstream in(dir / "out" / "stats.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  REQUIRE(j["robots"].size() == 3);
  CHECK(j["robots"][0]["label"] == "a");  // the folder name without --labels
  CHECK(j["robots"][2]["label"] == "c");
  CHECK(j["robots"][2]["collision"] == 3);
  CHECK(j["robots"][1]["finished"] == 3);
  const auto& risk = j["metrics"][0];
  CHECK(risk["column"] == "max_norm_risk_0");
  CHECK(risk["kruskal_wallis"]["H"].get<double>() == doctest::Approx(7.2).epsilon(1e-12));
  CHECK(risk["kruskal_wallis"]["df"] == 2);
  CHECK(risk["kruskal_wallis"]["p"].get<double>() == doctest::Approx(std::exp(-3.6)).epsilon(1e-10));
  CHECK(risk["kruskal_wallis"]["epsilon_squared"].get<double>() == doctest::Approx(7.2 / 8.0).epsilon(1e-12));
  CHECK(risk["robots"][1]["median"].get<double>() == 5.0);
  CHECK(risk["robots"][1]["q25"].get<double>() == 4.5);
  const auto& pairs = risk["dunn"]["pairs"];
  REQUIRE(pairs.size() == 3);
  CHECK(pairs[0]["a"] == "a");
  CHECK(pairs[0]["b"] == "b");
  CHECK(pairs[0]["z"].get<double>() == doctest::Approx(-3.0 / std::sqrt(5.0)).epsilon(1e-12));
  CHECK(pairs[0]["p"].get<double>() == doctest::Approx(std::erfc(3.0 / std::sqrt(10.0))).epsilon(1e-10));
  CHECK(pairs[0]["p_bonferroni"].get<double>() ==
        doctest::Approx(3.0 * std::erfc(3.0 / std::sqrt(10.0))).epsilon(1e-10));
  CHECK(pairs[1]["z"].get<double>() == doctest::Approx(-6.0 / std::sqrt(5.0)).epsilon(1e-12));
  CHECK(pairs[1]["median_difference"].get<double>() == -6.0);
  // Every steering input is 0.5: undefined, null rather than NaN, with the reason.
  const auto& steer = j["metrics"][1];
  CHECK(steer["column"] == "steer_input_0");
  CHECK(steer["kruskal_wallis"]["defined"] == false);
  CHECK(steer["kruskal_wallis"]["H"].is_null());
  CHECK(steer["kruskal_wallis"]["message"].get<std::string>().find("equal") != std::string::npos);
  // robot_finish_s is empty in the first row of each: 2 applicable values per robot.
  CHECK(j["metrics"][3]["robots"][0]["count"] == 2);
  // The three metrics beside the paper's follow; these hand-made files lack their columns: no values.
  REQUIRE(j["metrics"].size() == 8);
  CHECK(j["metrics"][5]["column"] == "max_norm_risk_after_1s_0");
  CHECK(j["metrics"][6]["column"] == "mean_norm_risk_until_pass_0");
  CHECK(j["metrics"][7]["column"] == "max_norm_risk_recorded_0");
  CHECK(j["metrics"][7]["robots"][0]["count"] == 0);
  CHECK(j["metrics"][7]["robots"][0]["median"].is_null());
  const std::string md = test::read_file(dir / "out" / "stats.md");
  CHECK(md.find("Kruskal-Wallis H(2) = 7.20") != std::string::npos);
  CHECK(md.find("| a vs b | -1.34 |") != std::string::npos);
  CHECK(md.find("Kruskal-Wallis undefined:") != std::string::npos);
}

TEST_CASE("stats: --labels names the robots and must match the folders") {
  const fs::path dir = test::scratch_dir("stats_labels");
  write_evaluation(dir / "x", {1, 2});
  write_evaluation(dir / "y", {3, 4});
  const std::string dirs = "'" + (dir / "x").string() + "' '" + (dir / "y").string() + "' ";
  const auto ok =
      test::run_salsa("stats " + dirs + "--labels sf,rl --out '" + (dir / "o").string() + "'", dir);
  REQUIRE(ok.exit_code == 0);
  CHECK(test::read_file(dir / "o" / "stats.md").find("| sf vs rl |") != std::string::npos);
  const auto bad =
      test::run_salsa("stats " + dirs + "--labels sf --out '" + (dir / "o2").string() + "'", dir);
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--labels has 1 names for 2 evaluations") != std::string::npos);
  const auto twice =
      test::run_salsa("stats " + dirs + "--labels sf,sf --out '" + (dir / "o3").string() + "'", dir);
  CHECK(twice.exit_code == 2);
  CHECK(twice.err.find("the label 'sf' is given twice") != std::string::npos);
  const auto none = test::run_salsa("stats --out '" + (dir / "o4").string() + "'", dir);
  CHECK(none.exit_code == 2);
  CHECK(none.err.find("no evaluation given") != std::string::npos);
}

TEST_CASE("stats: a missing or malformed episodes.csv names the file, the line and the column") {
  const fs::path dir = test::scratch_dir("stats_bad");
  write_evaluation(dir / "good", {1, 2, 3});
  write_text(
      dir / "no_column" / "episodes.csv",
      "episode,end_state,max_norm_risk_0,steer_input_0,robot_finish_s,min_distance\n0,finished,1,0,8,0.5\n");
  write_text(dir / "not_a_number" / "episodes.csv",
             std::string(kHeader) + "0,finished,0.5,0,0,8,0.5\n1,finished,0.5,0,abc,8,0.5\n");
  write_text(dir / "bad_state" / "episodes.csv",
             std::string(kHeader) + "0,finished,0.5,0,0,8,0.5\n1,crashed,0.5,0,0,8,0.5\n");
  write_text(dir / "header_only" / "episodes.csv", kHeader);
  fs::create_directories(dir / "empty_folder");
  const std::pair<std::string, std::vector<std::string>> cases[] = {
      {"missing", {(dir / "missing").string() + ": no such folder or file"}},
      {"empty_folder", {(dir / "empty_folder" / "episodes.csv").string(), "no such file"}},
      {"no_column", {"no_column/episodes.csv", "sidestep_input_0"}},
      {"not_a_number", {"not_a_number/episodes.csv", "line 3", "sidestep_input_0", "abc"}},
      {"bad_state", {"bad_state/episodes.csv line 3", "end_state", "'crashed' is not an end state"}},
      {"header_only", {"header_only/episodes.csv", "no episodes"}},
  };
  for (const auto& [name, expected] : cases) {
    const auto r = test::run_salsa("stats '" + (dir / "good").string() + "' '" + (dir / name).string() +
                                       "' --out '" + (dir / ("out_" + name)).string() + "'",
                                   dir);
    INFO(name << " -> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(test::line_count(r.err) == 1);
    for (const auto& e : expected) CHECK(r.err.find(e) != std::string::npos);
    CHECK_FALSE(fs::exists(dir / ("out_" + name) / "stats.json"));
  }
}
