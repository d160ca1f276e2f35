// The config files of `salsa sweep` and `salsa ablate` (src/cli/experiment_config.cpp),
// tested in-process: reading with positions, key checks, train option values as
// command-line text, the shared settings and the table texts. The commands end to
// end are in sweep_test.cpp and ablate_test.cpp.
#include "experiment_config.hpp"

#include <doctest/doctest.h>

#include "test_util.hpp"

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

using namespace salsa;
using namespace salsa::cli;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Writes `text` to a fresh file under the build tree and returns its path.
fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(SALSA_TEST_TMP) / "experiment_config";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

}  // namespace

TEST_CASE("read_config_file: an object is returned as parsed") {
  const fs::path p = write_file("ok.json", "{\"seeds\": 3, \"base\": {\"episodes\": 40}}");
  const json config = read_config_file(p);
  CHECK(config["seeds"] == 3);
  CHECK(config["base"]["episodes"] == 40);
}

TEST_CASE("read_config_file: malformed JSON names the line and column of the error") {
  // The '}' that closes too early is byte 21: line 3, column 1.
  const fs::path p = write_file("trailing.json", "{\n  \"seeds\": [1, 2,\n}");
  const std::string e = test::message_of<UsageError>([&] { read_config_file(p); });
  CHECK(e.find(p.string() + ": malformed JSON at line 3, column 1: ") == 0);
  CHECK(e.find("syntax error") != std::string::npos);
  const fs::path q = write_file("second_line.json", "{\"a\": 1,\n \"b\" 2}");  // the '2' at line 2, column 6
  CHECK(test::message_of<UsageError>([&] { read_config_file(q); }).find("at line 2, column 6: ") !=
        std::string::npos);
}

TEST_CASE("read_config_file: a missing file and a non-object top level are refused") {
  const fs::path missing = fs::path(SALSA_TEST_TMP) / "experiment_config" / "none.json";
  CHECK(test::message_of<UsageError>([&] { read_config_file(missing); }) ==
        "--config " + missing.string() + ": cannot be read (does the file exist?)");
  const fs::path array = write_file("array.json", "[1, 2]");
  CHECK(test::message_of<UsageError>([&] { read_config_file(array); }) ==
        array.string() + ": the top level must be a JSON object {...}, not array");
  const fs::path number = write_file("number.json", "7");
  CHECK(test::message_of<UsageError>([&] { read_config_file(number); }).find("not number") !=
        std::string::npos);
}

TEST_CASE("check_keys: known keys pass, an unknown one is named with the valid list") {
  const json config = {{"base", json::object()}, {"grid", json::object()}};
  CHECK_NOTHROW(check_keys(config, {"description", "base", "grid"}, "f.json"));
  CHECK(test::message_of<UsageError>([&] {
          check_keys(config, {"description", "base"}, "f.json");
        }) == "f.json: key 'grid' is unknown; valid keys: description, base");
  CHECK_NOTHROW(check_keys(json::object(), {}, "f.json"));
}

TEST_CASE("option_text: strings, numbers, arrays and objects as command-line text") {
  CHECK(option_text("openai-es", "w") == "openai-es");
  CHECK(option_text(64, "w") == "64");
  CHECK(option_text(-3, "w") == "-3");
  CHECK(option_text(0.05, "w") == "0.05");   // the shortest text that reads back
  CHECK(option_text(1e-4, "w") == "1e-04");  // std::to_chars shortest form
  CHECK(option_text(0.1 + 0.2, "w") == "0.30000000000000004");
  CHECK(option_text(true, "w") == "");  // a flag
  CHECK(option_text(json::array({64, 64}), "w") == "64,64");
  CHECK(option_text(json::array({0.5, "x", 2}), "w") == "0.5,x,2");
  CHECK(option_text(json{{"collision", 0}, {"finish", 20.5}}, "w") == "collision=0,finish=20.5");
}

TEST_CASE("option_text: null, empty values and nesting are refused, naming where") {
  CHECK(test::message_of<UsageError>([] { option_text(json(), "f.json: base.lr"); }) ==
        "f.json: base.lr: null is not a value; give a number, a string or true, or remove the key");
  CHECK(test::message_of<UsageError>([] { option_text("", "w"); }) ==
        "w: is an empty string; give a value or remove it");
  CHECK(test::message_of<UsageError>([] { option_text(json::array(), "w"); }) ==
        "w: is empty; give a value or remove it");
  CHECK(test::message_of<UsageError>([] { option_text(json::object(), "w"); }) ==
        "w: is empty; give a value or remove it");
  CHECK(test::message_of<UsageError>([] {
          option_text(json::array({json::array({1})}), "w");
        }).find("w: [[1]] nests a array") == 0);
  CHECK(test::message_of<UsageError>([] { option_text(json::array({true}), "w"); }).find("nests a boolean") !=
        std::string::npos);
  CHECK(test::message_of<UsageError>([] {
          option_text(json{{"a", json()}}, "w");
        }).find("nests a null") != std::string::npos);
}

