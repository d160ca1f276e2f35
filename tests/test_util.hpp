// Small helpers shared by the unit tests of several layers.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>

namespace salsa::test {

// The message of the exception of type E that f throws ("" if none).
template <typename E, typename F>
std::string message_of(F&& f) {
  try {
    std::forward<F>(f)();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

// The message of the std::invalid_argument that f throws ("" if none).
template <typename F>
std::string error_of(F&& f) {
  return message_of<std::invalid_argument>(std::forward<F>(f));
}

// The message of options.is_valid ("" when the options are valid).
template <typename Options>
std::string validation_error(const Options& options) {
  std::string error;
  return options.is_valid(&error) ? std::string() : error;
}

// A fresh, empty folder SALSA_TEST_TMP/name for one test's files.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(SALSA_TEST_TMP) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace salsa::test
