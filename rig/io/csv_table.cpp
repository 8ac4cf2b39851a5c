#include "rig/io/csv_table.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

namespace rig::io {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string> split(std::string_view line, char delimiter) {
  std::vector<std::string> cells;
  if (delimiter == ' ') {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && is_blank(line[i])) ++i;
      const std::size_t start = i;
      while (i < line.size() && !is_blank(line[i])) ++i;
      if (i > start) cells.emplace_back(line.substr(start, i - start));
    }
    return cells;
  }
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(delimiter, start);
    cells.emplace_back(trim(
        line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start)));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return cells;
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

CsvError error_at(const std::string& source, std::size_t line, std::size_t column,
                  std::string message, ErrorKind kind = ErrorKind::kInvalidInput) {
  return CsvError{kind, source, line, column, std::move(message)};
}

}  // namespace

std::string CsvError::to_string() const {
  std::ostringstream os;
  os << (source.empty() ? "<input>" : source) << ": ";
  if (line != 0) os << "line " << line << (column != 0 ? ", " : ": ");
  if (column != 0) os << "column " << column << ": ";
  os << message;
  return os.str();
}

std::string quote_cell(std::string_view cell) {
  constexpr std::size_t kShown = 32;
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict, PR 105329) on "'" + std::string.
  std::string out(1, '\'');
  out.append(cell.substr(0, kShown));
  if (cell.size() <= kShown) return out.append(1, '\'');
  return out.append("...' (").append(std::to_string(cell.size())).append(" characters)");
}

std::optional<double> parse_number(std::string_view cell) {
  if (cell.empty()) return std::nullopt;
  // from_chars rejects a leading '+', which spreadsheets do write.
  if (cell.front() == '+' && cell.size() > 1 && cell[1] != '-' && cell[1] != '+')
    cell.remove_prefix(1);
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (ec != std::errc() || ptr != cell.data() + cell.size()) return std::nullopt;
  return value;
}

std::string CsvTable::column_name(std::size_t col) const {
  if (col < header_.size() && !header_[col].empty()) return "'" + header_[col] + "'";
  return "column " + std::to_string(col + 1);
}

CsvResult<std::size_t> CsvTable::find_column(std::string_view name_or_index) const {
  const std::string_view wanted = trim(name_or_index);
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == wanted) return i;
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (iequals(header_[i], wanted)) return i;
  const bool all_digits = !wanted.empty() && std::all_of(wanted.begin(), wanted.end(), [](char c) {
    return c >= '0' && c <= '9';
  });
  if (all_digits) {
    std::size_t index = 0;
    const auto [ptr, ec] = std::from_chars(wanted.data(), wanted.data() + wanted.size(), index);
    if (ec == std::errc() && index >= 1) {
      std::size_t width = header_.size();
      for (const Row& r : rows_) width = std::max(width, r.cells.size());
      if (index <= width) return index - 1;
      return error_at(source_, 0, 0,
                      "column " + std::string(wanted) + " requested but the widest row has " +
                          std::to_string(width) + " column(s)");
    }
    return error_at(source_, 0, 0, "column indices start at 1, got '" + std::string(wanted) + "'");
  }
  if (!has_header())
    return error_at(source_, 0, 0,
                    "no column named '" + std::string(wanted) +
                        "': the file has no header row; give a 1-based index");
  std::string names;
  for (const std::string& h : header_) names += (names.empty() ? "" : ", ") + h;
  return error_at(source_, header_line_, 0,
                  "no column named '" + std::string(wanted) + "' (header: " + names + ")");
}

CsvResult<std::vector<double>> CsvTable::numeric_column(std::size_t col,
                                                        NonFinite non_finite) const {
  std::vector<double> values;
  values.reserve(rows_.size());
  for (const Row& r : rows_) {
    if (col >= r.cells.size())
      return error_at(source_, r.line, col + 1,
                      "missing cell for " + column_name(col) + " (the row has " +
                          std::to_string(r.cells.size()) + " cell(s))");
    const std::string& cell = r.cells[col];
    const std::optional<double> v = parse_number(cell);
    if (!v)
      return error_at(source_, r.line, col + 1,
                      quote_cell(cell) + " in " + column_name(col) + " is not a number");
    if (non_finite == NonFinite::kReject && !std::isfinite(*v))
      return error_at(source_, r.line, col + 1,
                      quote_cell(cell) + " in " + column_name(col) + " is not a finite number");
    values.push_back(*v);
  }
  return values;
}

CsvResult<CsvTable> parse_csv(std::string_view text, std::string source,
                              const CsvOptions& options) {
  CsvTable table;
  table.source_ = std::move(source);
  if (text.starts_with("\xEF\xBB\xBF"))
    text.remove_prefix(3);  // UTF-8 byte-order mark (spreadsheet exports)
  bool first = true;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = text.find('\n', pos);
    const std::string_view raw =
        text.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos);
    pos = (end == std::string_view::npos) ? text.size() + 1 : end + 1;
    ++line_no;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    std::vector<std::string> cells = split(line, options.delimiter);
    if (first) {
      first = false;
      bool header = options.header == HeaderMode::kPresent;
      if (options.header == HeaderMode::kAuto)
        header = std::any_of(cells.begin(), cells.end(),
                             [](const std::string& c) { return !parse_number(c); });
      if (header) {
        table.header_ = std::move(cells);
        table.header_line_ = line_no;
        continue;
      }
    }
    table.rows_.push_back({line_no, std::move(cells)});
  }
  return table;
}

CsvResult<CsvTable> read_csv(const std::filesystem::path& file, const CsvOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    return error_at(file.string(), 0, 0, "no such file", ErrorKind::kSystemFailure);
  if (std::filesystem::is_directory(file, ec))
    return error_at(file.string(), 0, 0, "is a directory, not a file", ErrorKind::kSystemFailure);
  std::ifstream in(file, std::ios::binary);
  if (!in)
    return error_at(file.string(), 0, 0, "cannot open for reading", ErrorKind::kSystemFailure);
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) return error_at(file.string(), 0, 0, "read error", ErrorKind::kSystemFailure);
  return parse_csv(content.str(), file.string(), options);
}

}  // namespace rig::io
