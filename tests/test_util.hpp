// Small helpers shared by the unit tests of several layers.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>

#include "salsa/world/body.hpp"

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

// The whole file as a string ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A body at (x, y), at rest, heading 0.
inline Body body_at(double x, double y) {
  Body b;
  b.x = x;
  b.y = y;
  return b;
}

}  // namespace salsa::test
