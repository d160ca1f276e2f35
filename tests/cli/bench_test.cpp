// End-to-end test of salsa-bench on a test-sized comparison (two trainers,
// two seeds, a few episodes), and its bad input.
#include <doctest/doctest.h>

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "salsa/eval/csv.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

// Runs `salsa-bench ARGS` with stdout and stderr captured.
test::CommandResult run_bench(const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = std::string("'") + SALSA_BENCH_BINARY + "' " + args + " >'" + out.string() +
                          "' 2>'" + err.string() + "' </dev/null";
  const int status = std::system(cmd.c_str());
  test::CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = test::read_file(out);
  r.err = test::read_file(err);
  return r;
}

const std::string kTiny =
    "--budget-episodes 40 --seeds 2 --hidden 8 --eval-episodes 2 --threads 1 --no-plot "
    "--train-arg 'all=--curriculum-none 20 --curriculum-stationary 10' --train-arg 'search=--eval-episodes "
    "2' ";

}  // namespace

TEST_CASE("salsa-bench: trains and evaluates every trainer x seed, curves.csv, final.csv, summary.md") {
  const fs::path dir = test::scratch_dir("bench_tiny");
  const auto r =
      run_bench(kTiny +
                    "--trainers reinforce,openai-es@layers:head --train-arg 'openai-es=--population 4' "
                    "--out '" +
                    (dir / "out").string() + "'",
                dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("| reinforce | 2 |") != std::string::npos);
  CHECK(r.out.find("| openai-es@layers:head | 2 |") != std::string::npos);
  const CsvTable final_csv = CsvTable::read(dir / "out" / "final.csv");
  REQUIRE(final_csv.row_count() == 4);
  for (const char* c :
       {"trainer", "algorithm", "space", "seed", "success_rate", "max_norm_risk", "cei_effort",
        "train_wall_s", "episodes_per_s", "episodes_to_95", "eval_episodes", "train_episodes"})
    CHECK(final_csv.has_column(c));
  // seed-major order: every trainer's seed 1, then seed 2
  CHECK(final_csv.column("trainer") ==
        std::vector<std::string>{"reinforce", "openai-es@layers:head", "reinforce", "openai-es@layers:head"});
  CHECK(final_csv.column("space")[1] == "layers:head");
  CHECK(final_csv.column("seed")[3] == "2");
  CHECK(final_csv.column("eval_episodes")[0] == "2");
  const CsvTable curves = CsvTable::read(dir / "out" / "curves.csv");
  CHECK(curves.columns()[0] == "trainer");
  CHECK(curves.has_column("mean_return"));
  CHECK(curves.row_count() >= 4);
  const std::string summary = test::read_file(dir / "out" / "summary.md");
  CHECK(summary.find("salsa-bench --budget-episodes 40") != std::string::npos);
  CHECK(summary.find(
            "salsa train --trainer openai-es --reward risk-averse --episodes 40 --hidden 8 --space "
            "layers:head --curriculum-none 20 --curriculum-stationary 10 --eval-episodes 2 --population 4") !=
        std::string::npos);
  CHECK(fs::exists(dir / "out" / "runs" / "openai-es@layers_head" / "seed-2" / "eval" / "episodes.csv"));
  // "paper's result": the seeds with success >= 95 % and the CEI at its threshold in <= 10 %, from final.csv.
  const auto success = final_csv.numeric_column("success_rate");
  const auto threshold = final_csv.numeric_column("threshold_reached_rate");
  int reinforce_paper = 0;
  for (std::size_t row : {0u, 2u}) reinforce_paper += *success[row] >= 0.95 && *threshold[row] <= 0.10;
  const std::size_t line = r.out.find("| reinforce | 2 |");
  const std::string reinforce_line = r.out.substr(line, r.out.find('\n', line) - line);
  INFO(reinforce_line);
  CHECK(reinforce_line.find(" | " + std::to_string(reinforce_paper) + "/2 | ") != std::string::npos);
  CHECK(summary.find("| paper's result |") != std::string::npos);
  // The statistics over seeds: aggregate.csv, aggregate_curves.csv and the interval section.
  const CsvTable agg = CsvTable::read(dir / "out" / "aggregate.csv");
  CHECK(agg.columns() == std::vector<std::string>{"trainer", "other", "metric", "statistic", "threshold",
                                                  "estimate", "lower", "upper", "runs"});
  std::size_t iqm_rows = 0, poi_rows = 0, paper_rows = 0;
  for (std::size_t i = 0; i < agg.row_count(); ++i) {
    const std::string stat = agg.column("statistic")[i];
    iqm_rows += stat == "iqm";
    poi_rows += stat == "probability_of_improvement";
    if (stat == "fraction" && agg.column("trainer")[i] == "reinforce") {
      ++paper_rows;
      CHECK(*agg.numeric_column("estimate")[i] == doctest::Approx(reinforce_paper / 2.0));
    }
  }
  CHECK(iqm_rows == 4);  // 2 trainers x (success, risk)
  CHECK(poi_rows == 4);  // 2 ordered pairs x 2 metrics
  CHECK(paper_rows == 1);
  // P(A > B) and P(B > A) in success add up to 1.
  const auto est = agg.numeric_column("estimate");
  double poi_sum = 0.0;
  for (std::size_t i = 0; i < agg.row_count(); ++i)
    if (agg.column("statistic")[i] == "probability_of_improvement" &&
        agg.column("metric")[i] == "success_rate")
      poi_sum += *est[i];
  CHECK(poi_sum == doctest::Approx(1.0));
  const CsvTable bands = CsvTable::read(dir / "out" / "aggregate_curves.csv");
  CHECK(bands.row_count() == 2 * 2 * 2 * 50);  // trainers x axes x metrics x grid points
  CHECK(summary.find("## Interval estimates over seeds") != std::string::npos);
  // Without --eval-every: no time to result (the outputs of earlier comparisons).
  CHECK_FALSE(fs::exists(dir / "out" / "time_to_result.csv"));
  CHECK(summary.find("Wall time to the paper's result") == std::string::npos);
  CHECK(summary.find("2000 resamples, seed 1") != std::string::npos);
  CHECK(summary.find("| reinforce | openai-es@layers:head |") != std::string::npos);
}

