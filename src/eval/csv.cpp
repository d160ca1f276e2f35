#include "salsa/eval/csv.hpp"

#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace salsa {

namespace {

// "a, b, c": the names joined for messages.
std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) {
    if (!out.empty()) out += ", ";
    out += "'" + n + "'";
  }
  return out;
}

// The prefix "SOURCE line N" of every located message.
std::string located(const std::string& source, std::size_t line) {
  return source + " line " + std::to_string(line);
}

// Splits one line into unquoted fields; throws std::runtime_error on a malformed quote.
std::vector<std::string> split_fields(std::string_view line, const std::string& source, std::size_t line_no) {
  std::vector<std::string> fields;
  std::size_t pos = 0;
  while (true) {
    std::string field;
    if (pos < line.size() && line[pos] == '"') {
      ++pos;
      while (true) {
        if (pos >= line.size())
          throw std::runtime_error(located(source, line_no) + ", field " + std::to_string(fields.size() + 1) +
                                   ": unterminated quoted field (a field cannot span lines)");
        if (line[pos] == '"') {
          if (pos + 1 < line.size() && line[pos + 1] == '"') {
            field += '"';
            pos += 2;
            continue;
          }
          ++pos;
          break;
        }
        field += line[pos++];
      }
      if (pos < line.size() && line[pos] != ',')
        throw std::runtime_error(located(source, line_no) + ", field " + std::to_string(fields.size() + 1) +
                                 ": text after the closing quote of a quoted field");
    } else {
      const std::size_t end = std::min(line.find(',', pos), line.size());
      field.assign(line.substr(pos, end - pos));
      pos = end;
    }
    fields.push_back(std::move(field));
    if (pos >= line.size()) return fields;
    ++pos;  // the comma
  }
}

// Throws when a header name appears twice, naming both positions.
void check_unique_columns(const std::vector<std::string>& columns, const std::string& source) {
  for (std::size_t a = 0; a < columns.size(); ++a) {
    for (std::size_t b = a + 1; b < columns.size(); ++b) {
      if (columns[a] == columns[b])
        throw std::runtime_error(located(source, 1) + " (header): column '" + columns[a] +
                                 "' appears twice (fields " + std::to_string(a + 1) + " and " +
                                 std::to_string(b + 1) + "); column names must be unique");
    }
  }
}

// Parses a whole field as a finite double; nullopt with `why` set when it is not one.
std::optional<double> parse_number(const std::string& field, std::string& why) {
  const char* first = field.data();
  const char* last = field.data() + field.size();
  if (first != last && *first == '+') ++first;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec == std::errc::result_out_of_range) {
    why = "is out of the range of a double";
    return std::nullopt;
  }
  if (ec != std::errc() || ptr != last || first == last) {
    why = "is not a number";
    return std::nullopt;
  }
  if (!std::isfinite(value)) {
    why = "is not a finite number";
    return std::nullopt;
  }
  return value;
}

// Reads a whole file into a string; throws std::runtime_error naming the path.
std::string read_file_text(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw std::runtime_error("cannot read CSV file " + path.string() +
                             ": no such file (check the path or run the command that writes it)");
  if (std::filesystem::is_directory(path, ec))
    throw std::runtime_error("cannot read CSV file " + path.string() + ": it is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read CSV file " + path.string() + ": " + std::strerror(errno));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error("cannot read CSV file " + path.string() + ": read error");
  return text;
}

}  // namespace

CsvTable CsvTable::read(const std::filesystem::path& path) {
  return parse(read_file_text(path), path.string());
}

CsvTable CsvTable::parse(std::string_view text, const std::string& source) {
  CsvTable t;
  t.source_ = source;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte order mark
  if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos)
    throw std::runtime_error(source + ": a binary file (a NUL byte at offset " + std::to_string(nul) +
                             "), not CSV text; give the episodes.csv a salsa command wrote");
  std::size_t line_no = 0;
  bool have_header = false;
  while (!text.empty()) {
    const std::size_t end = std::min(text.find('\n'), text.size());
    std::string_view line = text.substr(0, end);
    text.remove_prefix(std::min(end + 1, text.size()));
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!have_header) {
      if (line.empty())
        throw std::runtime_error(located(source, line_no) +
                                 " (header): empty; the first line must name the columns");
      t.columns_ = split_fields(line, source, line_no);
      check_unique_columns(t.columns_, source);
      t.cells_.resize(t.columns_.size());
      have_header = true;
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> fields = split_fields(line, source, line_no);
    if (fields.size() != t.columns_.size())
      throw std::runtime_error(located(source, line_no) + ": " + std::to_string(fields.size()) +
                               " field(s), but the header has " + std::to_string(t.columns_.size()) +
                               " column(s) (" + join_names(t.columns_) + ")");
    for (std::size_t c = 0; c < fields.size(); ++c) t.cells_[c].push_back(std::move(fields[c]));
    t.row_lines_.push_back(line_no);
  }
  if (!have_header)
    throw std::runtime_error(source + ": the file is empty; expected a header line naming the columns");
  return t;
}

