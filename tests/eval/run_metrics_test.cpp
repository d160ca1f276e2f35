// RunMetrics from fixture curve.csv / episodes.csv tables, the spread across
// seeds, and the ranking used by salsa-bench, sweep and ablate.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "salsa/eval/run_metrics.hpp"

using namespace salsa;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

const char* const kCurve =
    "episodes,env_steps,wall_s,mean_return,success_rate,update\n"
    "20,2000,0.5,-40,0.1,1\n"
    "40,4100,1.0,10,0.95,2\n"
    "60,6300,1.5,12,1,3\n"
    "80,8000,2.0,11,0.9,4\n";

// Two finished episodes, one collision and one out of bounds.
const char* const kEpisodes =
    "episode,end_state,max_norm_risk_0,steer_input_0,sidestep_input_0,robot_finish_s,return\n"
    "0,finished,0.5,0.1,0.2,11,30\n"
    "1,finished,1.2,0.3,0.4,12,20\n"
    "2,collision,0.9,0.2,0.1,,-50\n"
    "3,out_of_bounds,,,,,-60\n";

}  // namespace

TEST_CASE("read_training_metrics: the last row and the first row at the success target") {
  RunMetrics m;
  read_training_metrics(CsvTable::parse(kCurve, "curve.csv"), 0.95, m);
  CHECK(m.train_episodes == 80);
  CHECK(m.env_steps == 8000);
  CHECK(m.train_wall_s == 2.0);
  CHECK(m.final_train_return == 11);
  CHECK(m.final_train_success == 0.9);
  CHECK(m.episodes_to_target == 40);  // 0.95 counts as reached
  read_training_metrics(CsvTable::parse(kCurve, "curve.csv"), 0.99, m);
  CHECK(m.episodes_to_target == 60);
  read_training_metrics(CsvTable::parse(kCurve, "curve.csv"), 1.01, m);
  CHECK(std::isnan(m.episodes_to_target));  // never reached
}

TEST_CASE("read_training_metrics: an empty wall_s is NaN, a missing column or no row names the file") {
  RunMetrics m;
  read_training_metrics(
      CsvTable::parse("episodes,env_steps,wall_s,mean_return,success_rate\n20,10,,1,0\n", "c"), 0.95, m);
  CHECK(std::isnan(m.train_wall_s));
  CHECK_THROWS_WITH(
      read_training_metrics(CsvTable::parse("episodes,env_steps\n1,2\n", "x/curve.csv"), 0.95, m),
      doctest::Contains("x/curve.csv: no column 'wall_s'"));
  CHECK_THROWS_WITH(
      read_training_metrics(
          CsvTable::parse("episodes,env_steps,wall_s,mean_return,success_rate\n", "y/curve.csv"), 0.95, m),
      doctest::Contains("y/curve.csv: has no rows"));
}

TEST_CASE(
    "read_evaluation_metrics: end-state rates, medians over the CEI episodes, effort = steer + sidestep") {
  RunMetrics m;
  read_evaluation_metrics(CsvTable::parse(kEpisodes, "episodes.csv"), m);
  CHECK(m.eval_episodes == 4);
  CHECK(m.success_rate == 0.5);
  CHECK(m.collision_rate == 0.25);
  CHECK(m.out_of_bounds_rate == 0.25);
  CHECK(m.timeout_rate == 0);
  CHECK(m.threshold_reached_rate == doctest::Approx(1.0 / 3));
  CHECK(m.max_norm_risk == doctest::Approx(0.9));  // median of 0.5, 1.2, 0.9
  CHECK(m.cei_effort == doctest::Approx(0.3));     // median of 0.3, 0.7, 0.3
  CHECK(m.steer_input == doctest::Approx(0.2));
  CHECK(m.sidestep_input == doctest::Approx(0.2));
  CHECK(m.robot_finish_s == doctest::Approx(11.5));
  CHECK(m.eval_return == doctest::Approx(-15));
  CHECK_THROWS_WITH(read_evaluation_metrics(CsvTable::parse("episode\n1\n", "e.csv"), m),
                    doctest::Contains("e.csv: no column 'end_state'"));
}

TEST_CASE("run_metric_infos names every metric once, find_run_metric lists the valid names") {
  CHECK(find_run_metric("success_rate").higher_is_better);
  CHECK_FALSE(find_run_metric("max_norm_risk").higher_is_better);
  CHECK_FALSE(find_run_metric("cei_effort").higher_is_better);
  CHECK(find_run_metric("episodes_to_95").field == &RunMetrics::episodes_to_target);
  CHECK_THROWS_WITH(find_run_metric("succes"), doctest::Contains("valid: train_episodes"));
}

