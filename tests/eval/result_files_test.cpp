// The result files: episodes.csv's column layout and rows, traces.csv, the JSON of the
// parameters (config.json) and the atomic writes (path.tmp, then rename).
#include "salsa/eval/result_files.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "salsa/rl/reward_terms.hpp"
#include "test_util.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

using salsa::test::read_text;

// A fresh, empty folder for one test under the build's test_tmp.
fs::path fresh_dir(const std::string& name) { return salsa::test::fresh_dir("eval_result_files/" + name); }

// A robot episode with distinct reward terms (k + 1 halves) and one CEI agent.
EpisodeRecord robot_record() {
  EpisodeRecord r;
  r.episode = 4;
  r.seed = 18446744073709551615ull;
  r.robot = "policy";
  r.scenario = "robot";
  r.end_state = EndState::finished;
  r.duration_s = 7.5;
  CeiMetrics m;
  m.threshold = 0.625;
  m.replans = 3;
  m.switches = 1;
  m.max_norm_risk_after_1s = 0.75;
  m.norm_risk_sum_until_pass = 1.5;
  m.steps_until_pass = 4;
  m.max_norm_risk_recorded = 0.875;
  r.cei[0] = m;
  r.min_distance_m = 1.25;
  r.robot_finish_s = 7.5;
  r.wall_s = 0.5;
  RewardTotals t;
  for (std::size_t k = 0; k < reward_terms().size(); ++k) t.*reward_terms()[k].total = 0.5 * (k + 1);
  r.rewards = t;
  return r;
}

// The JSON config.json held under env.reward before the term table, written out by hand.
nlohmann::json hand_written_reward_json(const RewardWeights& w) {
  return {{"progress_per_m", w.progress_per_m},
          {"speed_deviation", w.speed_deviation},
          {"heading_deviation", w.heading_deviation},
          {"input_magnitude", w.input_magnitude},
          {"input_change", w.input_change},
          {"collision", w.collision},
          {"out_of_bounds", w.out_of_bounds},
          {"finish", w.finish},
          {"timeout", w.timeout},
          {"perceived_risk", w.perceived_risk},
          {"risk_averse", w.risk_averse},
          {"target_speed_mps", w.target_speed_mps}};
}

}  // namespace

TEST_CASE("result files: episodes.csv has DESIGN's columns, then return and one reward_ column per term") {
  const std::vector<std::string> expected = {"episode",
                                             "seed",
                                             "robot",
                                             "scenario",
                                             "end_state",
                                             "failed_agent",
                                             "duration_s",
                                             "threshold_0",
                                             "max_norm_risk_0",
                                             "steer_input_0",
                                             "sidestep_input_0",
                                             "replans_0",
                                             "solver_failures_0",
                                             "threshold_1",
                                             "max_norm_risk_1",
                                             "steer_input_1",
                                             "sidestep_input_1",
                                             "replans_1",
                                             "solver_failures_1",
                                             "switches_0",
                                             "switches_1",
                                             "min_distance",
                                             "lateral_distance_at_pass",
                                             "lateral_difference_at_pass",
                                             "robot_finish_s",
                                             "wall_s",
                                             "return",
                                             "reward_progress",
                                             "reward_speed",
                                             "reward_heading",
                                             "reward_input",
                                             "reward_input_change",
                                             "reward_collision",
                                             "reward_out_of_bounds",
                                             "reward_finish",
                                             "reward_timeout",
                                             "reward_perceived_risk",
                                             "max_norm_risk_after_1s_0",
                                             "mean_norm_risk_until_pass_0",
                                             "max_norm_risk_recorded_0",
                                             "max_norm_risk_after_1s_1",
                                             "mean_norm_risk_until_pass_1",
                                             "max_norm_risk_recorded_1"};
  CHECK(episode_columns() == expected);
  const std::vector<std::string> rewards = reward_columns();
  REQUIRE(rewards.size() == reward_terms().size());
  for (std::size_t k = 0; k < rewards.size(); ++k)
    CHECK(rewards[k] == "reward_" + std::string(reward_terms()[k].name));
  CHECK(std::equal(rewards.begin(), rewards.end(), episode_columns().end() - 6 - kRewardTermCount));
}

