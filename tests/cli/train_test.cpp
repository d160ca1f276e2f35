// End-to-end tests of `salsa train` on tiny runs: files, resume, threads,
// SIGINT, the NaN stop, bad input; the search trainers (every family, resume,
// budgets, reward scaling, refusals).
#include <doctest/doctest.h>

#include <algorithm>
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

TEST_CASE("train writes config.json, curve.csv, policy.bin and train_state.bin, evaluate runs the policy") {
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
  CHECK(t.column("wall_s")[0].empty());         // --no-wall-time
  CHECK(t.column("mean_cei_risk")[0].empty());  // no CEI episode on the none stage
  const std::string config = test::read_file(dir / "o" / "config.json");
  for (const char* key : {"\"lr\": 0.0001", "\"gamma\": 0.99", "\"batch_episodes\": 20", "\"hidden_sizes\"",
                          "\"none_episodes\": 1000", "\"risk_averse\": false", "\"init_seed\"",
                          "\"threads_used\": 2", "\"gradient_chunk\": 512"})
    CHECK(config.find(key) != std::string::npos);
  const PolicyCheckpoint<float> ckpt = load_policy<float>((dir / "o" / "policy.bin").string());
  CHECK(ckpt.options.hidden_sizes == std::vector<int>{16, 16});
  const auto e = test::run_salsa("evaluate --robot policy --policy '" + (dir / "o" / "policy.bin").string() +
                                     "' --episodes 2 --no-traces" + out_arg(dir / "e"),
                                 dir);
  INFO(e.err);
  CHECK(e.exit_code == 0);
}

TEST_CASE("--resume after 20 episodes gives the same files as 40 straight, 1 and 2 threads agree") {
  const fs::path dir = test::scratch_dir("train_resume");
  const auto straight = test::run_salsa(kTiny + "--episodes 40 --threads 1" + out_arg(dir / "straight"), dir);
  REQUIRE(straight.exit_code == 0);
  const auto first = test::run_salsa(kTiny + "--episodes 20 --threads 2" + out_arg(dir / "split"), dir);
  REQUIRE(first.exit_code == 0);
  const auto second =
      test::run_salsa(kTiny + "--episodes 40 --threads 2 --resume" + out_arg(dir / "split"), dir);
  INFO(second.err);
  REQUIRE(second.exit_code == 0);
  CHECK(second.err.find("resumed at 20") != std::string::npos);
  CHECK(test::read_file(dir / "split" / "policy.bin") == test::read_file(dir / "straight" / "policy.bin"));
  CHECK(test::read_file(dir / "split" / "curve.csv") == test::read_file(dir / "straight" / "curve.csv"));
  const PolicyCheckpoint<float> a = load_policy<float>((dir / "split" / "policy.bin").string());
  const PolicyCheckpoint<float> b = load_policy<float>((dir / "straight" / "policy.bin").string());
  CHECK(a.params == b.params);
  // Other options than the run's are refused, naming the option.
  const auto other =
      test::run_salsa(kTiny + "--episodes 60 --lr 0.01 --resume" + out_arg(dir / "split"), dir);
  CHECK(other.exit_code == 2);
  CHECK(other.err.find("--resume: option reinforce.adamw.lr is 0.0001 in the saved run but 0.01 now") !=
        std::string::npos);
  // So is another gradient chunk: it sets the order of the gradient's sums, so the bytes would change.
  const auto chunk =
      test::run_salsa(kTiny + "--episodes 60 --gradient-chunk 64 --resume" + out_arg(dir / "split"), dir);
  CHECK(chunk.exit_code == 2);
  CHECK(chunk.err.find("--resume: option reinforce.gradient_chunk is 512 in the saved run but 64 now") !=
        std::string::npos);
}

