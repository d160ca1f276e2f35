// The registry: entries, name matching, the option table, and the built-in
// trainers (one line each).
#include "salsa/train/trainer_registry.hpp"

#include <cerrno>
#include <cstdlib>
#include <stdexcept>

#include "salsa/train/cmaes.hpp"
#include "salsa/train/nlopt_search.hpp"
#include "salsa/train/ars.hpp"
#include "salsa/train/openai_es.hpp"
#include "salsa/train/snes.hpp"
#include "salsa/train/reinforce.hpp"
#include "salsa/train/sep_cmaes.hpp"

namespace salsa {

// ---- TrainerConfig ------------------------------------------------------------

bool TrainerConfig::has(const std::string& name) const { return values.count(name) > 0; }

long TrainerConfig::integer(const std::string& name, long fallback) const {
  const auto it = values.find(name);
  if (it == values.end()) return fallback;
  const std::string& s = it->second;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    throw std::invalid_argument("--" + name + " '" + s + "': expected an integer");
  return v;
}

double TrainerConfig::real(const std::string& name, double fallback) const {
  const auto it = values.find(name);
  if (it == values.end()) return fallback;
  const std::string& s = it->second;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size())
    throw std::invalid_argument("--" + name + " '" + s + "': expected a number");
  return v;
}

std::string TrainerConfig::text(const std::string& name, const std::string& fallback) const {
  const auto it = values.find(name);
  return it == values.end() ? fallback : it->second;
}

std::string TrainerConfig::variant() const {
  const auto colon = trainer.find(':');
  return colon == std::string::npos ? "" : trainer.substr(colon + 1);
}

// ---- TrainerEntry -------------------------------------------------------------

bool TrainerEntry::matches(std::string_view trainer) const {
  if (variants.empty()) return trainer == name;
  if (trainer.size() <= name.size() + 1 || trainer.substr(0, name.size()) != name ||
      trainer[name.size()] != ':')
    return false;
  const std::string_view v = trainer.substr(name.size() + 1);
  for (const std::string& known : variants)
    if (v == known) return true;
  return false;
}

std::vector<std::string> TrainerEntry::trainer_names() const {
  if (variants.empty()) return {name};
  std::vector<std::string> out;
  for (const std::string& v : variants) out.push_back(name + ":" + v);
  return out;
}

std::string TrainerEntry::display_name() const { return variants.empty() ? name : name + ":..."; }

bool TrainerEntry::reads(std::string_view option) const {
  for (const TrainerOption& o : options)
    if (o.name == option) return true;
  return false;
}

// ---- TrainerRegistry ------------------------------------------------------------

void TrainerRegistry::add(TrainerEntry entry) {
  if (entry.name.empty() || !entry.make)
    throw std::invalid_argument("TrainerRegistry::add: an entry needs a name and a factory ('" + entry.name +
                                "')");
  for (const TrainerEntry& e : entries_)
    if (e.name == entry.name)
      throw std::invalid_argument("TrainerRegistry::add: a trainer named '" + entry.name +
                                  "' is registered already");
  entries_.push_back(std::move(entry));
}

const TrainerEntry* TrainerRegistry::find(std::string_view trainer) const {
  for (const TrainerEntry& e : entries_)
    if (e.matches(trainer)) return &e;
  return nullptr;
}

std::vector<std::string> TrainerRegistry::names() const {
  std::vector<std::string> out;
  for (const TrainerEntry& e : entries_)
    for (std::string& n : e.trainer_names()) out.push_back(std::move(n));
  return out;
}

std::vector<TrainerOption> TrainerRegistry::options() const {
  std::vector<TrainerOption> out;
  for (const TrainerEntry& e : entries_)
    for (const TrainerOption& o : e.options) {
      auto same = out.begin();
      while (same != out.end() && same->name != o.name) ++same;
      if (same == out.end()) out.push_back(o);
      else if (same->help.find(o.help) == std::string::npos) same->help += "; " + o.help;
    }
  return out;
}

std::string TrainerRegistry::where_option_applies(std::string_view option) const {
  std::vector<const TrainerEntry*> readers;
  for (const TrainerEntry& e : entries_)
    if (e.reads(option)) readers.push_back(&e);
  if (readers.empty()) return "no trainer";
  // Every member of a family of several entries: name the family.
  const std::string& family = readers.front()->family;
  std::size_t family_size = 0;
  bool one_family = true;
  for (const TrainerEntry& e : entries_) family_size += e.family == family ? 1 : 0;
  for (const TrainerEntry* e : readers) one_family = one_family && e->family == family;
  std::string names;
  for (std::size_t i = 0; i < readers.size(); ++i)
    names += (i == 0                    ? ""
              : i + 1 == readers.size() ? (readers.size() > 2 ? ", and " : " and ")
                                        : ", ") +
             readers[i]->display_name();
  if (one_family && family_size > 1 && readers.size() == family_size) {
    std::string list;
    for (const TrainerEntry* e : readers) list += (list.empty() ? "" : ", ") + e->display_name();
    return "the " + family + " trainers only (" + list + ")";
  }
  return "--trainer " + names + " only";
}

std::map<std::string, std::string> option_values(const TrainerEntry& entry,
                                                 const std::map<std::string, std::string>& given) {
  std::map<std::string, std::string> out;
  for (const TrainerOption& o : entry.options) {
    const auto it = given.find(o.name);
    if (it != given.end()) out[o.name] = it->second;
    else if (!o.default_text.empty()) out[o.name] = o.default_text;
  }
  return out;
}

// ---- The built-in trainers ----------------------------------------------------------

TrainerRegistry builtin_trainers() {
  TrainerRegistry r;
  r.add(reinforce_trainer_entry());
  r.add(cmaes_trainer_entry());
  r.add(sep_cmaes_trainer_entry());
  r.add(openai_es_trainer_entry());
  r.add(ars_trainer_entry());
  r.add(snes_trainer_entry());
  r.add(nlopt_trainer_entry());
  return r;
}

}  // namespace salsa