TEST_CASE(
    "salsa-bench --eval-every: every trainer evaluates periodically, time_to_result.csv, censored runs") {
  const fs::path dir = test::scratch_dir("bench_time");
  const auto r = run_bench(kTiny +
                               "--trainers reinforce,openai-es@layers:head --eval-every 1 --train-arg "
                               "'openai-es=--population 4' --train-arg 'all=--eval-size 2' --out '" +
                               (dir / "out").string() + "'",
                           dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const CsvTable runs = CsvTable::read(dir / "out" / "time_to_result_runs.csv");
  CHECK(runs.columns() == std::vector<std::string>{"trainer", "seed", "reached", "wall_s", "env_steps",
                                                   "episodes", "evaluations"});
  REQUIRE(runs.row_count() == 4);
  int reached[2] = {0, 0};
  for (std::size_t i = 0; i < runs.row_count(); ++i) {
    const std::string trainer = runs.column("trainer")[i];
    const fs::path curve = dir / "out" / "runs" /
                           (trainer == "reinforce" ? "reinforce" : "openai-es@layers_head") /
                           ("seed-" + runs.column("seed")[i]) / "train" / "curve.csv";
    const CsvTable c = CsvTable::read(curve);
    REQUIRE(c.has_column("eval_success_rate"));  // --eval-every reached every trainer
    // The first row whose periodic evaluation meets the paper's result (success >= 0.95, at most
    // 10 % at the threshold), read here by hand.
    std::string first_steps = "inf";
    const auto success = c.numeric_column("eval_success_rate");
    const auto threshold = c.numeric_column("eval_threshold_reached_rate");
    for (std::size_t k = 0; k < c.row_count(); ++k)
      if (success[k] && *success[k] >= 0.95 && threshold[k] && *threshold[k] <= 0.10) {
        first_steps = c.column("env_steps")[k];
        break;
      }
    CHECK(runs.column("env_steps")[i] == first_steps);
    CHECK(runs.column("reached")[i] == (first_steps == "inf" ? "0" : "1"));
    CHECK(runs.column("evaluations")[i] == std::to_string(c.row_count()));  // one per step at K = 1
    reached[trainer == "reinforce" ? 0 : 1] += first_steps != "inf";
  }
  // P(REINFORCE first) in env steps, by hand from the per-run file: over the 2 x 2 seed pairs, 1 when
  // its run got there with fewer steps, 1/2 on a tie (two censored runs tie, "inf" == "inf").
  std::vector<double> steps[2];
  for (std::size_t i = 0; i < runs.row_count(); ++i) {
    const std::string& v = runs.column("env_steps")[i];
    steps[runs.column("trainer")[i] == "reinforce" ? 0 : 1].push_back(
        v == "inf" ? std::numeric_limits<double>::infinity() : std::stod(v));
  }
  double first = 0.0;
  for (double a : steps[0])
    for (double b : steps[1]) first += a < b ? 1.0 : a == b ? 0.5 : 0.0;
  first /= 4.0;
  const CsvTable agg = CsvTable::read(dir / "out" / "time_to_result.csv");
  CHECK(agg.columns() == std::vector<std::string>{"trainer", "other", "metric", "statistic", "estimate",
                                                  "lower", "upper", "reached", "censored", "runs"});
  REQUIRE(agg.row_count() == 8);  // 2 trainers x (wall_s, env_steps), then 2 ordered pairs x the same
  for (std::size_t i = 0; i < agg.row_count(); ++i) {
    const int k = agg.column("trainer")[i] == "reinforce" ? 0 : 1;
    if (agg.column("statistic")[i] == "probability_first") {
      CHECK(agg.column("other")[i] == (k == 0 ? "openai-es@layers:head" : "reinforce"));
      CHECK(agg.column("runs")[i] == "4");
      if (agg.column("metric")[i] == "env_steps")
        CHECK(std::stod(agg.column("estimate")[i]) == doctest::Approx(k == 0 ? first : 1 - first));
      continue;
    }
    CHECK(agg.column("statistic")[i] == "censored_median");
    CHECK(agg.column("other")[i].empty());
    CHECK(agg.column("reached")[i] == std::to_string(reached[k]));
    CHECK(agg.column("censored")[i] == std::to_string(2 - reached[k]));
    if (reached[k] < 2 && agg.column("metric")[i] == "env_steps") CHECK(agg.column("estimate")[i] == "inf");
  }
  const std::string summary = test::read_file(dir / "out" / "summary.md");
  CHECK(summary.find("## Wall time to the paper's result") != std::string::npos);
  CHECK(summary.find("eval_success_rate >= 0.95 and eval_threshold_reached_rate <= 0.10") !=
        std::string::npos);
  CHECK(summary.find("--eval-every 1") != std::string::npos);
}

TEST_CASE("salsa-bench: bad input is refused before any run") {
  const fs::path dir = test::scratch_dir("bench_bad");
  const std::string out = "--out '" + (dir / "out").string() + "' ";
  auto r = run_bench(out + "--trainers reinforce,ppo", dir);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("'ppo' is not a trainer; valid: reinforce, cmaes, sep-cmaes, openai-es, ars, snes, "
                   "nlopt:GN_ESCH") != std::string::npos);
  r = run_bench(out + "--trainers reinforce --train-arg 'cmaes=--population 4'", dir);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("'cmaes' is none of --trainers") != std::string::npos);
  r = run_bench(out + "--trainers reinforce --train-arg 'all=--learning-rate 1'", dir);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("'learning-rate' is not a salsa train option") != std::string::npos);
  r = run_bench(out + "--trainers reinforce --bootstrap-resamples 5", dir);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("BootstrapOptions::resamples") != std::string::npos);
  r = run_bench(out + "--trainers reinforce --eval-every -1", dir);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--eval-every -1: must be >= 0") != std::string::npos);
  r = run_bench(out + "--trainers reinforce --seeds 0", dir);
  CHECK(r.exit_code == 2);
  r = run_bench(out + "--trainers cmaes@", dir);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("name a space after '@'") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out"));
  r = run_bench("--help", dir);
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("--budget-episodes") != std::string::npos);
}
