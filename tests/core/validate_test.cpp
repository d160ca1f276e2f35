#include "salsa/core/validate.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

namespace {

// An options struct with one field per macro, as the layers use them.
struct Probe {
  double gt = 1.0;      // must be > 0
  int ge = 0;           // must be >= 0
  double le = 0.5;      // must be <= 1
  double finite = 0.0;  // must be finite
  // True when every rule holds; else *error names the first broken one.
  bool is_valid(std::string* error) const {
    SALSA_OPTION_GT(Probe, gt, 0.0);
    SALSA_OPTION_GE(Probe, ge, 0);
    SALSA_OPTION_LE(Probe, le, 1.0);
    SALSA_OPTION_FINITE(Probe, finite);
    return true;
  }
};

// The message of p.is_valid ("" when valid).
std::string error_of(const Probe& p) {
  std::string e;
  return p.is_valid(&e) ? "" : e;
}

}  // namespace

TEST_CASE("the option macros pass valid values and name Struct::field, value and rule") {
  CHECK(error_of(Probe{}).empty());
  CHECK(Probe{}.is_valid(nullptr));
  Probe p;
  p.gt = 0.0;
  CHECK(error_of(p) == "Probe::gt = 0: must be finite and > 0.0");
  CHECK_FALSE(p.is_valid(nullptr));  // a null error pointer is allowed
  p = Probe{};
  p.ge = -3;
  CHECK(error_of(p) == "Probe::ge = -3: must be finite and >= 0");
  p = Probe{};
  p.le = 1.5;
  CHECK(error_of(p) == "Probe::le = 1.5: must be finite and <= 1.0");
  p = Probe{};
  p.finite = INFINITY;
  CHECK(error_of(p) == "Probe::finite = inf: must be finite");
}

TEST_CASE("the bound macros refuse NaN and infinities") {
  Probe p;
  p.gt = NAN;
  CHECK(error_of(p) == "Probe::gt = nan: must be finite and > 0.0");
  p = Probe{};
  p.le = -INFINITY;
  CHECK(error_of(p) == "Probe::le = -inf: must be finite and <= 1.0");
}
