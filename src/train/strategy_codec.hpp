// The byte codec of the built-in strategies' write_state/read_state (private to
// src/train): numbers as their raw little-endian bytes (a resume is bit-exact),
// structs field by field, length-prefixed strings, Eigen matrices with their
// shape, the generator's text state, and the header every strategy state starts
// with (magic, format version, name, dimension, options fingerprint).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <istream>
#include <ostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "salsa/train/search_strategy.hpp"

namespace salsa::search_detail {

// ---- binary state streams: raw bytes of doubles, so a resume is bit-exact ----

// Writes one number (or enum) as its raw bytes; structs go field by field.
template <typename T>
void put(std::ostream& out, const T& v) {
  static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>, "write structs field by field");
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
// Reads one number (or enum); throws on a truncated stream.
template <typename T>
T get(std::istream& in, const char* field) {
  static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>, "read structs field by field");
  T v{};
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!in) throw std::runtime_error(std::string("search state truncated while reading ") + field);
  return v;
}
// Writes a length-prefixed string.
inline void put_string(std::ostream& out, const std::string& s) {
  put<std::uint64_t>(out, s.size());
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}
// Reads a length-prefixed string (at most 1 GiB).
inline std::string get_string(std::istream& in, const char* field) {
  const auto size = get<std::uint64_t>(in, field);
  if (size > (std::uint64_t{1} << 30))
    throw std::runtime_error(std::string("search state corrupt: implausible length of ") + field);
  std::string s(size, '\0');
  in.read(s.data(), static_cast<std::streamsize>(size));
  if (!in) throw std::runtime_error(std::string("search state truncated while reading ") + field);
  return s;
}
// Writes a dense matrix or vector with its shape.
template <typename Derived>
void put_matrix(std::ostream& out, const Eigen::PlainObjectBase<Derived>& m) {
  put<std::int64_t>(out, m.rows());
  put<std::int64_t>(out, m.cols());
  out.write(reinterpret_cast<const char*>(m.data()), static_cast<std::streamsize>(sizeof(double) * m.size()));
}
// Reads a dense matrix or vector written by put_matrix.
template <typename M>
M get_matrix(std::istream& in, const char* field) {
  const auto rows = get<std::int64_t>(in, field);
  const auto cols = get<std::int64_t>(in, field);
  if (rows < 0 || cols < 0 || (M::ColsAtCompileTime == 1 && cols != 1) ||
      static_cast<double>(rows) * static_cast<double>(cols) > 1e10)
    throw std::runtime_error(std::string("search state corrupt: bad shape of ") + field);
  M m(rows, cols);
  in.read(reinterpret_cast<char*>(m.data()), static_cast<std::streamsize>(sizeof(double) * m.size()));
  if (!in) throw std::runtime_error(std::string("search state truncated while reading ") + field);
  return m;
}
// Writes a std::vector<double>.
inline void put_doubles(std::ostream& out, const std::vector<double>& v) {
  put<std::uint64_t>(out, v.size());
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(sizeof(double) * v.size()));
}
// Reads a std::vector<double>.
inline std::vector<double> get_doubles(std::istream& in, const char* field) {
  const auto size = get<std::uint64_t>(in, field);
  if (size > (std::uint64_t{1} << 32))
    throw std::runtime_error(std::string("search state corrupt: implausible length of ") + field);
  std::vector<double> v(size);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(sizeof(double) * size));
  if (!in) throw std::runtime_error(std::string("search state truncated while reading ") + field);
  return v;
}
// Writes a std::vector<long> as int64 values (noise-table offsets).
inline void put_longs(std::ostream& out, const std::vector<long>& v) {
  put<std::uint64_t>(out, v.size());
  for (long x : v) put<std::int64_t>(out, x);
}
// Reads a std::vector<long> written by put_longs.
inline std::vector<long> get_longs(std::istream& in, const char* field) {
  const auto size = get<std::uint64_t>(in, field);
  if (size > (std::uint64_t{1} << 32))
    throw std::runtime_error(std::string("search state corrupt: implausible length of ") + field);
  std::vector<long> v(size);
  for (long& x : v) x = static_cast<long>(get<std::int64_t>(in, field));
  return v;
}
// Writes the generator's full state (its standard text form).
inline void put_rng(std::ostream& out, const std::mt19937_64& rng) {
  std::ostringstream text;
  text << rng;
  put_string(out, text.str());
}
// Reads a generator written by put_rng.
inline std::mt19937_64 get_rng(std::istream& in) {
  std::istringstream text(get_string(in, "rng"));
  std::mt19937_64 rng;
  text >> rng;
  if (!text) throw std::runtime_error("search state corrupt: unreadable rng state");
  return rng;
}
// Writes one log row, field by field.
inline void put_log_row(std::ostream& out, const SearchLogRow& r) {
  put(out, r.generation);
  put(out, r.evaluations);
  put(out, r.best_fitness);
  put(out, r.mean_fitness);
  put(out, r.best_ever);
  put(out, r.sigma);
  put(out, r.grad_norm);
}
// Reads what put_log_row wrote.
inline SearchLogRow get_log_row(std::istream& in) {
  SearchLogRow r;
  r.generation = get<long>(in, "log row");
  r.evaluations = get<long>(in, "log row");
  r.best_fitness = get<double>(in, "log row");
  r.mean_fitness = get<double>(in, "log row");
  r.best_ever = get<double>(in, "log row");
  r.sigma = get<double>(in, "log row");
  r.grad_norm = get<double>(in, "log row");
  return r;
}
// Writes counters, best and log.
inline void put_progress(std::ostream& out, const SearchProgress& p) {
  put(out, p.evaluations);
  put(out, p.generations);
  put_matrix(out, p.best_x);
  put(out, p.best_fitness);
  put<std::uint64_t>(out, p.log.size());
  for (const SearchLogRow& r : p.log) put_log_row(out, r);
}
// Reads what put_progress wrote.
inline SearchProgress get_progress(std::istream& in) {
  SearchProgress p;
  p.evaluations = get<long>(in, "evaluations");
  p.generations = get<long>(in, "generations");
  p.best_x = get_matrix<Eigen::VectorXd>(in, "best_x");
  p.best_fitness = get<double>(in, "best_fitness");
  const auto rows = get<std::uint64_t>(in, "log size");
  if (rows > (std::uint64_t{1} << 32)) throw std::runtime_error("search state corrupt: log size");
  p.log.resize(rows);
  for (SearchLogRow& r : p.log) r = get_log_row(in);
  return p;
}

