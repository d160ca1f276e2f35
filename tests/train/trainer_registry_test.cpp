// The trainer registry: the built-in names in order, family matching by
// prefix, adding an entry, the option table and its refusals, option values
// and their parsing, and that every built-in entry makes the trainer it names.
#include "salsa/train/trainer_registry.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <stdexcept>

#include "salsa/train/reinforce.hpp"

using namespace salsa;

namespace {

// The option named `name` of the registry's table.
TrainerOption option_named(const TrainerRegistry& r, const std::string& name) {
  for (const TrainerOption& o : r.options())
    if (o.name == name) return o;
  FAIL("no option " << name);
  return {};
}

}  // namespace

TEST_CASE(
    "builtin_trainers: reinforce, cmaes, sep-cmaes, openai-es, ars, snes, then the nlopt family by prefix") {
  const TrainerRegistry r = builtin_trainers();
  const std::vector<std::string> names = r.names();
  REQUIRE(names.size() == 13);
  CHECK(std::vector<std::string>(names.begin(), names.begin() + 7) ==
        std::vector<std::string>{"reinforce", "cmaes", "sep-cmaes", "openai-es", "ars", "snes",
                                 "nlopt:GN_ESCH"});
  REQUIRE(r.find("nlopt:LN_SBPLX") != nullptr);
  CHECK(r.find("nlopt:LN_SBPLX")->name == "nlopt");
  CHECK(r.find("nlopt:LD_MMA") == nullptr);  // not a member of the family
  CHECK(r.find("nlopt") == nullptr);         // a family needs its variant
  CHECK(r.find("nlopt:") == nullptr);
  CHECK(r.find("ppo") == nullptr);
  CHECK(r.find("reinforce")->family == "reinforce");
  CHECK(r.find("openai-es")->family == "search");
  CHECK(r.find("nlopt:GN_ISRES")->display_name() == "nlopt:...");
  for (const TrainerEntry& e : r.entries()) {
    CAPTURE(e.name);
    CHECK_FALSE(e.description.empty());
    CHECK(e.is_valid);
    CHECK(e.feasibility);
    CHECK(e.make);
  }
}

TEST_CASE("add extends the registry, refusing a taken name and an entry without a factory") {
  TrainerRegistry r = builtin_trainers();
  TrainerEntry mine;
  mine.name = "mine";
  mine.family = "custom";
  mine.description = "a test entry";
  mine.options = {{"my-step", OptionKind::real, "0.5", "mine: the step"}};
  mine.make = [](const TrainerConfig& c) -> std::unique_ptr<Trainer> {
    return std::make_unique<ReinforceTrainer>(reinforce_options(c), c.seed);
  };
  r.add(mine);
  CHECK(r.names().back() == "mine");
  CHECK(r.find("mine") == &r.entries().back());
  CHECK(option_named(r, "my-step").default_text == "0.5");
  CHECK_THROWS_WITH_AS(r.add(mine), doctest::Contains("'mine' is registered already"), std::invalid_argument);
  TrainerEntry no_factory;
  no_factory.name = "empty";
  CHECK_THROWS_WITH_AS(r.add(no_factory), doctest::Contains("needs a name and a factory"),
                       std::invalid_argument);
}