bool CsvTable::has_column(std::string_view name) const {
  for (const std::string& c : columns_)
    if (c == name) return true;
  return false;
}

std::size_t CsvTable::index_of(std::string_view name) const {
  for (std::size_t c = 0; c < columns_.size(); ++c)
    if (columns_[c] == name) return c;
  throw std::runtime_error(located(source_, 1) + " (header): no column '" + std::string(name) +
                           "'; the columns are " + join_names(columns_));
}

const std::vector<std::string>& CsvTable::column(std::string_view name) const {
  return cells_[index_of(name)];
}

std::vector<std::optional<double>> CsvTable::numeric_column(std::string_view name) const {
  const std::vector<std::string>& raw = cells_[index_of(name)];
  std::vector<std::optional<double>> out;
  out.reserve(raw.size());
  std::string why;
  for (std::size_t r = 0; r < raw.size(); ++r) {
    if (raw[r].empty()) {
      out.emplace_back(std::nullopt);
      continue;
    }
    const std::optional<double> v = parse_number(raw[r], why);
    if (!v)
      throw std::runtime_error(located(source_, row_lines_[r]) + ", column '" + std::string(name) + "': '" +
                               raw[r] + "' " + why +
                               "; expected a finite decimal number, or an empty field for "
                               "not applicable");
    out.push_back(v);
  }
  return out;
}

CsvField::CsvField(double value) {
  if (!std::isfinite(value)) {
    finite_ = false;
    text_ = std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
    return;
  }
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value);
  text_.assign(buf, ec == std::errc() ? ptr : buf);
}

CsvField::CsvField(std::optional<double> value) {
  if (value) *this = CsvField(*value);
}

namespace {

// The columns, unless one is empty, repeated or holds ',', '"' or a line break.
std::vector<std::string> checked_columns(const std::filesystem::path& path,
                                         std::vector<std::string> columns) {
  if (columns.empty()) throw std::invalid_argument("CsvWriter for " + path.string() + ": no columns given");
  for (std::size_t a = 0; a < columns.size(); ++a) {
    const std::string& name = columns[a];
    if (name.empty() || name.find_first_of(",\"\r\n") != std::string::npos)
      throw std::invalid_argument("CsvWriter for " + path.string() + ": column " + std::to_string(a + 1) +
                                  " name '" + name + "' must be non-empty without ',', '\"' or line breaks");
    for (std::size_t b = a + 1; b < columns.size(); ++b)
      if (columns[b] == name)
        throw std::invalid_argument("CsvWriter for " + path.string() + ": column '" + name +
                                    "' appears twice; column names must be unique");
  }
  return columns;
}

}  // namespace

CsvWriter::CsvWriter(std::filesystem::path path, std::vector<std::string> columns)
    : columns_(checked_columns(path, std::move(columns))), file_(std::move(path)) {
  std::string header;
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    if (c > 0) header += ',';
    header += columns_[c];
  }
  file_.stream() << header << '\n';
}

void CsvWriter::append_field(std::string& line, const std::string& text) const {
  if (text.find_first_of(",\"") == std::string::npos) {
    line += text;
    return;
  }
  line += '"';
  for (char ch : text) {
    if (ch == '"') line += '"';
    line += ch;
  }
  line += '"';
}

void CsvWriter::write_row(const std::vector<CsvField>& fields) {
  if (file_.committed())
    throw std::logic_error("CsvWriter for " + path().string() + ": write_row after commit()");
  const std::string where =
      path().string() + " row " + std::to_string(rows_ + 1) + " (line " + std::to_string(rows_ + 2) + ")";
  if (fields.size() != columns_.size())
    throw std::invalid_argument(where + ": " + std::to_string(fields.size()) +
                                " field(s), but the header has " + std::to_string(columns_.size()) +
                                " column(s) (" + join_names(columns_) + ")");
  std::string line;
  for (std::size_t c = 0; c < fields.size(); ++c) {
    const CsvField& f = fields[c];
    if (!f.is_finite())
      throw std::invalid_argument(where + ", column '" + columns_[c] + "': value " + f.text() +
                                  " is not finite; pass std::nullopt for not applicable");
    if (f.text().find_first_of("\r\n") != std::string::npos)
      throw std::invalid_argument(where + ", column '" + columns_[c] +
                                  "': text contains a line break, which CSV rows cannot hold");
    if (c > 0) line += ',';
    append_field(line, f.text());
  }
  if (columns_.size() == 1 && line.empty()) line = "\"\"";  // pandas' spelling: not a blank line
  line += '\n';
  file_.stream() << line;
  ++rows_;
}

void CsvWriter::commit() {
  if (file_.committed())
    throw std::logic_error("CsvWriter for " + path().string() + ": commit() called twice");
  file_.commit();
}

}  // namespace salsa