TEST_CASE("spread_of: median and quartiles of the finite values") {
  const Spread s = spread_of({3, 1, kNaN, 2, 4});
  CHECK(s.count == 4);
  CHECK(s.median == 2.5);
  CHECK(s.q25 == 1.75);
  CHECK(s.q75 == 3.25);
  const Spread none = spread_of({kNaN});
  CHECK(none.count == 0);
  CHECK(std::isnan(none.median));
}

TEST_CASE("rank_rows: lexicographic in each key's direction, NaN last, ties keep the input order") {
  // keys: success (higher better), risk (lower better)
  const std::vector<std::vector<double>> rows = {{0.5, 0.1},  {1.0, 0.9}, {1.0, 0.2},
                                                 {kNaN, 0.0}, {0.5, 0.1}, {1.0, kNaN}};
  const std::vector<std::size_t> order = rank_rows(rows, {true, false});
  CHECK(order == std::vector<std::size_t>{2, 1, 5, 0, 4, 3});
  CHECK_THROWS_AS(rank_rows({{1.0}}, {true, false}), std::invalid_argument);
}

TEST_CASE("read_time_to_result: the first evaluated row meeting both halves, censored when none") {
  // Rows 2, 4, 5 and 6 are evaluated (the others leave the eval columns empty). The training
  // success_rate reaching 0.95 at row 1 does not count; row 4 has the success but 20 % at the
  // threshold; row 5 meets both (0.95, 0.10: both bounds are inclusive).
  const char* const curve =
      "episodes,env_steps,wall_s,mean_return,success_rate,eval_success_rate,eval_threshold_reached_rate\n"
      "20,2000,0.5,-40,0.96,,\n"
      "40,4100,1.0,10,0.5,0.9,0\n"
      "60,6300,1.5,12,1,,\n"
      "80,8000,2.0,11,0.9,1,0.2\n"
      "100,9900,2.5,11,0.9,0.95,0.1\n"
      "120,12000,3.0,11,0.9,1,0\n";
  const ResultCriterion paper;
  const TimeToResult t = read_time_to_result(CsvTable::parse(curve, "curve.csv"), paper);
  CHECK(t.reached);
  CHECK(t.wall_s == 2.5);
  CHECK(t.env_steps == 9900);
  CHECK(t.episodes == 100);
  CHECK(t.evaluations == 4);
  // Success alone (any threshold rate): row 4.
  const TimeToResult success_only = read_time_to_result(CsvTable::parse(curve, "curve.csv"), {0.95, 1.0});
  CHECK(success_only.episodes == 80);
  const TimeToResult never = read_time_to_result(CsvTable::parse(curve, "curve.csv"), {1.5, 0.1});
  CHECK_FALSE(never.reached);
  CHECK(std::isinf(never.wall_s));
  CHECK(std::isinf(never.env_steps));
  CHECK(never.evaluations == 4);
  // An evaluated row without a threshold rate (no CEI episode) does not meet it.
  const char* const no_rate =
      "episodes,env_steps,wall_s,mean_return,success_rate,eval_success_rate,eval_threshold_reached_rate\n"
      "20,2000,0.5,-40,0.96,1,\n";
  CHECK_FALSE(read_time_to_result(CsvTable::parse(no_rate, "curve.csv"), paper).reached);
  const char* const no_wall =
      "episodes,env_steps,wall_s,mean_return,success_rate,eval_success_rate,eval_threshold_reached_rate\n"
      "20,2000,,-40,0.96,1,0\n";
  const TimeToResult w = read_time_to_result(CsvTable::parse(no_wall, "curve.csv"), paper);
  CHECK(w.reached);
  CHECK(std::isnan(w.wall_s));
  CHECK(w.env_steps == 2000);
  CHECK_THROWS_WITH_AS(read_time_to_result(CsvTable::parse(kCurve, "run/curve.csv"), paper),
                       doctest::Contains("run/curve.csv: no column 'eval_success_rate'; train the run with "
                                         "--eval-every K"),
                       std::runtime_error);
  const char* const old_curve =
      "episodes,env_steps,wall_s,mean_return,success_rate,eval_success_rate\n"
      "20,2000,0.5,-40,0.96,1\n";
  CHECK_THROWS_WITH_AS(read_time_to_result(CsvTable::parse(old_curve, "old/curve.csv"), paper),
                       doctest::Contains("old/curve.csv: no column 'eval_threshold_reached_rate'"),
                       std::runtime_error);
}

TEST_CASE("ResultCriterion: success >= 0.95 and at most 10 % at the threshold, NaN fails") {
  const ResultCriterion c;
  CHECK(c.met(0.95, 0.10));
  CHECK(c.met(1.0, 0.0));
  CHECK_FALSE(c.met(0.949, 0.0));
  CHECK_FALSE(c.met(1.0, 0.105));
  CHECK_FALSE(c.met(1.0, std::nan("")));
}
