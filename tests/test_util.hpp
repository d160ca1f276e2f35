// Small helpers shared by the unit tests of several layers.
#pragma once

#include <stdexcept>
#include <string>

namespace salsa::test {

// The message of the std::invalid_argument that f throws ("" if none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace salsa::test