TEST_CASE("the option table: each flag once, shared help joined, refusals say where a flag applies") {
  const TrainerRegistry r = builtin_trainers();
  const std::vector<TrainerOption> options = r.options();
  for (const char* name : {"batch",
                           "lr",
                           "weight-decay",
                           "gamma",
                           "variance-reduction",
                           "baseline-decay",
                           "max-grad-norm",
                           "entropy-coef",
                           "lr-schedule",
                           "eval-every",
                           "eval-size",
                           "best-tie-break",
                           "gradient-chunk",
                           "space",
                           "eval-episodes",
                           "population",
                           "sigma",
                           "max-memory-mb",
                           "max-dense-mb",
                           "obs-norm",
                           "ipop",
                           "box",
                           "step-size",
                           "top-directions",
                           "eta-sigma"})
    CHECK(std::count_if(options.begin(), options.end(),
                        [&](const TrainerOption& o) { return o.name == name; }) == 1);
  CHECK(options.size() == 25);
  const TrainerOption lr = option_named(r, "lr");
  CHECK(lr.help.find("reinforce: AdamW learning rate") != std::string::npos);
  CHECK(lr.help.find("; openai-es: Adam step size (default 0.01)") != std::string::npos);
  CHECK(option_named(r, "eval-episodes").default_text == "10");
  CHECK(r.where_option_applies("batch") == "--trainer reinforce only");
  CHECK(r.where_option_applies("best-tie-break") == "--trainer reinforce only");
  for (const TrainerEntry& e : r.entries()) {  // the periodic evaluation is every trainer's (issue 13)
    CHECK(e.reads("eval-every"));
    CHECK(e.reads("eval-size"));
  }
  CHECK(option_named(r, "eval-every").help.find("; search: every K generations") != std::string::npos);
  CHECK(r.where_option_applies("lr") == "--trainer reinforce and openai-es only");
  CHECK(r.where_option_applies("ipop") == "--trainer cmaes and sep-cmaes only");
  CHECK(r.where_option_applies("box") == "--trainer nlopt:... only");
  CHECK(r.where_option_applies("space") ==
        "the search trainers only (cmaes, sep-cmaes, openai-es, ars, snes, nlopt:...)");
  CHECK(r.where_option_applies("obs-norm") ==
        "the search trainers only (cmaes, sep-cmaes, openai-es, ars, snes, nlopt:...)");
  CHECK(r.where_option_applies("top-directions") == "--trainer ars only");
}

TEST_CASE("option values: given ones win, defaults fill the rest, the config parses numbers strictly") {
  const TrainerRegistry r = builtin_trainers();
  const auto values = option_values(*r.find("reinforce"), {{"batch", "7"}, {"lr", "1e-3"}});
  CHECK(values.at("batch") == "7");
  CHECK(values.at("lr") == "1e-3");
  CHECK(values.at("gamma") == "0.99");
  CHECK(values.count("weight-decay") == 0);  // no default: AdamW's own applies
  TrainerConfig c;
  c.trainer = "nlopt:LN_SBPLX";
  c.values = {{"population", "12"}, {"sigma", "0.5"}, {"space", "full"}, {"bad", "1x"}};
  CHECK(c.has("population"));
  CHECK_FALSE(c.has("box"));
  CHECK(c.integer("population", 0) == 12);
  CHECK(c.integer("box", 3) == 3);
  CHECK(c.real("sigma", 0.0) == 0.5);
  CHECK(c.text("space", "") == "full");
  CHECK(c.variant() == "LN_SBPLX");
  CHECK_THROWS_WITH_AS(c.integer("bad", 0), doctest::Contains("--bad '1x': expected an integer"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(c.real("bad", 0), doctest::Contains("--bad '1x': expected a number"),
                       std::invalid_argument);
  CHECK_THROWS_AS(c.integer("sigma", 0), std::invalid_argument);
}

TEST_CASE("every built-in entry makes the trainer it names, with its layout") {
  const TrainerRegistry r = builtin_trainers();
  for (const std::string& name : {std::string("reinforce"), std::string("cmaes"), std::string("sep-cmaes"),
                                  std::string("openai-es"), std::string("nlopt:LN_SBPLX")}) {
    CAPTURE(name);
    const TrainerEntry& e = *r.find(name);
    TrainerConfig c;
    c.trainer = name;
    c.seed = 3;
    c.policy.hidden_sizes = {4};
    c.episodes = 100;
    c.values = option_values(e, {{"eval-episodes", "2"}, {"space", "subspace:3"}});
    CHECK(e.is_valid(c).empty());
    CHECK(e.feasibility(c).empty());
    const std::unique_ptr<Trainer> t = e.make(c);
    CHECK(t->name() == name);
    CHECK(t->seed() == 3);
    CHECK(t->budget().episodes == 100);
    CHECK(t->deployed_params().size() == t->policy().num_params());
    CHECK(t->layout().counter == (name == "reinforce" ? "update" : "generation"));
    nlohmann::json config;
    t->describe(config);
    CHECK(config["run"].contains(name == "reinforce" ? "reinforce" : "search"));
  }
}
