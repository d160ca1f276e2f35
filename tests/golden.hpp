// Loads tests/data/cei_golden.json (the reference golden vectors, README beside
// it) from the source tree and compares with its tolerances.
#pragma once

#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace salsa::test {

// The golden file, loaded once per test executable; a missing file fails loudly.
inline const nlohmann::json& golden() {
  static const nlohmann::json data = [] {
    const std::string path = std::string(SALSA_TEST_DATA_DIR) + "/cei_golden.json";
    std::ifstream in(path);
    if (!in) FAIL("golden file missing: " << path << " (it is part of the repository: tests/data/)");
    return nlohmann::json::parse(in);
  }();
  return data;
}

// The cases of one group; fails when the group is absent or empty.
inline const nlohmann::json& golden_cases(const std::string& group) {
  const auto& cases = golden().at("cases").at(group);
  REQUIRE(cases.size() > 0);
  return cases;
}

// |a - b| <= abs + rel * |b|, as the reference README prescribes.
inline bool near(double actual, double expected, double rel, double abs) {
  return std::abs(actual - expected) <= abs + rel * std::abs(expected);
}

}  // namespace salsa::test

// Checks one number against the golden value, naming the case and the field.
#define CHECK_GOLDEN(actual, expected, rel, abs, what)               \
  do {                                                               \
    const double salsa_a = (actual);                                 \
    const double salsa_e = (expected);                               \
    INFO(what << ": actual " << salsa_a << " expected " << salsa_e); \
    CHECK(::salsa::test::near(salsa_a, salsa_e, (rel), (abs)));      \
  } while (0)
