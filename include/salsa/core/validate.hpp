// Ceres-style option checks: each rule names Struct::field, its value and the rule.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace salsa::detail {

// Writes "Struct::field = value: must be RULE" into *error (when given).
template <typename T>
bool option_fails(std::string* error, const char* name, const T& value, const char* rule) {
  if (error != nullptr) {
    std::ostringstream out;
    out << name << " = " << value << ": must be " << rule;
    *error = out.str();
  }
  return false;
}

}  // namespace salsa::detail

// Each macro, used inside Struct::is_valid(std::string* error), returns false
// with a message naming Struct::field when the member `field` breaks the rule.
#define SALSA_OPTION_GT(Struct, field, bound)                                                            \
  do {                                                                                                   \
    if (!(std::isfinite(static_cast<double>((field))) && (field) > (bound)))                             \
      return ::salsa::detail::option_fails(error, #Struct "::" #field, (field), "finite and > " #bound); \
  } while (0)
#define SALSA_OPTION_GE(Struct, field, bound)                                                             \
  do {                                                                                                    \
    if (!(std::isfinite(static_cast<double>((field))) && (field) >= (bound)))                             \
      return ::salsa::detail::option_fails(error, #Struct "::" #field, (field), "finite and >= " #bound); \
  } while (0)
#define SALSA_OPTION_LE(Struct, field, bound)                                                             \
  do {                                                                                                    \
    if (!(std::isfinite(static_cast<double>((field))) && (field) <= (bound)))                             \
      return ::salsa::detail::option_fails(error, #Struct "::" #field, (field), "finite and <= " #bound); \
  } while (0)
#define SALSA_OPTION_FINITE(Struct, field)                                                 \
  do {                                                                                     \
    if (!std::isfinite(static_cast<double>((field))))                                      \
      return ::salsa::detail::option_fails(error, #Struct "::" #field, (field), "finite"); \
  } while (0)
