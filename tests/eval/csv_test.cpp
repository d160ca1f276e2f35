#include "salsa/eval/csv.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_util.hpp"

using namespace salsa;
namespace fs = std::filesystem;

namespace {

// A fresh, empty folder for one test under the build's test_tmp.
fs::path fresh_dir(const std::string& name) { return test::fresh_dir("eval_csv/" + name); }

// Writes `text` to `path` byte for byte.
void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

using test::read_text;

// The message of the std::runtime_error that `f` throws ("" if none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// Bit pattern of a double, so -0.0 and 0.0 differ.
std::uint64_t bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

}  // namespace

TEST_CASE("CsvTable parses header, rows, empty fields and numbers") {
  const CsvTable t = CsvTable::parse(
      "episode,robot,min_distance,threshold_1\n"
      "0,social-forces,1.25,\n"
      "1,policy,-3e-2,0.65\n",
      "episodes.csv");
  CHECK(t.source() == "episodes.csv");
  CHECK(t.columns() == std::vector<std::string>{"episode", "robot", "min_distance", "threshold_1"});
  CHECK(t.row_count() == 2);
  CHECK(t.has_column("robot"));
  CHECK_FALSE(t.has_column("Robot"));
  CHECK(t.column("robot") == std::vector<std::string>{"social-forces", "policy"});
  CHECK(t.column("threshold_1") == std::vector<std::string>{"", "0.65"});
  const auto d = t.numeric_column("min_distance");
  REQUIRE(d.size() == 2);
  CHECK(*d[0] == 1.25);
  CHECK(*d[1] == -0.03);
  const auto th = t.numeric_column("threshold_1");
  CHECK_FALSE(th[0].has_value());
  CHECK(*th[1] == 0.65);
  CHECK(t.line_of_row(0) == 2);
  CHECK(t.line_of_row(1) == 3);
}

TEST_CASE("CsvTable reads what pandas writes: index column, CRLF, BOM, quotes, blank lines") {
  // pandas.DataFrame.to_csv with the index: the first header name is empty;
  // a one-column NaN is written as "" and a text with a comma is quoted.
  const CsvTable t = CsvTable::parse(
      "\xEF\xBB\xBF,name,value\r\n"
      "0,\"a,b\",1\r\n"
      "\r\n"
      "1,\"say \"\"hi\"\"\",\"\"\r\n"
      "2,plain,+2.5",  // no final newline
      "frame.csv");
  CHECK(t.columns() == std::vector<std::string>{"", "name", "value"});
  CHECK(t.row_count() == 3);
  CHECK(t.column("name") == std::vector<std::string>{"a,b", "say \"hi\"", "plain"});
  const auto v = t.numeric_column("value");
  CHECK(*v[0] == 1.0);
  CHECK_FALSE(v[1].has_value());
  CHECK(*v[2] == 2.5);
  CHECK(t.line_of_row(1) == 4);  // the blank line 3 is skipped but counted
  CHECK(t.line_of_row(2) == 5);

  const CsvTable one = CsvTable::parse("x\n1\n\"\"\n3\n", "one.csv");
  const auto x = one.numeric_column("x");
  REQUIRE(x.size() == 3);
  CHECK_FALSE(x[1].has_value());
}

TEST_CASE("CsvTable::read: a missing file names the path") {
  const fs::path dir = fresh_dir("missing");
  const fs::path path = dir / "episodes.csv";
  CHECK(error_of([&] { (void)CsvTable::read(path); }) ==
        "cannot read CSV file " + path.string() +
            ": no such file (check the path or run the command that writes it)");
  CHECK(error_of([&] { (void)CsvTable::read(dir); }) ==
        "cannot read CSV file " + dir.string() + ": it is a directory, not a file");
}

TEST_CASE("CsvTable::read reads a file and names it in errors") {
  const fs::path path = fresh_dir("read") / "curve.csv";
  write_text(path, "episodes,mean_return\n20,-1.5\n40,oops\n");
  const CsvTable t = CsvTable::read(path);
  CHECK(t.source() == path.string());
  CHECK(t.column("episodes") == std::vector<std::string>{"20", "40"});
  CHECK(error_of([&] { (void)t.numeric_column("mean_return"); }) ==
        path.string() +
            " line 3, column 'mean_return': 'oops' is not a number; expected a finite decimal "
            "number, or an empty field for not applicable");
}

TEST_CASE("CsvTable: a missing column lists the columns that exist") {
  const CsvTable t = CsvTable::parse("episode,seed,robot\n0,1,policy\n", "episodes.csv");
  const std::string expected =
      "episodes.csv line 1 (header): no column 'max_norm_risk_0'; the columns are 'episode', "
      "'seed', 'robot'";
  CHECK(error_of([&] { (void)t.column("max_norm_risk_0"); }) == expected);
  CHECK(error_of([&] { (void)t.numeric_column("max_norm_risk_0"); }) == expected);
}