TEST_CASE("--eval-every and --lr-schedule linear: eval columns, policy_best.bin, a byte-exact --resume") {
  const fs::path dir = test::scratch_dir("train_eval");
  const std::string options = "--batch 10 --eval-every 1 --eval-size 2 --lr-schedule linear ";
  const std::string run = kTiny + "--episodes 40 " + options;
  const auto straight = test::run_salsa(run + "--threads 1" + out_arg(dir / "straight"), dir);
  INFO(straight.err);
  REQUIRE(straight.exit_code == 0);
  CHECK(straight.out.find("policy_best.bin") != std::string::npos);
  const CsvTable t = CsvTable::read(dir / "straight" / "curve.csv");
  REQUIRE(t.row_count() == 4);
  CHECK(t.columns().back() == "eval_threshold_reached_rate");
  CHECK_FALSE(t.column("eval_return")[0].empty());
  CHECK(t.column("episodes")[3] == "40");  // the evaluation episodes are not in the budget
  const std::string config = test::read_file(dir / "straight" / "config.json");
  for (const char* key :
       {"\"criterion\": \"highest eval_success_rate", "\"best_checkpoint\": \"policy_best.bin\"",
        "\"every_updates\": 1", "\"kind\": \"linear\""})
    CHECK(config.find(key) != std::string::npos);
  // Stopped after the first update by the env-step budget (outside the run block), then resumed.
  const auto first = test::run_salsa(run + "--threads 2 --budget-env-steps 1" + out_arg(dir / "split"), dir);
  REQUIRE(first.exit_code == 0);
  REQUIRE(CsvTable::read(dir / "split" / "curve.csv").row_count() == 1);
  const auto second = test::run_salsa(run + "--threads 2 --resume" + out_arg(dir / "split"), dir);
  INFO(second.err);
  REQUIRE(second.exit_code == 0);
  for (const char* f : {"policy.bin", "policy_best.bin", "curve.csv"})
    CHECK(test::read_file(dir / "split" / f) == test::read_file(dir / "straight" / f));
  // The schedule's horizon and the evaluation belong to the run: --resume refuses to change or drop them.
  const auto longer =
      test::run_salsa(kTiny + "--episodes 60 " + options + "--resume" + out_arg(dir / "split"), dir);
  CHECK(longer.exit_code == 2);
  CHECK(longer.err.find("option reinforce.lr_schedule.episodes is 40 in the saved run but 60 now") !=
        std::string::npos);
  const auto dropped = test::run_salsa(
      kTiny + "--episodes 40 --batch 10 --lr-schedule linear --eval-size 2 --resume" + out_arg(dir / "split"),
      dir);
  CHECK(dropped.exit_code == 2);
  CHECK(dropped.err.find("option reinforce.eval is") != std::string::npos);
  CHECK(dropped.err.find("in the saved run but absent (off) now") != std::string::npos);
  // evaluate --policy-choice best reads policy_best.bin beside the given policy (or in the given folder).
  for (const std::string& given : {(dir / "straight" / "policy.bin").string(), (dir / "straight").string()}) {
    const auto e = test::run_salsa("evaluate --robot policy --policy '" + given +
                                       "' --policy-choice best --episodes 1 --no-traces" + out_arg(dir / "e"),
                                   dir);
    INFO(e.err);
    REQUIRE(e.exit_code == 0);
    const std::string econfig = test::read_file(dir / "e" / "config.json");
    CHECK(econfig.find("policy_best.bin") != std::string::npos);
    CHECK(econfig.find("\"policy_choice\": \"best\"") != std::string::npos);
    fs::remove_all(dir / "e");
  }
}

TEST_CASE("evaluate --policy-choice: a missing best checkpoint and a bad choice are refused with the fix") {
  const fs::path dir = test::scratch_dir("train_policy_choice");
  REQUIRE(test::run_salsa(kTiny + "--episodes 10 --batch 10" + out_arg(dir / "run"), dir).exit_code == 0);
  CHECK_FALSE(fs::exists(dir / "run" / "policy_best.bin"));  // no --eval-every: no best checkpoint
  const std::string policy = " --robot policy --policy '" + (dir / "run" / "policy.bin").string() + "'";
  test::check_refused("evaluate" + policy + " --policy-choice best" + out_arg(dir / "e"),
                      "policy_best.bin does not exist; train with --eval-every K", dir);
  test::check_refused("evaluate" + policy + " --policy-choice worst" + out_arg(dir / "e"),
                      "--policy-choice 'worst': unknown; valid: final (policy.bin), best", dir);
  test::check_refused("evaluate --robot social-forces --policy-choice best" + out_arg(dir / "e"),
                      "--policy-choice applies to --robot policy only", dir);
  CHECK_FALSE(fs::exists(dir / "e"));
}