TEST_CASE("result files: an episode row carries the return and every term in its column") {
  const fs::path path = fresh_dir("rows") / "episodes.csv";
  EpisodeRecord ped;
  ped.episode = 5;
  ped.robot = "cei";
  ped.scenario = "symmetric";
  ped.end_state = EndState::out_of_bounds;
  ped.failed_agent = 1;
  write_episodes_csv(path, {robot_record(), ped});
  const CsvTable t = CsvTable::read(path);
  REQUIRE(t.row_count() == 2);
  CHECK(t.columns() == episode_columns());
  CHECK(t.column("seed")[0] == "18446744073709551615");
  CHECK(t.column("end_state") == std::vector<std::string>{"finished", "out_of_bounds"});
  CHECK(t.column("failed_agent") == std::vector<std::string>{"", "1"});
  CHECK(t.column("threshold_0")[0] == "0.625");
  CHECK(t.column("replans_0")[0] == "3");
  CHECK(t.column("switches_0")[0] == "1");
  CHECK(t.column("threshold_1")[0] == "");  // no CEI agent 1
  CHECK(t.column("switches_1")[0] == "");
  CHECK(t.column("min_distance") == std::vector<std::string>{"1.25", ""});
  CHECK(t.column("lateral_distance_at_pass")[0] == "");
  CHECK(t.column("wall_s")[0] == "0.5");
  CHECK(t.column("return") == std::vector<std::string>{"27.5", ""});  // 0.5 + 1 + ... + 5
  for (std::size_t k = 0; k < reward_terms().size(); ++k) {
    const auto column = t.numeric_column("reward_" + std::string(reward_terms()[k].name));
    CHECK(column[0] == 0.5 * (k + 1));
    CHECK_FALSE(column[1].has_value());  // not a robot episode
  }
  // The metrics beside the paper's: the last columns, empty where no CEI agent is.
  CHECK(t.column("max_norm_risk_after_1s_0") == std::vector<std::string>{"0.75", ""});
  CHECK(t.column("mean_norm_risk_until_pass_0")[0] == "0.375");  // 1.5 / 4
  CHECK(t.column("max_norm_risk_recorded_0")[0] == "0.875");
  CHECK(t.column("max_norm_risk_recorded_1")[0] == "");
  write_episodes_csv(path, {robot_record()}, {.wall_time = false});
  CHECK(CsvTable::read(path).column("wall_s")[0] == "");
}

TEST_CASE("result files: episodes.csv is written atomically, a bad row leaves the old file") {
  const fs::path dir = fresh_dir("atomic");
  const fs::path path = dir / "episodes.csv";
  write_text(path, "old\n");
  CHECK(read_text(path) == "old\n");
  CHECK_FALSE(fs::exists(dir / "episodes.csv.tmp"));
  EpisodeRecord bad = robot_record();
  bad.duration_s = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(write_episodes_csv(path, {robot_record(), bad}), std::invalid_argument);
  CHECK(read_text(path) == "old\n");
  CHECK_FALSE(fs::exists(dir / "episodes.csv.tmp"));
  write_episodes_csv(path, {robot_record()});
  CHECK(CsvTable::read(path).row_count() == 1);
  CHECK_FALSE(fs::exists(dir / "episodes.csv.tmp"));
  CHECK_THROWS_AS(write_episodes_csv(dir / "missing" / "e.csv", {}), std::runtime_error);
}

TEST_CASE("result files: traces.csv rows name their episode's scenario and robot, values rounded") {
  const fs::path dir = fresh_dir("traces");
  TraceRow row;
  row.episode = 4;
  row.step = 2;
  row.x = 0.1234567f;
  row.u2 = std::numeric_limits<float>::quiet_NaN();
  write_traces_csv(dir / "traces.csv", {robot_record()}, {{row, row}});
  const CsvTable t = CsvTable::read(dir / "traces.csv");
  REQUIRE(t.row_count() == 2);
  CHECK(t.column("scenario")[0] == "robot");
  CHECK(t.column("robot")[1] == "policy");
  CHECK(t.column("x")[0] == "0.12346");
  CHECK(t.column("u2")[0] == "");
  CHECK(t.column("replanned")[0] == "");  // -1: not a CEI agent
  CHECK(salsa::test::error_of([&] { write_traces_csv(dir / "t2.csv", {robot_record()}, {}); }) ==
        "write_traces_csv: 0 traces for 1 episodes");
  CHECK_FALSE(fs::exists(dir / "t2.csv"));
  CHECK_FALSE(fs::exists(dir / "t2.csv.tmp"));
}

TEST_CASE("result files: the streaming writers give the bytes of the whole-run writers, and commit") {
  const fs::path dir = fresh_dir("streaming");
  std::vector<EpisodeRecord> records = {robot_record(), robot_record(), robot_record()};
  records[1].episode = 5;
  records[1].cei[0].reset();
  records[1].rewards.reset();
  records[2].scenario = "other";
  records[2].wall_s = 0.75;
  std::vector<std::vector<TraceRow>> traces(3);
  for (int k = 0; k < 3; ++k)
    for (int step = 0; step <= k; ++step) {
      TraceRow row;
      row.episode = records[k].episode;
      row.step = step;
      row.y = 0.5f * static_cast<float>(step);
      row.replanned = step % 2;
      traces[k].push_back(row);
    }
  ResultFileOptions no_wall;
  no_wall.wall_time = false;
  for (const ResultFileOptions& options : {ResultFileOptions{}, no_wall}) {
    fs::remove(dir / "episodes.csv");  // the last round's
    fs::remove(dir / "traces.csv");
    write_episodes_csv(dir / "whole_episodes.csv", records, options);
    write_traces_csv(dir / "whole_traces.csv", records, traces);
    EpisodesCsvWriter episodes(dir / "episodes.csv", options);
    TracesCsvWriter trace_rows(dir / "traces.csv");
    for (int k = 0; k < 3; ++k) {  // one record at a time, as a run in chunks hands them over
      episodes.write(records[k]);
      trace_rows.write(records[k], traces[k]);
    }
    CHECK_FALSE(fs::exists(dir / "episodes.csv"));  // nothing in place before commit()
    CHECK(fs::exists(dir / "episodes.csv.tmp"));
    episodes.commit();
    trace_rows.commit();
    CHECK(read_text(dir / "episodes.csv") == read_text(dir / "whole_episodes.csv"));
    CHECK(read_text(dir / "traces.csv") == read_text(dir / "whole_traces.csv"));
    CHECK(CsvTable::read(dir / "traces.csv").row_count() == 6);
    CHECK(CsvTable::read(dir / "episodes.csv").column("wall_s")[2] == (options.wall_time ? "0.75" : ""));
  }
  {
    EpisodesCsvWriter abandoned(dir / "abandoned.csv");
    abandoned.write(records[0]);
  }  // no commit(): no file, no temporary
  CHECK_FALSE(fs::exists(dir / "abandoned.csv"));
  CHECK_FALSE(fs::exists(dir / "abandoned.csv.tmp"));
}

