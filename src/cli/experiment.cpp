#include "experiment.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <regex>
#include <sstream>
#include <unistd.h>

#include "cli_common.hpp"
#include "commands.hpp"
#include "salsa/core/mpi.hpp"
#include "salsa/core/clock.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/eval/result_files.hpp"

namespace salsa::cli {

namespace {

namespace fs = std::filesystem;

using CommandFn = int (*)(int, char**);

// Runs `salsa NAME ARGS` in-process with its stdout on stderr; errors name `what`.
int call_command(CommandFn fn, const std::string& name, const std::vector<std::string>& args,
                 const std::string& what) {
  std::vector<std::string> words = {"salsa " + name};
  words.insert(words.end(), args.begin(), args.end());
  RedirectStdout redirect(2);
  try {
    return run_in_process(fn, std::move(words));
  } catch (const UsageError& e) {
    throw UsageError(what + ": salsa " + name + ": " + e.what());
  } catch (const std::exception& e) {
    throw std::runtime_error(what + ": salsa " + name + ": " + e.what());
  }
}

// The spec fields that decide a run's result (compared with run.json).
nlohmann::json spec_json(const RunSpec& s) {
  return {{"train_args", s.train_args},
          {"seed", s.seed},
          {"eval_episodes", s.eval_episodes},
          {"eval_seed", s.eval_seed}};
}

// The train and evaluate argument lists of a spec.
std::vector<std::string> train_argv(const RunSpec& s, bool resume) {
  std::vector<std::string> a = s.train_args;
  a.insert(a.end(), {"--seed", std::to_string(s.seed), "--threads", std::to_string(s.threads), "--out",
                     (s.dir / "train").string()});
  if (resume) a.push_back("--resume");
  return a;
}

std::vector<std::string> evaluate_argv(const RunSpec& s) {
  std::vector<std::string> a = {"--robot",    "policy",
                                "--policy",   (s.dir / "train" / "policy.bin").string(),
                                "--episodes", std::to_string(s.eval_episodes),
                                "--seed",     std::to_string(s.eval_seed),
                                "--threads",  std::to_string(s.threads),
                                "--out",      (s.dir / "eval").string()};
  if (!s.traces) a.push_back("--no-traces");
  return a;
}

// Both halves of the metrics from the run's files.
RunMetrics read_run_metrics(const RunSpec& s, const RunContext& c) {
  RunMetrics m;
  read_training_metrics(CsvTable::read(s.dir / "train" / "curve.csv"), c.success_target, m);
  read_evaluation_metrics(CsvTable::read(s.dir / "eval" / "episodes.csv"), m);
  return m;
}

// The outcome stored in run.json when it matches the spec; throws when it does not.
bool reuse_finished(const RunSpec& s, const RunContext& c, RunOutcome& out) {
  const fs::path file = s.dir / "run.json";
  if (c.force || !fs::exists(file)) return false;
  nlohmann::json saved;
  try {
    std::ifstream in(file);
    saved = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw UsageError(file.string() + ": unreadable (" + e.what() + "); pass --force to rerun it");
  }
  if (saved.value("spec", nlohmann::json()) != spec_json(s))
    throw UsageError(s.dir.string() + " holds a run made with other options (" +
                     saved.value("spec", nlohmann::json()).dump() + ", now " + spec_json(s).dump() +
                     "); pass --force to rerun it or choose another --out");
  out.metrics = read_run_metrics(s, c);
  out.eval_wall_s = saved.value("eval_wall_s", 0.0);
  out.reused = true;
  return true;
}

}  // namespace

RunOutcome run_or_reuse(const RunSpec& s, const RunContext& c) {
  const std::string what = s.label + " seed " + std::to_string(s.seed);
  RunOutcome out;
  if (reuse_finished(s, c, out)) {
    std::fprintf(stderr, "[%s] done earlier: reusing %s (--force reruns it)\n", what.c_str(),
                 (s.dir / "run.json").string().c_str());
    return out;
  }
  if (c.force) fs::remove_all(s.dir);
  fs::create_directories(s.dir);
  const bool resume = fs::exists(s.dir / "train" / "train_state.bin");
  const std::vector<std::string> targs = train_argv(s, resume);
  std::fprintf(stderr, "[%s] %s: salsa train %s\n", what.c_str(), resume ? "continuing" : "training",
               shell_join(targs).c_str());
  out.exit_code = call_command(run_train, "train", targs, what);
  if (out.exit_code != 0) return out;
  fs::remove_all(s.dir / "eval");
  const std::vector<std::string> eargs = evaluate_argv(s);
  std::fprintf(stderr, "[%s] evaluating: salsa evaluate %s\n", what.c_str(), shell_join(eargs).c_str());
  const auto start = std::chrono::steady_clock::now();
  out.exit_code = call_command(run_evaluate, "evaluate", eargs, what);
  out.eval_wall_s = seconds_since(start);
  if (out.exit_code != 0) return out;
  out.metrics = read_run_metrics(s, c);
  write_json(s.dir / "run.json", {{"label", s.label},
                                  {"spec", spec_json(s)},
                                  {"train_command", "salsa train " + shell_join(targs)},
                                  {"evaluate_command", "salsa evaluate " + shell_join(eargs)},
                                  {"eval_wall_s", out.eval_wall_s},
                                  {"metrics", to_json(out.metrics)}});
  return out;
}

bool run_specs_on_ranks(const std::vector<RunSpec>& specs, const RunContext& context) {
  if (mpi::size() == 1) return true;
  mpi::for_each_dynamic(static_cast<int>(specs.size()), [&](int i) {
    try {
      run_or_reuse(specs[i], context);
    } catch (const std::exception&) {  // left for rank 0's own pass, which reports it
    }
  });
  return mpi::is_root();
}

void check_train_option(const std::string& name, const std::vector<std::string>& known,
                        const std::string& where) {
  for (const char* own : {"seed", "threads", "out", "resume", "help"})
    if (name == own)
      throw UsageError(where + ": '" + name + "' is set by the experiment itself (" +
                       (name == "seed"      ? std::string("use the 'seeds' field")
                        : name == "threads" ? std::string("use --threads on the command line")
                        : name == "out"     ? std::string("use --out on the command line")
                                        : std::string("finished runs are reused, unfinished ones resumed")) +
                       "); remove it");
  for (const std::string& k : known)
    if (k == name) return;
  std::string valid;
  for (const std::string& k : known)
    if (k != "help") valid += (valid.empty() ? "" : ", ") + k;
  throw UsageError(where + ": '" + name + "' is not a salsa train option; valid: " + valid);
}

std::string shell_join(const std::vector<std::string>& argv) {
  static const std::regex plain(R"([A-Za-z0-9_./:=,@%+-]+)");
  std::string out;
  for (const std::string& a : argv) {
    if (!out.empty()) out += ' ';
    if (std::regex_match(a, plain)) {
      out += a;
    } else {
      out += '\'';
      for (char ch : a) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
      out += '\'';
    }
  }
  return out;
}

std::vector<std::string> argv_strings(int argc, char** argv) {
  return std::vector<std::string>(argv, argv + argc);
}

std::string safe_name(const std::string& text) {
  std::string out;
  for (char ch : text) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
                    ch == '.' || ch == '_' || ch == '=' || ch == '+' || ch == '@' || ch == '-';
    out += ok ? ch : '_';
  }
  return out.empty() ? "_" : out;
}

nlohmann::json to_json(const RunMetrics& m) {
  nlohmann::json j = nlohmann::json::object();
  for (const MetricInfo& info : run_metric_infos()) {
    const double v = m.*(info.field);
    j[info.name] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  }
  return j;
}

RunMetrics metrics_from_json(const nlohmann::json& j) {
  RunMetrics m;
  for (const MetricInfo& info : run_metric_infos()) {
    const auto it = j.find(info.name);
    m.*(info.field) =
        (it != j.end() && it->is_number()) ? it->get<double>() : std::numeric_limits<double>::quiet_NaN();
  }
  return m;
}

std::string format_number(double value, int digits) {
  if (!std::isfinite(value)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, value);
  return buf;
}

}  // namespace salsa::cli