// Reads a SearchTermination written as int32; throws when out of range.
inline SearchTermination get_termination(std::istream& in, const char* field) {
  const auto v = get<std::int32_t>(in, field);
  if (v < 0 || v > static_cast<std::int32_t>(SearchTermination::solver_failure))
    throw std::runtime_error(std::string("search state corrupt: bad value of ") + field);
  return static_cast<SearchTermination>(v);
}

// Magic, format version, strategy name, dimension and options fingerprint.
inline void put_header(std::ostream& out, const std::string& name, int n, const std::string& options) {
  put_string(out, "salsa-search-state");
  put<std::int32_t>(out, 1);
  put_string(out, name);
  put<std::int64_t>(out, n);
  put_string(out, options);
}
// Checks the header against this strategy; throws std::runtime_error naming the mismatch.
inline void check_header(std::istream& in, const std::string& name, int n, const std::string& options) {
  if (get_string(in, "magic") != "salsa-search-state")
    throw std::runtime_error("not a salsa search state (bad magic); pass a buffer made by save_state()");
  const auto version = get<std::int32_t>(in, "version");
  if (version != 1)
    throw std::runtime_error("search state format version " + std::to_string(version) +
                             " is not supported (this build reads version 1)");
  const std::string saved_name = get_string(in, "name");
  if (saved_name != name)
    throw std::runtime_error("search state is of strategy '" + saved_name + "', not '" + name +
                             "'; load it into the strategy that saved it");
  const auto saved_n = get<std::int64_t>(in, "dimension");
  if (saved_n != n)
    throw std::runtime_error("search state has dimension " + std::to_string(saved_n) +
                             " but this strategy has " + std::to_string(n));
  const std::string saved_options = get_string(in, "options");
  if (saved_options != options)
    throw std::runtime_error("search state was saved with options {" + saved_options +
                             "} but this strategy has {" + options +
                             "}; construct it with the same options to resume");
}

// "name=value;" with hexfloat doubles, for option fingerprints.
inline void fingerprint(std::ostringstream& out, const char* name, double v) {
  out << name << '=' << std::hexfloat << v << std::defaultfloat << ';';
}
// Integer and string fields of option fingerprints.
template <typename T>
void fingerprint_plain(std::ostringstream& out, const char* name, const T& v) {
  out << name << '=' << v << ';';
}

}  // namespace salsa::search_detail
