// End-to-end tests of `salsa train` on tiny runs: files, resume, threads,
// SIGINT, the NaN stop, bad input.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "cli_run.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/nn/checkpoint.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

// A tiny run on the `none` stage: 2 updates of 20 episodes of a 13-[16,16]-2 network.
const std::string kTiny = "train --trainer reinforce --reward basic --hidden 16,16 --no-wall-time --seed 3 ";

std::string out_arg(const fs::path& dir) { return " --out '" + dir.string() + "'"; }

}  // namespace

TEST_CASE("train writes config.json, curve.csv, policy.bin and train_state.bin; evaluate runs the policy") {
  const fs::path dir = test::scratch_dir("train_basic");
  const auto r = test::run_salsa(kTiny + "--episodes 40 --threads 2" + out_arg(dir / "o"), dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("REINFORCE: budget_reached after 2 updates (40 episodes") != std::string::npos);
  CHECK(r.err.find("[train reinforce] 40/40") != std::string::npos);
  for (const char* f : {"config.json", "curve.csv", "policy.bin", "train_state.bin"})
    CHECK(fs::exists(dir / "o" / f));
  CHECK_FALSE(fs::exists(dir / "o" / "curve.csv.tmp"));
  const CsvTable t = CsvTable::read(dir / "o" / "curve.csv");
  REQUIRE(t.row_count() == 2);
  CHECK(t.columns()[0] == "episodes");
  for (const char* c : {"env_steps", "wall_s", "mean_return", "success_rate", "reward_progress",
                        "reward_perceived_risk", "mean_cei_risk", "mean_max_norm_risk", "grad_norm"})
    CHECK(t.has_column(c));
  CHECK(t.column("episodes")[1] == "40");
  CHECK(t.column("stage")[0] == "none");
  CHECK(t.column("wall_s")[0].empty());       // --no-wall-time
  CHECK(t.column("mean_cei_risk")[0].empty());  // no CEI episode on the none stage
  const std::string config = test::read_file(dir / "o" / "config.json");
  for (const char* key : {"\"lr\": 0.0003", "\"gamma\": 0.99", "\"batch_episodes\": 20", "\"hidden_sizes\"",
                          "\"none_episodes\": 1000", "\"risk_averse\": false", "\"init_seed\"", "\"threads_used\": 2"})
    CHECK(config.find(key) != std::string::npos);
  const PolicyCheckpoint<float> ckpt = load_policy<float>((dir / "o" / "policy.bin").string());
  CHECK(ckpt.options.hidden_sizes == std::vector<int>{16, 16});
  const auto e = test::run_salsa("evaluate --robot policy --policy '" + (dir / "o" / "policy.bin").string() +
                                     "' --episodes 2 --no-traces" + out_arg(dir / "e"),
                                 dir);
  INFO(e.err);
  CHECK(e.exit_code == 0);
}

TEST_CASE("--resume after 20 episodes gives the same files as 40 straight; 1 and 2 threads agree") {
  const fs::path dir = test::scratch_dir("train_resume");
  const auto straight = test::run_salsa(kTiny + "--episodes 40 --threads 1" + out_arg(dir / "straight"), dir);
  REQUIRE(straight.exit_code == 0);
  const auto first = test::run_salsa(kTiny + "--episodes 20 --threads 2" + out_arg(dir / "split"), dir);
  REQUIRE(first.exit_code == 0);
  const auto second = test::run_salsa(kTiny + "--episodes 40 --threads 2 --resume" + out_arg(dir / "split"), dir);
  INFO(second.err);
  REQUIRE(second.exit_code == 0);
  CHECK(second.err.find("resumed at 20") != std::string::npos);
  CHECK(test::read_file(dir / "split" / "policy.bin") == test::read_file(dir / "straight" / "policy.bin"));
  CHECK(test::read_file(dir / "split" / "curve.csv") == test::read_file(dir / "straight" / "curve.csv"));
  const PolicyCheckpoint<float> a = load_policy<float>((dir / "split" / "policy.bin").string());
  const PolicyCheckpoint<float> b = load_policy<float>((dir / "straight" / "policy.bin").string());
  CHECK(a.params == b.params);
  // Other options than the run's are refused, naming the option.
  const auto other = test::run_salsa(kTiny + "--episodes 60 --lr 0.01 --resume" + out_arg(dir / "split"), dir);
  CHECK(other.exit_code == 2);
  CHECK(other.err.find("--resume: option reinforce.adamw.lr is 0.0003 in the saved run but 0.01 now") !=
        std::string::npos);
}

