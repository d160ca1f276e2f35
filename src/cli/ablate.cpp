// `salsa ablate --config FILE`: reward ablations. Each variant switches one
// MODEL 6 reward term off (or rescales it) through `salsa train
// --reward-scale TERM=FACTOR`; every variant and the unablated baseline are
// trained and evaluated for every seed, and the table shows each variant's
// effect on success, risk and effort against the baseline. docs/sweeps.md.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "salsa/core/mpi.hpp"
#include "experiment_config.hpp"
#include "salsa/eval/csv.hpp"
#include "salsa/rl/reward_terms.hpp"
#include "salsa/train/reward_scale.hpp"

namespace salsa::cli {

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kAblateKeys = {"description", "base",  "terms",         "factor",
                                              "variants",    "seeds", "eval_episodes", "eval_seed"};
// The metrics of the table, with their deltas against the baseline.
const std::vector<std::string> kAblationMetrics = {"success_rate", "max_norm_risk",
                                                   "cei_effort",   "threshold_reached_rate",
                                                   "eval_return",  "final_train_return"};

// A reward term name; UsageError listing the valid ones otherwise.
void check_term(const std::string& term, const std::string& where) {
  if (find_reward_term(term) == nullptr)
    throw UsageError(where + ": '" + term + "' is not a reward term; valid: " + reward_term_list());
}

// The variant of base with `scale` ({"term": factor, ...}) as --reward-scale.
ExperimentPoint make_variant(const std::string& name, const nlohmann::json& base,
                             const nlohmann::json& scale) {
  nlohmann::json options = base;
  options["reward-scale"] = scale;
  return {name, options, {{"reward-scale", option_text(scale, name)}}};
}

// "terms": [...] or "all", with "factor" (default 0: off).
void add_term_variants(const nlohmann::json& config, const ExperimentSettings& s,
                       std::vector<ExperimentPoint>& points) {
  if (!config.contains("terms")) return;
  const nlohmann::json& t = config["terms"];
  std::vector<std::string> terms;
  if (t.is_string() && t.get<std::string>() == "all") {
    terms = reward_term_names();
  } else if (t.is_array() && !t.empty()) {
    for (const nlohmann::json& x : t) {
      if (!x.is_string()) throw UsageError(s.file + ": terms: " + x.dump() + " is not a term name");
      check_term(x.get<std::string>(), s.file + ": terms");
      terms.push_back(x.get<std::string>());
    }
  } else {
    throw UsageError(s.file +
                     ": terms: expected \"all\" or a non-empty list such as [\"perceived_risk\", \"speed\"]");
  }
  double factor = 0.0;
  if (config.contains("factor")) {
    if (!config["factor"].is_number() || !std::isfinite(config["factor"].get<double>()))
      throw UsageError(s.file + ": factor: expected a number (0 switches the term off), got " +
                       config["factor"].dump());
    factor = config["factor"].get<double>();
  }
  for (const std::string& term : terms) {
    const std::string name = factor == 0.0 ? "no-" + term : term + "-x" + format_number(factor, 6);
    points.push_back(make_variant(name, s.base, {{term, factor}}));
  }
}

// "variants": [{"name": "risk-x2", "reward-scale": {"perceived_risk": 2}}, ...].
void add_listed_variants(const nlohmann::json& config, const ExperimentSettings& s,
                         std::vector<ExperimentPoint>& points) {
  if (!config.contains("variants")) return;
  const nlohmann::json& v = config["variants"];
  if (!v.is_array() || v.empty())
    throw UsageError(s.file +
                     ": variants: expected a non-empty list of {\"name\": ..., \"reward-scale\": {...}}");
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string where = s.file + ": variants[" + std::to_string(i) + "]";
    if (!v[i].is_object())
      throw UsageError(where + ": expected {\"name\": ..., \"reward-scale\": {\"term\": factor}}");
    check_keys(v[i], {"name", "reward-scale"}, where);
    if (!v[i].contains("name") || !v[i]["name"].is_string() || v[i]["name"].get<std::string>().empty())
      throw UsageError(where + ".name: required, a non-empty string");
    const nlohmann::json& scale = v[i].value("reward-scale", nlohmann::json());
    if (!scale.is_object() || scale.empty())
      throw UsageError(where + ".reward-scale: required, an object such as {\"perceived_risk\": 2}");
    for (const auto& [term, factor] : scale.items()) {
      check_term(term, where + ".reward-scale");
      if (!factor.is_number())
        throw UsageError(where + ".reward-scale." + term + ": expected a number, got " + factor.dump());
    }
    points.push_back(make_variant(v[i]["name"].get<std::string>(), s.base, scale));
  }
}

