// Tabular input and output of the result files (episodes.csv, traces.csv,
// curve.csv, DESIGN.md): a small CSV reader with error messages that name the
// file, the line and the column, and the one CSV writer every command uses
// (full double precision, empty field = not applicable, written to NAME.tmp
// and renamed on commit()).
//
// Format read and written: one record per line ('\n' or "\r\n"), fields
// separated by ',', the first line is the header. A field may be quoted as
// pandas does ("a,b", "say ""hi""", and "" for an empty field of a one-column
// file); a quoted field cannot span lines. Blank lines after the header are
// skipped (as pandas does). An empty field means "not applicable".
#pragma once

#include <concepts>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "salsa/core/atomic_file.hpp"

namespace salsa {

// A CSV file held in memory: the header names and, per column, the raw fields.
// Every accessor that fails throws std::runtime_error naming the source (the
// file path), the line and the column.
class CsvTable {
 public:
  // Reads and parses the file at `path`. Throws std::runtime_error when the
  // file is missing or unreadable, or on any parse error of `parse`.
  static CsvTable read(const std::filesystem::path& path);

  // Parses CSV text; `source` names it in error messages (usually the path).
  // Throws std::runtime_error on an empty text or header, a duplicate column
  // name, a malformed quoted field, or a row whose field count differs from
  // the header's.
  static CsvTable parse(std::string_view text, const std::string& source);

  // The file path or name given to read()/parse().
  const std::string& source() const { return source_; }

  // The header names, in file order.
  const std::vector<std::string>& columns() const { return columns_; }

  // Number of data rows (the header and blank lines excluded).
  std::size_t row_count() const { return row_lines_.size(); }

  // 1-based line number in the source of data row `row` (0-based).
  std::size_t line_of_row(std::size_t row) const { return row_lines_.at(row); }

  // True when the header has a column of this name.
  bool has_column(std::string_view name) const;

  // The raw fields of a column, one per row ("" = not applicable). Throws
  // std::runtime_error listing the existing columns when there is none of that name.
  const std::vector<std::string>& column(std::string_view name) const;

  // The column parsed as numbers: an empty field gives std::nullopt (not
  // applicable); any other field must be a whole finite decimal number
  // (std::from_chars syntax, e.g. "-1.5e-3"; an optional leading '+';
  // "nan", "inf" and surrounding spaces are rejected). Throws
  // std::runtime_error naming the file, line, column and value otherwise.
  std::vector<std::optional<double>> numeric_column(std::string_view name) const;

 private:
  // Index of the column; throws the "no column" error.
  std::size_t index_of(std::string_view name) const;

  std::string source_;                           // path or name, for messages
  std::vector<std::string> columns_;             // header names (unique)
  std::vector<std::vector<std::string>> cells_;  // cells_[column][row], unquoted
  std::vector<std::size_t> row_lines_;           // 1-based source line of each row
};

// One field of a CSV row: text, an integer, a double, or empty (not applicable).
// Doubles are written as the shortest text that reads back to the same double
// (std::to_chars); a non-finite double is refused by CsvWriter::write_row.
class CsvField {
 public:
  CsvField() = default;                                   // empty: not applicable
  CsvField(std::nullopt_t) {}                             // empty: not applicable
  CsvField(double value);                                 // shortest round-trip text
  CsvField(std::optional<double> value);                  // nullopt: empty
  CsvField(std::string text) : text_(std::move(text)) {}  // written as is (quoted if needed)
  CsvField(std::string_view text) : text_(text) {}
  CsvField(const char* text) : text_(text) {}
  template <std::integral T>
  requires(!std::same_as<T, bool>) CsvField(T value) : text_(std::to_string(value)) {}
  CsvField(bool) = delete;  // write 0/1 or a name explicitly

  // The unquoted text ("" when not applicable).
  const std::string& text() const { return text_; }

  // False when built from a NaN or infinite double.
  bool is_finite() const { return finite_; }

 private:
  std::string text_;    // unquoted text
  bool finite_ = true;  // false: built from a non-finite double (text_ holds its spelling)
};

// Writes a CSV file to `path`.tmp and renames it to `path` on commit(), so a
// failed run never leaves a half-written `path` (an existing `path` stays as it
// was until commit()). Not copyable; one writer per file.
class CsvWriter {
 public:
  // Creates `path`.tmp and writes the header. Throws std::invalid_argument on
  // an empty, duplicate or multi-line column name, std::runtime_error when the
  // temporary file cannot be created (e.g. the directory does not exist).
  CsvWriter(std::filesystem::path path, std::vector<std::string> columns);

  // Without commit(): closes and deletes `path`.tmp; `path` is not touched.
  ~CsvWriter() = default;

  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  // Appends one row. Throws std::invalid_argument (naming the file, the row
  // and the column) when the field count differs from the header's, a double
  // is NaN or infinite (use std::nullopt for "not applicable"), or a text
  // contains a line break; std::logic_error after commit().
  void write_row(const std::vector<CsvField>& fields);

  // Flushes and closes `path`.tmp and renames it to `path`. Throws
  // std::runtime_error (and deletes the temporary) when writing or renaming
  // failed; std::logic_error when called twice.
  void commit();

  // The final path (without .tmp).
  const std::filesystem::path& path() const { return file_.path(); }

  // Data rows written so far.
  std::size_t rows_written() const { return rows_; }

 private:
  // Appends one field to `line`, quoted when it holds ',' or '"'.
  void append_field(std::string& line, const std::string& text) const;

  std::vector<std::string> columns_;  // header names (checked before file_ opens)
  AtomicFile file_;                   // path.tmp until commit()
  std::size_t rows_ = 0;              // data rows written
};

}  // namespace salsa