TEST_CASE("SIGINT writes a checkpoint between updates; it equals a straight run to the same episode") {
  const fs::path dir = test::scratch_dir("train_sigint");
  const fs::path out = dir / "o";
  // Long enough to be interrupted: CEI episodes from the start. The script
  // waits for the checkpoint of update 2 (8 episodes), then sends SIGINT.
  const std::string run = "'" + std::string(SALSA_BINARY) + "' " + kTiny +
                          "--curriculum-none 0 --curriculum-stationary 0 --batch 4 --checkpoint-every 2 "
                          "--episodes 100000 --threads 2" + out_arg(out);
  const fs::path script = dir / "interrupt.sh";
  std::ofstream(script) << run << " >'" << (dir / "stdout.txt").string() << "' 2>'"
                        << (dir / "stderr.txt").string() << "' &\n"
                        << "pid=$!\nfor i in $(seq 600); do grep -q '^8,' '" << (out / "curve.csv").string()
                        << "' 2>/dev/null && break; sleep 0.1; done\nkill -INT $pid\nwait $pid\nexit $?\n";
  const int status = std::system(("bash '" + script.string() + "'").c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  const std::string err = test::read_file(dir / "stderr.txt");
  INFO(err);
  REQUIRE(code == 130);
  CHECK(err.find("interrupted; checkpoint written at update") != std::string::npos);
  const CsvTable t = CsvTable::read(out / "curve.csv");
  REQUIRE(t.row_count() >= 2);
  const std::string episodes = t.column("episodes").back();
  const auto straight = test::run_salsa(kTiny + "--curriculum-none 0 --curriculum-stationary 0 --batch 4 "
                                                "--checkpoint-every 2 --threads 1 --episodes " + episodes + out_arg(dir / "straight"),
                                        dir);
  REQUIRE(straight.exit_code == 0);
  CHECK(test::read_file(out / "policy.bin") == test::read_file(dir / "straight" / "policy.bin"));
  CHECK(test::read_file(out / "curve.csv") == test::read_file(dir / "straight" / "curve.csv"));
}

TEST_CASE("a NaN stops training with a message naming the update; policy.bin keeps the last good checkpoint") {
  const fs::path dir = test::scratch_dir("train_nan");
  const auto r = test::run_salsa(kTiny + "--episodes 200 --lr 1e37 --weight-decay 0 --checkpoint-every 1" +
                                     out_arg(dir / "o"),
                                 dir);
  INFO(r.err);
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("salsa train: failed: update 2: the return of episode 20 is") != std::string::npos);
  CHECK(r.err.find("keeps the last good checkpoint (update 1)") != std::string::npos);
  const PolicyCheckpoint<float> ckpt = load_policy<float>((dir / "o" / "policy.bin").string());
  CHECK(ckpt.params.allFinite());
  CHECK(CsvTable::read(dir / "o" / "curve.csv").row_count() == 1);
}

TEST_CASE("train refuses bad input with one line, exit 2 and no files") {
  const fs::path dir = test::scratch_dir("train_bad");
  const std::pair<std::string, std::string> cases[] = {
      {"--trainer ppo", "--trainer 'ppo': unknown; valid: reinforce"},
      {"--reward kind", "--reward 'kind': unknown; valid: basic, risk-averse"},
      {"--hidden 64,x", "--hidden '64,x': expected comma-separated positive widths"},
      {"--hidden 64,", "--hidden '64,': expected comma-separated positive widths"},
      {"--episodes 0", "ReinforceOptions::episodes = 0"},
      {"--batch 0", "ReinforceOptions::batch_episodes = 0"},
      {"--gamma 2", "ReinforceOptions::gamma = 2"},
      {"--lr -1", "AdamWOptions::lr = -1"},
      {"--variance-reduction pca", "unknown variance reduction 'pca'"},
      {"--checkpoint-every 0", "--checkpoint-every 0: must be >= 1"},
      {"--planner newton", "--planner 'newton': unknown"},
      {"--threads -1", "--threads -1: must be >= 0"},
      {"--episodes many", "many"},
      {"--resume", "is not a folder of an earlier run"},
  };
  for (const auto& [args, expected] : cases) {
    const auto r = test::run_salsa("train --hidden 16,16 " + args + out_arg(dir / "o"), dir);
    INFO(args << " -> " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(test::line_count(r.err) == 1);
    CHECK(r.err.find(expected) != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "o" / "config.json"));
    CHECK_FALSE(fs::exists(dir / "o" / "policy.bin"));
  }
  fs::create_directories(dir / "empty");
  const auto none = test::run_salsa("train --resume" + out_arg(dir / "empty"), dir);
  CHECK(none.exit_code == 2);
  CHECK(none.err.find("train_state.bin does not exist; start without --resume") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "empty" / "config.json"));
  const auto first = test::run_salsa(kTiny + "--episodes 10 --batch 10" + out_arg(dir / "run"), dir);
  REQUIRE(first.exit_code == 0);
  const auto again = test::run_salsa(kTiny + "--episodes 10 --batch 10" + out_arg(dir / "run"), dir);
  CHECK(again.exit_code == 2);
  CHECK(again.err.find("already holds a training run (train_state.bin); pass --resume") != std::string::npos);
}
