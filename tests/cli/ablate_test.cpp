// End-to-end tests of `salsa ablate` on a test-sized config: the variants, the
// deltas against the baseline, and bad configs.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "cli_run.hpp"
#include "salsa/eval/csv.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

const std::string kTinyConfig = std::string(SALSA_SOURCE_DIR) + "/benchmarks/configs/ablate_tiny.json";

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

test::CommandResult ablate(const fs::path& config, const fs::path& dir, const std::string& extra = "") {
  return test::run_salsa(
      "ablate --config " + quoted(config) + " --threads 1 --out " + quoted(dir / "out") + " " + extra, dir);
}

}  // namespace

TEST_CASE("ablate: baseline first, each listed term off, a rescaled variant, deltas against the baseline") {
  const fs::path dir = test::scratch_dir("ablate_tiny");
  const auto r = ablate(kTinyConfig, dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("| variant | reward scale |") != std::string::npos);
  const CsvTable t = CsvTable::read(dir / "out" / "ablation.csv");
  REQUIRE(t.row_count() == 4);
  CHECK(t.column("variant") ==
        std::vector<std::string>{"baseline", "no-perceived_risk", "no-progress", "risk-x2"});
  CHECK(t.column("reward_scale") ==
        std::vector<std::string>{"", "perceived_risk=0", "progress=0", "perceived_risk=2"});
  for (const char* c : {"success_rate", "delta_success_rate", "max_norm_risk", "delta_max_norm_risk",
                        "cei_effort", "delta_cei_effort", "eval_return", "final_train_return"})
    CHECK(t.has_column(c));
  CHECK(t.column("delta_success_rate")[0] == "0");
  const auto risk = t.numeric_column("max_norm_risk"), delta = t.numeric_column("delta_max_norm_risk");
  for (std::size_t i = 0; i < 4; ++i)
    if (risk[i] && risk[0]) CHECK(*delta[i] == doctest::Approx(*risk[i] - *risk[0]));
  CHECK(CsvTable::read(dir / "out" / "runs.csv").row_count() == 4);
  // The variant's training really ran with the scaled reward.
  const std::string config =
      test::read_file(dir / "out" / "variants" / "no-progress" / "seed-1" / "train" / "config.json");
  CHECK(config.find("\"progress_per_m\": 0.0") != std::string::npos);
  const std::string summary = test::read_file(dir / "out" / "summary.md");
  CHECK(summary.find("change = variant median minus baseline median") != std::string::npos);
  CHECK(ablate(kTinyConfig, dir).err.find("done earlier: reusing") != std::string::npos);
}

TEST_CASE("ablate: --dry-run with terms \"all\" lists one variant per MODEL 6 term") {
  const fs::path dir = test::scratch_dir("ablate_all");
  std::ofstream(dir / "all.json") << R"({"base": {"episodes": 20}, "terms": "all", "factor": 0.5})";
  const auto r = ablate(dir / "all.json", dir, "--dry-run");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("11 variants (baseline included)") != std::string::npos);
  CHECK(r.out.find("perceived_risk-x0.5: salsa train --episodes 20 --reward-scale perceived_risk=0.5") !=
        std::string::npos);
}

TEST_CASE("ablate: bad configs name the file and the key") {
  const fs::path dir = test::scratch_dir("ablate_bad");
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"{\"terms\": [\"risk\"]}", "terms: 'risk' is not a reward term; valid: progress"},
      {"{\"terms\": []}", "terms: expected \"all\" or a non-empty list"},
      {"{\"seeds\": 2}", "no variant; add \"terms\""},
      {"{\"base\": {\"reward-scale\": \"speed=0\"}, \"terms\": \"all\"}", "base.reward-scale: not allowed"},
      {"{\"grid\": {\"lr\": [1]}}", "key 'grid' is unknown"},
      {"{\"variants\": [{\"name\": \"x\", \"scale\": {}}]}", "variants[0]: key 'scale' is unknown"},
      {"{\"variants\": [{\"name\": \"x\"}]}", "variants[0].reward-scale: required"},
      {"{\"terms\": [\"speed\"], \"variants\": [{\"name\": \"no-speed\", \"reward-scale\": {\"speed\": 0}}]}",
       "variant name 'no-speed' is used twice"},
      {"{\"terms\": \"all\", \"factor\": \"half\"}", "factor: expected a number"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const fs::path config = dir / ("bad" + std::to_string(i++) + ".json");
    std::ofstream(config) << c.text;
    const auto r = ablate(config, dir);
    INFO(c.text);
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("salsa ablate: error: " + config.string()) != std::string::npos);
    CHECK(r.err.find(c.message) != std::string::npos);
  }
  CHECK_FALSE(fs::exists(dir / "out"));
}