TEST_CASE("SIGINT writes a checkpoint between updates, it equals a straight run to the same episode") {
  const fs::path dir = test::scratch_dir("train_sigint");
  const fs::path out = dir / "o";
  // Long enough to be interrupted: CEI episodes from the start. The script
  // waits for the checkpoint of update 2 (8 episodes), then sends SIGINT.
  const std::string run = "'" + std::string(SALSA_BINARY) + "' " + kTiny +
                          "--curriculum-none 0 --curriculum-stationary 0 --batch 4 --checkpoint-every 2 "
                          "--episodes 100000 --threads 2" +
                          out_arg(out);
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
  const auto straight = test::run_salsa(kTiny +
                                            "--curriculum-none 0 --curriculum-stationary 0 --batch 4 "
                                            "--checkpoint-every 2 --threads 1 --episodes " +
                                            episodes + out_arg(dir / "straight"),
                                        dir);
  REQUIRE(straight.exit_code == 0);
  CHECK(test::read_file(out / "policy.bin") == test::read_file(dir / "straight" / "policy.bin"));
  CHECK(test::read_file(out / "curve.csv") == test::read_file(dir / "straight" / "curve.csv"));
}

TEST_CASE(
    "a NaN stops training with a message naming the update, policy.bin keeps the last good checkpoint") {
  const fs::path dir = test::scratch_dir("train_nan");
  const auto r = test::run_salsa(
      kTiny + "--episodes 200 --lr 1e37 --weight-decay 0 --checkpoint-every 1" + out_arg(dir / "o"), dir);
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
      {"--lr-schedule cosine", "--lr-schedule 'cosine': unknown; valid: constant, linear"},
      {"--eval-every -1", "ReinforceOptions::eval_every = -1"},
      {"--eval-size 0", "ReinforceOptions::eval_size = 0"},
      {"--gradient-chunk 0", "ReinforceOptions::gradient_chunk = 0"},
      {"--eval-every x", "--eval-every 'x': expected an integer"},
      {"--checkpoint-every 0", "--checkpoint-every 0: must be >= 1"},
      {"--planner newton", "--planner 'newton': unknown"},
      {"--threads -1", "--threads -1: must be >= 0"},
      {"--episodes many", "many"},
      {"--resume", "is not a folder of an earlier run"},
  };
  for (const auto& [args, expected] : cases) {
    // --hidden 16,16 unless the case sets --hidden itself (an option given twice is refused)
    const std::string hidden = args.find("--hidden") == std::string::npos ? "--hidden 16,16 " : "";
    test::check_refused("train " + hidden + args + out_arg(dir / "o"), expected, dir);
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

// ---- search trainers -----------------------------------------------------------

namespace {

// Tiny search runs: 13-[8]-2 on the `none` stage, K = 2 episodes per candidate.
const std::string kSearch = "train --reward basic --hidden 8 --no-wall-time --seed 3 --eval-episodes 2 ";

}  // namespace

TEST_CASE("every search family trains, writes the common curve.csv columns and a policy evaluate reads") {
  const fs::path dir = test::scratch_dir("train_search");
  const std::pair<std::string, std::string> runs[] = {
      {"sep-cmaes", "--population 4"},
      {"openai-es", "--population 4 --space layers:head --lr 0.02"},
      {"cmaes", "--space subspace:5 --ipop 1"},
      {"nlopt:LN_SBPLX", "--space subspace:4"},
      {"nlopt:GN_ESCH", "--space subspace:4 --population 10"},
      {"ars", "--population 4 --top-directions 1 --step-size 0.05 --obs-norm on"},
      {"snes", "--population 4 --eta-sigma 0.1"},
  };
  for (const auto& [trainer, extra] : runs) {
    std::string name = trainer;
    std::replace(name.begin(), name.end(), ':', '_');
    const fs::path out = dir / name;
    const auto r = test::run_salsa(
        kSearch + "--trainer " + trainer + " " + extra + " --episodes 40" + out_arg(out), dir);
    INFO(trainer << ": " << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find(trainer + ": budget_") != std::string::npos);
    CHECK(r.err.find("[train " + trainer + "]") != std::string::npos);
    const CsvTable t = CsvTable::read(out / "curve.csv");
    REQUIRE(t.row_count() >= 1);
    const std::vector<std::string> first = {"episodes",     "env_steps",  "wall_s", "mean_return",
                                            "success_rate", "generation", "stage"};
    for (std::size_t i = 0; i < first.size(); ++i) CHECK(t.columns()[i] == first[i]);
    for (const char* c : {"mean_steps", "reward_progress", "reward_perceived_risk", "mean_max_norm_risk",
                          "mean_cei_risk", "best_return", "best_ever_return", "sigma", "grad_norm"})
      CHECK(t.has_column(c));
    CHECK(std::stol(t.column("episodes").back()) <= 40);
    const std::string config = test::read_file(out / "config.json");
    for (const char* key : {"\"search\"", "\"dimension\"", "\"population\"", "\"sigma\"",
                            "\"eval_episodes\": 2", "\"search_space\"", "\"budget_env_steps\": 0"})
      CHECK(config.find(key) != std::string::npos);
  }
  CHECK(CsvTable::read(dir / "sep-cmaes" / "curve.csv").row_count() == 5);  // 40 / (4 x 2)
  CHECK(CsvTable::read(dir / "nlopt_LN_SBPLX" / "curve.csv").column("sigma")[0].empty());
  CHECK(test::read_file(dir / "ars" / "config.json").find("\"obs_norm\": \"on\"") != std::string::npos);
  CHECK(test::read_file(dir / "snes" / "config.json").find("\"eta_sigma\": 0.1") != std::string::npos);
  const auto e =
      test::run_salsa("evaluate --robot policy --policy '" + (dir / "cmaes" / "policy.bin").string() +
                          "' --episodes 2 --no-traces" + out_arg(dir / "e"),
                      dir);
  INFO(e.err);
  CHECK(e.exit_code == 0);
}

TEST_CASE("search --resume after 16 episodes gives the same files as 32 straight, at other thread counts") {
  const fs::path dir = test::scratch_dir("train_search_resume");
  for (const std::string trainer : {"sep-cmaes --population 4", "nlopt:LN_SBPLX --space subspace:3",
                                    "ars --population 4 --obs-norm on", "snes --population 4"}) {
    const std::string run = kSearch + "--trainer " + trainer + " --checkpoint-every 1";
    const auto straight =
        test::run_salsa(run + " --episodes 32 --threads 1" + out_arg(dir / "straight"), dir);
    REQUIRE(straight.exit_code == 0);
    REQUIRE(test::run_salsa(run + " --episodes 16 --threads 2" + out_arg(dir / "split"), dir).exit_code == 0);
    const auto second =
        test::run_salsa(run + " --episodes 32 --threads 2 --resume" + out_arg(dir / "split"), dir);
    INFO(trainer << ": " << second.err);
    REQUIRE(second.exit_code == 0);
    CHECK(second.err.find("resumed at 16") != std::string::npos);
    CHECK(test::read_file(dir / "split" / "policy.bin") == test::read_file(dir / "straight" / "policy.bin"));
    CHECK(test::read_file(dir / "split" / "curve.csv") == test::read_file(dir / "straight" / "curve.csv"));
    const auto other =
        test::run_salsa(run + " --episodes 48 --sigma 0.5 --resume" + out_arg(dir / "split"), dir);
    CHECK(other.exit_code == 2);
    CHECK(other.err.find("--resume: option search.") != std::string::npos);
    CHECK(other.err.find("in the saved run but") != std::string::npos);
    fs::remove_all(dir / "straight");
    fs::remove_all(dir / "split");
  }
}

TEST_CASE(
    "--budget-env-steps stops REINFORCE and search trainers, --reward-scale reaches the reward and "
    "config.json") {
  const fs::path dir = test::scratch_dir("train_budget");
  const auto r = test::run_salsa(kTiny +
                                     "--episodes 100 --batch 10 --budget-env-steps 1 --reward-scale "
                                     "collision=2,finish=0.5" +
                                     out_arg(dir / "r"),
                                 dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(CsvTable::read(dir / "r" / "curve.csv").row_count() == 1);
  const std::string config = test::read_file(dir / "r" / "config.json");
  CHECK(config.find("\"budget_env_steps\": 1") != std::string::npos);
  CHECK(config.find("\"collision\": -100.0") != std::string::npos);
  CHECK(config.find("\"finish\": 10.0") != std::string::npos);
  CHECK(config.find("\"reward_scale\": {\n    \"collision\": 2.0,\n    \"finish\": 0.5\n  }") !=
        std::string::npos);
  const auto s = test::run_salsa(
      kSearch + "--trainer openai-es --population 4 --episodes 100 --budget-env-steps 1" + out_arg(dir / "s"),
      dir);
  REQUIRE(s.exit_code == 0);
  CHECK(s.out.find("openai-es: budget_env_steps after 1 generations (8 episodes") != std::string::npos);
}

TEST_CASE("search trainers refuse bad input with one line, exit 2 and no files") {
  const fs::path dir = test::scratch_dir("train_search_bad");
  const std::pair<std::string, std::string> cases[] = {
      {"--trainer ppo",
       "--trainer 'ppo': unknown; valid: reinforce, cmaes, sep-cmaes, openai-es, ars, snes, nlopt:GN_ESCH"},
      {"--trainer nlopt:LD_MMA", "--trainer 'nlopt:LD_MMA': unknown"},
      {"--trainer cmaes --space bogus", "--space 'bogus': unknown; valid: full, layers:LIST"},
      {"--trainer cmaes --space layers:3", "layer 3 does not exist; the network 13-[16,16]-2"},
      {"--trainer cmaes --space subspace:0", "D must be an integer >= 1"},
      {"--trainer cmaes --hidden 256,256,256",
       "cmaes needs 304 GB for d = 137732 (C and B: 16 d^2 bytes; an O(d^3) eigendecomposition; at most d = "
       "4000) "
       "in --space full; use --space subspace:500 or --trainer sep-cmaes"},
      {"--trainer nlopt:LN_NELDERMEAD --episodes 100",
       "before its first step at d = 628, more than the budget of 100 episodes in --space full; use --space "
       "subspace:9"},
      {"--trainer sep-cmaes --episodes 10", "needs 230 episodes per generation"},
      {"--trainer cmaes --batch 5", "--batch applies to --trainer reinforce only"},
      {"--trainer cmaes --lr 0.1", "--lr applies to --trainer reinforce and openai-es only"},
      {"--space subspace:5", "--space applies to the search trainers only"},
      {"--trainer openai-es --population 3", "OpenAiEsOptions::population"},
      {"--trainer sep-cmaes --eval-episodes 0", "SearchTrainerOptions::eval_episodes = 0"},
      {"--reward-scale colision=2", "valid terms: progress, speed, heading, input, input_change, collision"},
      {"--budget-env-steps -1", "ReinforceOptions::env_steps_budget = -1"},
  };
  for (const auto& [args, expected] : cases) {
    // --hidden 16,16 unless the case sets --hidden itself (an option given twice is refused)
    const std::string hidden = args.find("--hidden") == std::string::npos ? "--hidden 16,16 " : "";
    test::check_refused("train " + hidden + args + out_arg(dir / "o"), expected, dir);
    CHECK_FALSE(fs::exists(dir / "o" / "config.json"));
  }
}

TEST_CASE(
    "--resume refuses a train_state.bin of the old format, naming the version found and the one expected") {
  const fs::path dir = test::scratch_dir("train_old_state");
  REQUIRE(test::run_salsa(kTiny + "--episodes 10 --batch 10" + out_arg(dir / "o"), dir).exit_code == 0);
  {
    // The header of a version-1 REINFORCE state (before the trainer boundary): magic, then version 1.
    std::ofstream out(dir / "o" / "train_state.bin", std::ios::binary | std::ios::trunc);
    const std::uint32_t version = 1;
    out.write("SALSARFS", 8);
    out.write(reinterpret_cast<const char*>(&version), sizeof version);
  }
  const auto r = test::run_salsa(kTiny + "--episodes 20 --batch 10 --resume" + out_arg(dir / "o"), dir);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--resume: '") != std::string::npos);
  CHECK(r.err.find("is a training state of format version 1; this build reads version 3") !=
        std::string::npos);
}

TEST_CASE(
    "search --eval-every: eval columns, policy_best.bin, config.json's criterion, a byte-exact --resume") {
  const fs::path dir = test::scratch_dir("train_search_eval");
  for (const std::string trainer : {"openai-es --population 4", "nlopt:LN_SBPLX --space subspace:3"}) {
    const std::string run =
        kSearch + "--trainer " + trainer + " --checkpoint-every 1 --eval-every 2 --eval-size 2";
    const auto straight =
        test::run_salsa(run + " --episodes 32 --threads 1" + out_arg(dir / "straight"), dir);
    INFO(trainer << ": " << straight.err);
    REQUIRE(straight.exit_code == 0);
    CHECK(straight.out.find("policy_best.bin") != std::string::npos);
    const CsvTable t = CsvTable::read(dir / "straight" / "curve.csv");
    REQUIRE(t.row_count() >= 2);
    CHECK(t.columns().back() == "eval_threshold_reached_rate");
    CHECK(t.column("eval_success_rate")[0].empty());  // generation 1: none due
    CHECK_FALSE(t.column("eval_success_rate")[1].empty());
    CHECK(*t.numeric_column("episodes").back() <= 32);  // the evaluation episodes are not in the budget
    const std::string config = test::read_file(dir / "straight" / "config.json");
    for (const char* key : {"\"criterion\": \"highest eval_success_rate", "\"every_generations\": 2",
                            "\"best_checkpoint\": \"policy_best.bin\""})
      CHECK(config.find(key) != std::string::npos);
    REQUIRE(test::run_salsa(run + " --episodes 16 --threads 2" + out_arg(dir / "split"), dir).exit_code == 0);
    const auto second =
        test::run_salsa(run + " --episodes 32 --threads 2 --resume" + out_arg(dir / "split"), dir);
    INFO(second.err);
    REQUIRE(second.exit_code == 0);
    for (const char* f : {"policy.bin", "policy_best.bin", "curve.csv"})  // train_state.bin holds wall_s
      CHECK(test::read_file(dir / "split" / f) == test::read_file(dir / "straight" / f));
    fs::remove_all(dir / "straight");
    fs::remove_all(dir / "split");
  }
}

TEST_CASE("--budget-wall-s: every trainer stops at the first step boundary after it and says why") {
  const fs::path dir = test::scratch_dir("train_wall");
  for (const std::string& run :
       {kTiny + "--episodes 400", kSearch + "--trainer sep-cmaes --population 4 --episodes 400"}) {
    const auto r = test::run_salsa(run + " --budget-wall-s 1e-9" + out_arg(dir / "run"), dir);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("budget_wall_s after 1 ") != std::string::npos);
    CHECK(r.out.find("(trained for the wall-time budget of 1e-09 s") != std::string::npos);
    CHECK(CsvTable::read(dir / "run" / "curve.csv").row_count() == 1);
    CHECK(test::read_file(dir / "run" / "config.json").find("\"budget_wall_s\": 1e-09") != std::string::npos);
    // Resumed, the budget is already used: nothing to do.
    const auto again = test::run_salsa(run + " --budget-wall-s 1e-9 --resume" + out_arg(dir / "run"), dir);
    CHECK(again.exit_code == 0);
    CHECK(again.out.find("already complete: it has trained for its wall-time budget") != std::string::npos);
    fs::remove_all(dir / "run");
  }
  // Without it config.json has no budget_wall_s key (the bytes of earlier runs); a negative one is refused.
  REQUIRE(test::run_salsa(kTiny + "--episodes 20" + out_arg(dir / "off"), dir).exit_code == 0);
  CHECK(test::read_file(dir / "off" / "config.json").find("budget_wall_s") == std::string::npos);
  const auto bad = test::run_salsa(kTiny + "--episodes 20 --budget-wall-s -1" + out_arg(dir / "bad"), dir);
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("ReinforceOptions::wall_s_budget") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "bad"));
}
