// The trainers `salsa train --trainer NAME` knows, as data: each entry holds
// the name (a family such as nlopt:ALGORITHM matches NAME:VARIANT), a one-line
// description, its command-line options (defaults and help; their values are
// checked by the entry's is_valid), a feasibility check, a factory, and (in
// the Trainer it makes) the state codec. `salsa train --help`, salsa-bench and
// the sweep/ablate config check read the registry; nothing else lists trainer
// names. builtin_trainers() returns a value a caller extends with add() (no
// global registry): examples/custom_trainer adds one out of tree.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "salsa/nn/options.hpp"
#include "salsa/train/curriculum.hpp"
#include "salsa/train/trainer.hpp"

namespace salsa {

// How the command line reads an option's value.
enum class OptionKind {
  integer,  // a whole number ("20")
  real,     // a floating-point number ("3e-4")
  text,     // any text ("subspace:500", "normalise")
};

// One option `--name VALUE` of a trainer.
struct TrainerOption {
  std::string name;                    // [-] the flag without "--" ("population")
  OptionKind kind = OptionKind::real;  // [-] how its value is read
  std::string default_text;  // [-] its value when absent; "": none (the trainer's own default applies)
  std::string help;  // [-] one line for --help; prefix it with the trainer ("reinforce: ...") when others
                     // share the flag
};

// What a factory gets: the settings every trainer shares and the values of the
// entry's options (name -> text: those given, and the defaults of the others).
struct TrainerConfig {
  std::string trainer;           // [-] the full name ("nlopt:LN_SBPLX")
  std::uint64_t seed = 1;        // [-] run seed
  PolicyOptions policy;          // [-] the network (MODEL 7: 13-[256,256,256]-2)
  CurriculumOptions curriculum;  // [-] opponent by episode index (MODEL 7)
  long episodes = 12000;         // [-] episode budget (MODEL 7)
  long env_steps_budget = 0;     // [-] env-step budget, checked between steps; 0: none
  double wall_s_budget =
      0.0;  // [s] training wall-time budget, checked between steps; 0: none (machine-dependent)
  std::map<std::string, std::string> values;  // option name -> value text

  // True when option `name` has a value (given, or a default).
  bool has(const std::string& name) const;
  // The value of `name` as a number or text, or `fallback` when it has none;
  // throws std::invalid_argument "--NAME 'TEXT': expected ..." for a bad number.
  long integer(const std::string& name, long fallback) const;
  double real(const std::string& name, double fallback) const;
  std::string text(const std::string& name, const std::string& fallback) const;
  // The part of the name after "FAMILY:" ("LN_SBPLX"); "" for a single trainer.
  std::string variant() const;
};

// One registry entry.
struct TrainerEntry {
  std::string name;  // [-] "reinforce", "cmaes"; a family: "nlopt"
  std::vector<std::string>
      variants;             // [-] a family's members (trainer NAME:VARIANT); empty: a single trainer
  std::string family;       // [-] "reinforce", "search": the --help group and option refusals
  std::string description;  // [-] one line
  std::vector<TrainerOption> options;  // [-] the flags this trainer reads
  // "" when the config's values are valid (the Ceres-style is_valid of the
  // trainer's options structs); else the message, naming Struct::field.
  std::function<std::string(const TrainerConfig&)> is_valid;
  // "" when the trainer can run as configured (memory, budget); else why not
  // and what would work. Call it on valid configs only.
  std::function<std::string(const TrainerConfig&)> feasibility;
  // The trainer, fresh; throws std::invalid_argument when the config is invalid or infeasible.
  std::function<std::unique_ptr<Trainer>(const TrainerConfig&)> make;

  // True when `trainer` names this entry (NAME, or NAME:VARIANT of a family).
  bool matches(std::string_view trainer) const;
  // The trainer names it stands for ("nlopt:GN_ESCH", ...; or just NAME).
  std::vector<std::string> trainer_names() const;
  // NAME, or NAME:... for a family (in messages).
  std::string display_name() const;
  // True when it reads option `option`.
  bool reads(std::string_view option) const;
};

// The trainers, in the order --help and error messages list them.
class TrainerRegistry {
 public:
  // Adds an entry; throws std::invalid_argument when its name is taken or it lacks a factory.
  void add(TrainerEntry entry);
  // Every entry, in the order added.
  const std::vector<TrainerEntry>& entries() const { return entries_; }
  // The entry of `trainer`, or nullptr.
  const TrainerEntry* find(std::string_view trainer) const;
  // Every trainer name, families expanded ("reinforce", ..., "nlopt:GN_ESCH", ...).
  std::vector<std::string> names() const;
  // Every option of every entry, each name once (the first declaration, with
  // the help texts of later different declarations joined by "; ").
  std::vector<TrainerOption> options() const;
  // Where option `option` applies, for refusals: "--trainer reinforce only",
  // "the search trainers only (cmaes, sep-cmaes, ...)".
  std::string where_option_applies(std::string_view option) const;

 private:
  std::vector<TrainerEntry> entries_;
};

// The trainers of this build: reinforce, cmaes, sep-cmaes, openai-es, nlopt:ALGORITHM.
TrainerRegistry builtin_trainers();

// The values of `entry`'s options from `given` (name -> text as typed): the
// given ones and the defaults of the others.
std::map<std::string, std::string> option_values(const TrainerEntry& entry,
                                                 const std::map<std::string, std::string>& given);

}  // namespace salsa