TEST_CASE("CsvTable: non-numeric values name the file, line, column and value") {
  const CsvTable t = CsvTable::parse("a,b\n1,2\n3,abc\n4,nan\n5,inf\n6,1e999\n7, 8\n8,1.5x\n", "m.csv");
  CHECK(error_of([&] { (void)t.numeric_column("b"); }) ==
        "m.csv line 3, column 'b': 'abc' is not a number; expected a finite decimal number, "
        "or an empty field for not applicable");
  // Each bad spelling on its own, to check every branch of the number parser.
  auto message_for = [](const std::string& field) {
    const CsvTable one = CsvTable::parse("b\n" + field + "\n", "m.csv");
    return error_of([&] { (void)one.numeric_column("b"); });
  };
  CHECK(message_for("nan").find("line 2, column 'b': 'nan' is not a finite number") != std::string::npos);
  CHECK(message_for("-inf").find("'-inf' is not a finite number") != std::string::npos);
  CHECK(message_for("1e999").find("'1e999' is out of the range of a double") != std::string::npos);
  CHECK(message_for(" 8").find("' 8' is not a number") != std::string::npos);
  CHECK(message_for("1.5x").find("'1.5x' is not a number") != std::string::npos);
  CHECK(message_for("+").find("'+' is not a number") != std::string::npos);
  CHECK(t.numeric_column("a").size() == 7);  // column a is fine
}

TEST_CASE("CsvTable: a row with the wrong number of fields names the line") {
  CHECK(error_of([] { (void)CsvTable::parse("a,b,c\n1,2,3\n4,5\n", "e.csv"); }) ==
        "e.csv line 3: 2 field(s), but the header has 3 column(s) ('a', 'b', 'c')");
  CHECK(error_of([] { (void)CsvTable::parse("a,b\n1,2,\n", "e.csv"); }) ==
        "e.csv line 2: 3 field(s), but the header has 2 column(s) ('a', 'b')");
}

TEST_CASE("CsvTable: empty file, empty header, duplicate column, bad quotes") {
  CHECK(error_of([] { (void)CsvTable::parse("", "e.csv"); }) ==
        "e.csv: the file is empty; expected a header line naming the columns");
  CHECK(error_of([] { (void)CsvTable::parse("\na,b\n", "e.csv"); }) ==
        "e.csv line 1 (header): empty; the first line must name the columns");
  CHECK(error_of([] { (void)CsvTable::parse("a,b,a\n", "e.csv"); }) ==
        "e.csv line 1 (header): column 'a' appears twice (fields 1 and 3); column names "
        "must be unique");
  CHECK(error_of([] { (void)CsvTable::parse("a,b\n1,\"x\n", "e.csv"); }) ==
        "e.csv line 2, field 2: unterminated quoted field (a field cannot span lines)");
  CHECK(error_of([] { (void)CsvTable::parse("a,b\n\"x\"y,1\n", "e.csv"); }) ==
        "e.csv line 2, field 1: text after the closing quote of a quoted field");
}

TEST_CASE("CsvField spells doubles as shortest round-trip text, integers exactly") {
  CHECK(CsvField(0.1).text() == "0.1");
  CHECK(CsvField(3.0).text() == "3");
  CHECK(CsvField(-0.0).text() == "-0");
  CHECK(CsvField(1e-5).text() == "1e-05");
  CHECK(CsvField(12).text() == "12");
  CHECK(CsvField(std::size_t{600}).text() == "600");
  CHECK(CsvField(std::int64_t{-7}).text() == "-7");
  CHECK(CsvField(std::nullopt).text().empty());
  CHECK(CsvField(std::optional<double>{}).text().empty());
  CHECK(CsvField(std::optional<double>{2.5}).text() == "2.5");
  CHECK(CsvField("finished").text() == "finished");
  CHECK(CsvField(std::string("timeout")).text() == "timeout");
  CHECK_FALSE(CsvField(std::nan("")).is_finite());
  CHECK_FALSE(CsvField(std::optional<double>{INFINITY}).is_finite());
  CHECK(CsvField(1.0).is_finite());
}