// The baseline first, then the term variants, then the listed ones.
std::vector<ExperimentPoint> ablation_points(const nlohmann::json& config, const ExperimentSettings& s) {
  if (s.base.contains("reward-scale"))
    throw UsageError(s.file +
                     ": base.reward-scale: not allowed in an ablation (the variants set it); remove it");
  std::vector<ExperimentPoint> points = {{"baseline", s.base, nlohmann::json::object()}};
  add_term_variants(config, s, points);
  add_listed_variants(config, s, points);
  if (points.size() == 1)
    throw UsageError(s.file +
                     ": no variant; add \"terms\": \"all\" (each term off in turn) or \"variants\": [...]");
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (safe_name(points[i].name) == safe_name(points[j].name))
        throw UsageError(s.file + ": variant name '" + points[i].name +
                         "' is used twice; give each a unique name");
  return points;
}

// "+0.05" / "-1.2" / "-": variant minus baseline.
std::string delta_text(double variant, double baseline) {
  if (!std::isfinite(variant) || !std::isfinite(baseline)) return "-";
  const double d = variant - baseline;
  return (d > 0 ? "+" : "") + format_number(d);
}

// ablation.csv: per variant the medians of kAblationMetrics and their deltas.
void write_ablation_csv(const fs::path& path, const std::vector<PointResult>& results) {
  std::vector<std::string> header = {"variant", "reward_scale", "seeds", "failed"};
  for (const std::string& m : kAblationMetrics) header.insert(header.end(), {m, "delta_" + m});
  CsvWriter out(path, header);
  auto field = [](double v) { return std::isfinite(v) ? CsvField(v) : CsvField(std::nullopt); };
  for (const PointResult& r : results) {
    const nlohmann::json& scale = r.point->varied.value("reward-scale", nlohmann::json(""));
    std::vector<CsvField> row = {r.point->name, scale.get<std::string>(), r.runs.size(), r.failures.size()};
    for (const std::string& m : kAblationMetrics) {
      const double v = r.spread(m).median, b = results.front().spread(m).median;
      row.insert(row.end(), {field(v), field(v - b)});
    }
    out.write_row(row);
  }
  out.commit();
}

// The markdown table: medians across seeds and the change against the baseline.
std::string ablation_table(const std::vector<PointResult>& results) {
  std::string md =
      "| variant | reward scale | seeds | success rate | change | normalised max risk | change | "
      "CEI effort | change | threshold reached | change | eval return | change |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const PointResult& base = results.front();
  for (const PointResult& r : results) {
    const nlohmann::json& scale = r.point->varied.value("reward-scale", nlohmann::json("(none)"));
    md += "| " + r.point->name + " | " + scale.get<std::string>() + " | " + std::to_string(r.runs.size()) +
          (r.failures.empty() ? "" : " (" + std::to_string(r.failures.size()) + " failed)");
    for (const char* m :
         {"success_rate", "max_norm_risk", "cei_effort", "threshold_reached_rate", "eval_return"})
      md += " | " + spread_text(r.spread(m)) + " | " +
            (&r == &base ? std::string("") : delta_text(r.spread(m).median, base.spread(m).median));
    md += " |\n";
  }
  return md;
}

}  // namespace

int run_ablate(int argc, char** argv) {
  cxxopts::Options options(
      "salsa ablate",
      "Reward ablations (--config FILE, JSON; docs/sweeps.md): the baseline and each "
      "variant (a reward term switched off or rescaled through salsa train --reward-scale) "
      "are trained and evaluated (MODEL 7 protocol) for every seed into "
      "OUT/variants/<variant>/seed-<s>/; finished runs are reused (--force reruns them). "
      "Writes runs.csv, ablation.csv and summary.md.");
  const auto command = read_experiment_command(options, argc, argv, kAblateKeys,
                                               "benchmarks/configs/ablate_risk_averse.json", "out/ablate");
  if (!command) return 0;
  const ExperimentCommand& c = *command;
  const ExperimentSettings& s = c.settings;
  check_train_option("reward-scale", s.known_options, c.file + " (salsa train has no --reward-scale yet)");
  const std::vector<ExperimentPoint> points = ablation_points(c.config, s);
  check_experiment_size(static_cast<double>(points.size()), static_cast<double>(s.seeds.size()), c.file,
                        "ablate fewer terms or give fewer seeds");
  check_points(points, s);
  if (c.dry_run) {
    print_dry_run(points, s.seeds.size(), "variants (baseline included)");
    return 0;
  }
  OutputFolder folder(c.common.out, "salsa ablate");
  folder.commit();  // finished runs are results: a later failure keeps them (rerun to continue)
  int exit_code = 0;
  const std::vector<PointResult> results =
      run_points(points, s, c.common.out, "variants", c.common.threads, c.force, "ablate", exit_code);
  if (!mpi::is_root()) return 0;  // the other ranks ran their share; rank 0 writes
  write_ablation_csv(c.common.out / "ablation.csv", results);
  const std::string table = ablation_table(results);
  return finish_experiment(
      c, "ablate",
      experiment_summary_head("Reward ablation", c) +
          "Median [q25, q75] across seeds; change = variant median minus baseline median.\n\n" + table +
          "\nPer run: runs.csv; per variant: ablation.csv; each run's files: variants/<variant>/seed-<s>/.\n",
      table, exit_code);
}

}  // namespace salsa::cli
