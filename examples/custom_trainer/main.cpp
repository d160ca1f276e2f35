// examples/custom_trainer: a trainer salsa does not ship, added out of tree.
// The (1+1)-ES of one_plus_one_es.hpp joins the built-in registry with one
// line, then `salsa train` itself (salsa::cli::run_train: config.json,
// progress, checkpoints, --resume) trains a tiny 13-[8]-2 policy with it,
// straight and in two sessions. Exits 0 only when both runs succeed, curve.csv
// has one row per generation with the search columns, policy.bin loads, and
// the resumed run's files equal the straight run's byte for byte.
//   usage: custom_trainer [OUT_DIR]    (default: custom_trainer_out)
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "one_plus_one_es.hpp"
#include "salsa/cli/train_command.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/nn/checkpoint.hpp"

namespace fs = std::filesystem;

namespace {

// `salsa train --trainer one-plus-one-es ...` into `out` with the given budget, through the same command
// code.
int train(const salsa::TrainerRegistry& registry, const fs::path& out, long episodes, bool resume) {
  std::vector<std::string> words = {"train",
                                    "--trainer",
                                    "one-plus-one-es",
                                    "--reward",
                                    "basic",
                                    "--hidden",
                                    "8",
                                    "--episodes",
                                    std::to_string(episodes),
                                    "--eval-episodes",
                                    "3",
                                    "--curriculum-none",
                                    "1000",
                                    "--checkpoint-every",
                                    "1",
                                    "--seed",
                                    "1",
                                    "--threads",
                                    "1",
                                    "--no-wall-time",
                                    "--out",
                                    out.string()};
  if (resume) words.push_back("--resume");
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  return salsa::cli::run_train(static_cast<int>(argv.size()), argv.data(), registry);
}

// The bytes of a file ("" when missing).
std::string bytes_of(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Checks the straight run's files; prints what it found. True when all is as expected.
bool check_run(const fs::path& dir, long generations) {
  const salsa::CsvTable curve = salsa::CsvTable::read(dir / "curve.csv");
  const std::vector<std::string> first = {"episodes",     "env_steps",  "wall_s", "mean_return",
                                          "success_rate", "generation", "stage"};
  bool ok = static_cast<long>(curve.row_count()) == generations;
  for (std::size_t i = 0; i < first.size(); ++i) ok = ok && curve.columns().at(i) == first[i];
  for (const char* c : {"best_return", "best_ever_return", "sigma"}) ok = ok && curve.has_column(c);
  const salsa::PolicyCheckpoint<float> policy = salsa::load_policy<float>((dir / "policy.bin").string());
  ok = ok && policy.params.allFinite() && policy.options.hidden_sizes == std::vector<int>{8};
  const std::string best = curve.column("best_ever_return").back();
  std::printf(
      "custom_trainer: one-plus-one-es trained %zu generations (%s episodes); best candidate mean return "
      "%s, last sigma %s; policy.bin holds %ld parameters\n",
      curve.row_count(), curve.column("episodes").back().c_str(), best.c_str(),
      curve.column("sigma").back().c_str(), static_cast<long>(policy.params.size()));
  return ok && std::isfinite(std::stod(best));
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path out = argc > 1 ? fs::path(argv[1]) : fs::path("custom_trainer_out");
  salsa::TrainerRegistry registry = salsa::builtin_trainers();
  registry.add(custom::one_plus_one_es_entry());  // the one registry line
  try {
    fs::remove_all(out);
    // 60 episodes of K = 3: 20 generations of one candidate; and 30 + 30 through --resume.
    if (const int code = train(registry, out / "straight", 60, false); code != 0) return code;
    if (const int code = train(registry, out / "split", 30, false); code != 0) return code;
    if (const int code = train(registry, out / "split", 60, true); code != 0) return code;
    const bool ok = check_run(out / "straight", 20);
    bool same = true;
    for (const char* f : {"curve.csv", "policy.bin"})
      same = same && !bytes_of(out / "straight" / f).empty() &&
             bytes_of(out / "straight" / f) == bytes_of(out / "split" / f);
    std::printf("custom_trainer: resumed run %s the straight run byte for byte\n",
                same ? "equals" : "DIFFERS FROM");
    return ok && same ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "custom_trainer: failed: %s\n", e.what());
    return 1;
  }
}