TEST_CASE("result files: the reward weights' JSON is the table's, byte for byte the hand-written one") {
  RewardWeights w;
  w.risk_averse = true;
  w.collision = -100.0;
  w.perceived_risk = -0.0;
  CHECK(to_json(w).dump(2) == hand_written_reward_json(w).dump(2));
  CHECK(to_json(RewardWeights{}).dump() == hand_written_reward_json(RewardWeights{}).dump());
  CHECK(to_json(w).size() == kRewardTermCount + 2);
  const RewardWeights back = reward_weights_from_json(nlohmann::json::parse(to_json(w).dump()));
  for (const RewardTerm& t : reward_terms()) CHECK(back.*t.weight == w.*t.weight);
  CHECK(back.risk_averse);
  CHECK(back.target_speed_mps == w.target_speed_mps);
  CHECK(to_json(back) == to_json(w));
}

TEST_CASE("result files: reading reward weights names a missing, unknown or mistyped key") {
  const auto message = [](const nlohmann::json& j) {
    return salsa::test::error_of([&] { reward_weights_from_json(j); });
  };
  nlohmann::json j = to_json(RewardWeights{});
  CHECK(message(j) == "");
  nlohmann::json missing = j;
  missing.erase("timeout");
  CHECK(message(missing) == "reward weights: 'timeout' must be a number and is missing");
  nlohmann::json text = j;
  text["finish"] = "20";
  CHECK(message(text) == "reward weights: 'finish' must be a number, got \"20\"");
  nlohmann::json extra = j;
  extra["progress"] = 1.0;
  CHECK(message(extra) ==
        "reward weights: unknown key 'progress'; valid: progress_per_m, speed_deviation, heading_deviation, "
        "input_magnitude, input_change, collision, out_of_bounds, finish, timeout, perceived_risk, "
        "risk_averse, "
        "target_speed_mps");
  nlohmann::json flag = j;
  flag["risk_averse"] = 1;
  CHECK(message(flag) == "reward weights: 'risk_averse' must be true or false");
  nlohmann::json speed = j;
  speed.erase("target_speed_mps");
  CHECK(message(speed) == "reward weights: 'target_speed_mps' must be a number and is missing");
  CHECK(message(nlohmann::json::array()) == "reward weights: expected a JSON object, got []");
}

TEST_CASE("result files: write_json and write_text replace the file atomically") {
  const fs::path dir = fresh_dir("json");
  write_json(dir / "config.json", {{"b", 1}, {"a", {{"x", 0.5}}}});
  CHECK(read_text(dir / "config.json") == "{\n  \"a\": {\n    \"x\": 0.5\n  },\n  \"b\": 1\n}\n");
  write_json(dir / "config.json", nlohmann::json::array());
  CHECK(read_text(dir / "config.json") == "[]\n");
  write_text(dir / "report.md", "# r\n");
  write_text(dir / "report.md", "second\n");
  CHECK(read_text(dir / "report.md") == "second\n");
  CHECK_FALSE(fs::exists(dir / "config.json.tmp"));
  CHECK_FALSE(fs::exists(dir / "report.md.tmp"));
  CHECK_THROWS_WITH_AS(write_json(dir / "missing" / "c.json", {}), doctest::Contains("cannot write"),
                       std::runtime_error);
  CHECK_THROWS_WITH_AS(write_text(dir / "missing" / "r.md", "x"), doctest::Contains("cannot write"),
                       std::runtime_error);
  CHECK_FALSE(fs::exists(dir / "missing"));
}

TEST_CASE("result files: the parameters' JSON holds every field") {
  const nlohmann::json world = to_json(SidewalkParams{});
  CHECK(world.size() == 5);
  CHECK(world["dt_s"] == SidewalkParams{}.dt_s);
  CeiParams p;
  p.planner.algorithm = PlannerAlgorithm::mma;
  const nlohmann::json cei = to_json(p);
  CHECK(cei["planner"]["algorithm"] == "mma");
  CHECK(cei["risk_threshold"] == p.risk_threshold);
  CHECK(cei["limits"].size() == 3);
}
