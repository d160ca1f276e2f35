#include "salsa/core/atomic_file.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

using namespace salsa;
namespace fs = std::filesystem;

namespace {

// A fresh, empty folder under the build's test_tmp/core.
fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(SALSA_TEST_TMP) / "core" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The whole file as text.
std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("write_file_atomically writes the bytes and leaves no temporary") {
  const fs::path dir = fresh_dir("write");
  write_file_atomically(dir / "a.txt", [](std::ostream& out) { out << "one\ntwo\n"; });
  CHECK(read_text(dir / "a.txt") == "one\ntwo\n");
  CHECK_FALSE(fs::exists(dir / "a.txt.tmp"));
  write_file_atomically(dir / "a.txt", [](std::ostream& out) { out << "new"; });
  CHECK(read_text(dir / "a.txt") == "new");
}

TEST_CASE("a throwing writer leaves the old file and no temporary") {
  const fs::path dir = fresh_dir("throw");
  write_file_atomically(dir / "a.txt", [](std::ostream& out) { out << "old"; });
  CHECK_THROWS_WITH_AS(write_file_atomically(dir / "a.txt",
                                             [](std::ostream& out) {
                                               out << "partial";
                                               throw std::runtime_error("simulated failure");
                                             }),
                       "simulated failure", std::runtime_error);
  CHECK(read_text(dir / "a.txt") == "old");
  CHECK_FALSE(fs::exists(dir / "a.txt.tmp"));
}

TEST_CASE("a missing folder gives an error naming the path and leaves nothing") {
  const fs::path dir = fresh_dir("missing");
  const fs::path path = dir / "no" / "such" / "a.txt";
  const std::string message =
      "cannot write '" + path.string() + ".tmp': No such file or directory (does the folder exist?)";
  CHECK_THROWS_WITH_AS(write_file_atomically(path, [](std::ostream& out) { out << "x"; }), message.c_str(),
                       std::runtime_error);
  CHECK_THROWS_WITH_AS(AtomicFile{path}, message.c_str(), std::runtime_error);
  CHECK(fs::is_empty(dir));
}

TEST_CASE("AtomicFile renames only on commit and removes the temporary otherwise") {
  const fs::path dir = fresh_dir("commit");
  const fs::path path = dir / "f.bin";
  write_file_atomically(path, [](std::ostream& out) { out << "before"; });
  {
    AtomicFile f(path);
    CHECK(f.path() == path);
    CHECK(f.tmp_path() == dir / "f.bin.tmp");
    f.stream() << "after";
    CHECK(fs::exists(f.tmp_path()));
    CHECK(read_text(path) == "before");  // untouched while writing
  }                                      // leaves scope without commit(), as a failing run would
  CHECK_FALSE(fs::exists(dir / "f.bin.tmp"));
  CHECK(read_text(path) == "before");
  AtomicFile f(path);
  f.stream() << "after";
  CHECK_FALSE(f.committed());
  f.commit();
  CHECK(f.committed());
  CHECK(read_text(path) == "after");
  CHECK_FALSE(fs::exists(dir / "f.bin.tmp"));
  CHECK_THROWS_WITH_AS(f.commit(), doctest::Contains("commit() called twice"), std::logic_error);
}

TEST_CASE("a failed rename names both paths and removes the temporary") {
  const fs::path dir = fresh_dir("rename");
  const fs::path path = dir / "target";
  fs::create_directories(path / "occupied");  // a non-empty folder cannot be replaced by a file
  AtomicFile f(path);
  f.stream() << "x";
  CHECK_THROWS_WITH_AS(
      f.commit(),
      doctest::Contains(("cannot rename '" + path.string() + ".tmp' to '" + path.string() + "'").c_str()),
      std::runtime_error);
  CHECK_FALSE(fs::exists(dir / "target.tmp"));
  CHECK(fs::is_directory(path));
}

TEST_CASE("open_for_reading names a missing file") {
  const fs::path dir = fresh_dir("read");
  CHECK_THROWS_WITH_AS(
      open_for_reading(dir / "none.bin"),
      ("cannot open '" + (dir / "none.bin").string() + "': No such file or directory").c_str(),
      std::runtime_error);
  write_file_atomically(dir / "x.bin", [](std::ostream& out) { out << "abc"; });
  std::ifstream in = open_for_reading(dir / "x.bin");
  std::string s;
  in >> s;
  CHECK(s == "abc");
}