TEST_CASE("options_to_args: --key value pairs, true as a bare flag, false dropped") {
  const json options = {
      {"sigma", 0.05}, {"hidden", {64, 64}}, {"no-traces", true}, {"resume-ok", false}, {"trainer", "cmaes"}};
  // nlohmann objects iterate in key order.
  CHECK(options_to_args(options, "f.json: p") == std::vector<std::string>{"--hidden", "64,64", "--no-traces",
                                                                          "--sigma", "0.05", "--trainer",
                                                                          "cmaes"});
  CHECK(options_to_args(json::object(), "w").empty());
  CHECK(test::message_of<UsageError>([] {
          options_to_args(json{{"lr", json()}}, "f.json: p");
        }).find("f.json: p.lr: null") == 0);
}

TEST_CASE("read_settings: defaults, seeds as a count or a list, evaluation fields") {
  const ExperimentSettings d = read_settings(json::object(), "f.json");
  CHECK(d.file == "f.json");
  CHECK(d.seeds == std::vector<std::uint64_t>{1});
  CHECK(d.eval_episodes == 200);
  CHECK(d.eval_seed == 1);
  CHECK(d.base == json::object());
  CHECK_FALSE(d.known_options.empty());
  const ExperimentSettings s = read_settings(
      {{"seeds", 3}, {"eval_episodes", 50}, {"eval_seed", 9}, {"base", {{"episodes", 40}}}}, "f.json");
  CHECK(s.seeds == std::vector<std::uint64_t>{1, 2, 3});
  CHECK(s.eval_episodes == 50);
  CHECK(s.eval_seed == 9);
  CHECK(s.base["episodes"] == 40);
  CHECK(read_settings({{"seeds", {7, 5}}}, "f.json").seeds ==
        std::vector<std::uint64_t>{7, 5});  // order kept
}

TEST_CASE("read_settings: bad seeds and evaluation fields name the file and the field") {
  auto error = [](const json& config) {
    return test::message_of<UsageError>([&] { read_settings(config, "f.json"); });
  };
  CHECK(error({{"seeds", 0}}) == "f.json: seeds: 0 seeds; give a count >= 1 or a list such as [1, 2, 3]");
  CHECK(error({{"seeds", json::array()}}).find("f.json: seeds: is empty") == 0);
  CHECK(error({{"seeds", {1, 2, 1}}}) == "f.json: seeds: seed 1 is listed twice");
  CHECK(error({{"seeds", {1, -2}}}) == "f.json: seeds[1]: expected a whole number >= 0, got -2");
  CHECK(error({{"seeds", 1.5}}) == "f.json: seeds: expected a whole number >= 0, got 1.5");
  CHECK(error({{"seeds", "3"}}) == "f.json: seeds: expected a whole number >= 0, got \"3\"");
  CHECK(error({{"eval_episodes", 0}}) == "f.json: eval_episodes: must be between 1 and 1000000");
  CHECK(error({{"eval_episodes", 1000001}}) == "f.json: eval_episodes: must be between 1 and 1000000");
  CHECK(error({{"eval_seed", -1}}).find("f.json: eval_seed: expected a whole number") == 0);
  CHECK(error({{"base", {1, 2}}}).find("f.json: 'base' must be an object") == 0);
  CHECK(error({{"base", {{"seed", 3}}}}).find("f.json: base: 'seed' is set by the experiment itself") == 0);
  CHECK(error({{"base", {{"episodes", json()}}}}).find("f.json: base.episodes: null is not a value") == 0);
  CHECK(error({{"base", {{"not-an-option", 1}}}}).find("not-an-option") != std::string::npos);
}

TEST_CASE("spread_text and varied_text: the table cells") {
  CHECK(spread_text(Spread{}) == "-");
  CHECK(spread_text(spread_of({0.95})) == "0.95");
  CHECK(spread_text(spread_of({1.0, 0.9, 0.95})) == "0.95 [0.925, 0.975]");
  CHECK(spread_text(spread_of({0.123456, 0.2, 1234.5})) == "0.2 [0.162, 617]");  // 3 significant digits
  CHECK(varied_text(json::object()) == "(base)");
  CHECK(varied_text({{"sigma", 0.05}, {"trainer", "cmaes"}, {"hidden", {64, 64}}}) ==
        "hidden=[64,64], sigma=0.05, trainer=cmaes");
}