TEST_CASE("CsvWriter round trip: every double comes back bit for bit") {
  const fs::path path = fresh_dir("roundtrip") / "episodes.csv";
  const std::vector<double> values = {0.1,
                                      1.0 / 3.0,
                                      -0.0,
                                      std::numbers::pi,
                                      5e-324,  // smallest subnormal
                                      std::numeric_limits<double>::min(),
                                      std::numeric_limits<double>::max(),
                                      -1.2345678901234567e-300,
                                      123456789012345680.0,
                                      0.7000000000000001};
  {
    CsvWriter w(path, {"episode", "robot", "value", "maybe"});
    for (std::size_t i = 0; i < values.size(); ++i) {
      const std::optional<double> maybe = i % 2 == 0 ? std::optional<double>{values[i] * 0.5} : std::nullopt;
      w.write_row({i, i == 3 ? "a,\"quoted\" name" : "social-forces", values[i], maybe});
    }
    CHECK(w.rows_written() == values.size());
    CHECK(w.path() == path);
    w.commit();
  }
  CHECK(fs::exists(path));
  CHECK_FALSE(fs::exists(path.string() + ".tmp"));
  const CsvTable t = CsvTable::read(path);
  REQUIRE(t.row_count() == values.size());
  const auto v = t.numeric_column("value");
  const auto maybe = t.numeric_column("maybe");
  const auto episode = t.numeric_column("episode");
  for (std::size_t i = 0; i < values.size(); ++i) {
    INFO("row " << i << " text " << t.column("value")[i]);
    REQUIRE(v[i].has_value());
    CHECK(bits(*v[i]) == bits(values[i]));
    CHECK(*episode[i] == static_cast<double>(i));
    if (i % 2 == 0) {
      REQUIRE(maybe[i].has_value());
      CHECK(bits(*maybe[i]) == bits(values[i] * 0.5));
    } else {
      CHECK_FALSE(maybe[i].has_value());
    }
  }
  CHECK(t.column("robot")[3] == "a,\"quoted\" name");
  CHECK(t.column("robot")[0] == "social-forces");
  const std::string text = read_text(path);
  CHECK(text.rfind("episode,robot,value,maybe\n0,social-forces,0.1,0.05\n1,social-forces,", 0) == 0);
}

TEST_CASE("CsvWriter: a one-column not-applicable row is written as \"\"") {
  const fs::path path = fresh_dir("onecol") / "x.csv";
  {
    CsvWriter w(path, {"x"});
    w.write_row({1.5});
    w.write_row({std::nullopt});
    w.write_row({2});
    w.commit();
  }
  CHECK(read_text(path) == "x\n1.5\n\"\"\n2\n");
  const auto x = CsvTable::read(path).numeric_column("x");
  REQUIRE(x.size() == 3);
  CHECK_FALSE(x[1].has_value());
}

TEST_CASE("CsvWriter writes to path.tmp and renames only on commit") {
  const fs::path dir = fresh_dir("atomic");
  const fs::path path = dir / "episodes.csv";
  const fs::path tmp = dir / "episodes.csv.tmp";
  write_text(path, "old,content\n1,2\n");
  {
    CsvWriter w(path, {"a"});
    w.write_row({1});
    CHECK(fs::exists(tmp));
    CHECK(read_text(path) == "old,content\n1,2\n");  // untouched while writing
    // Leaves scope without commit(), as a run that throws would.
  }
  CHECK_FALSE(fs::exists(tmp));
  CHECK(read_text(path) == "old,content\n1,2\n");
  {
    CsvWriter w(path, {"a"});
    w.write_row({7});
    w.commit();
    CHECK_THROWS_WITH_AS(w.write_row({8}), doctest::Contains("write_row after commit()"), std::logic_error);
    CHECK_THROWS_WITH_AS(w.commit(), doctest::Contains("commit() called twice"), std::logic_error);
  }
  CHECK(read_text(path) == "a\n7\n");
  CHECK_FALSE(fs::exists(tmp));
}

TEST_CASE("CsvWriter errors name the file, the row and the column") {
  const fs::path dir = fresh_dir("errors");
  const fs::path path = dir / "e.csv";
  CsvWriter w(path, {"episode", "min_distance"});
  w.write_row({0, 1.5});
  CHECK_THROWS_WITH_AS(w.write_row({1}),
                       (path.string() + " row 2 (line 3): 1 field(s), but the header has 2 column(s) "
                                        "('episode', 'min_distance')")
                           .c_str(),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(
      w.write_row({1, std::nan("")}),
      (path.string() + " row 2 (line 3), column 'min_distance': value nan is not finite; pass "
                       "std::nullopt for not applicable")
          .c_str(),
      std::invalid_argument);
  CHECK_THROWS_WITH_AS(w.write_row({"two\nlines", 1.0}),
                       doctest::Contains("column 'episode': text contains a line break"),
                       std::invalid_argument);
  CHECK(w.rows_written() == 1);  // refused rows are not written
  w.commit();
  CHECK(read_text(path) == "episode,min_distance\n0,1.5\n");

  CHECK_THROWS_WITH_AS(CsvWriter(dir / "b.csv", {"a", "a"}), doctest::Contains("column 'a' appears twice"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(CsvWriter(dir / "b.csv", {"a", "x,y"}),
                       doctest::Contains("column 2 name 'x,y' must be non-empty"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(CsvWriter(dir / "b.csv", {}), doctest::Contains("no columns given"),
                       std::invalid_argument);
  const fs::path nowhere = dir / "no_such_dir" / "c.csv";
  const std::string cannot = "cannot write '" + nowhere.string() + ".tmp'";
  CHECK_THROWS_WITH_AS(CsvWriter(nowhere, {"a"}), doctest::Contains(cannot.c_str()), std::runtime_error);
  CHECK_FALSE(fs::exists(dir / "b.csv.tmp"));
}
