#include "rig/io/csv_table.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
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

void split(std::string_view line, char delimiter, std::vector<std::string_view>& cells) {
  cells.clear();
  if (delimiter == ' ') {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && is_blank(line[i])) ++i;
      const std::size_t start = i;
      while (i < line.size() && !is_blank(line[i])) ++i;
      if (i > start) cells.push_back(line.substr(start, i - start));
    }
    return;
  }
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(delimiter, start);
    cells.push_back(trim(
        line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start)));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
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

namespace {
/// Length of the well-formed UTF-8 sequence at the start of `s`, 0 when it is not one.
std::size_t utf8_sequence_length(std::string_view s) {
  const auto b = static_cast<unsigned char>(s[0]);
  const std::size_t n = b >= 0xF0 && b <= 0xF4 ? 4 : b >= 0xE0 ? 3 : b >= 0xC2 && b < 0xE0 ? 2 : 0;
  if (n == 0 || s.size() < n) return 0;
  for (std::size_t i = 1; i < n; ++i)
    if ((static_cast<unsigned char>(s[i]) & 0xC0) != 0x80) return 0;
  return n;
}
}  // namespace

std::string quote_cell(std::string_view cell) {
  // What a message repeats from a file is cut (a hostile 1 MB cell must not become a 1 MB
  // message) and made printable: control bytes and bytes that are not UTF-8 (a binary file
  // given as a log) are written as \xNN, so nothing reaches the terminal as a control code.
  constexpr std::size_t kShown = 32;
  std::string out(1, '\'');
  std::size_t shown = 0, i = 0;
  for (; i < cell.size() && shown < kShown; ++shown) {
    const auto b = static_cast<unsigned char>(cell[i]);
    if (b >= 0x20 && b < 0x7F) {
      out.push_back(cell[i++]);
    } else if (const std::size_t n = b >= 0x80 ? utf8_sequence_length(cell.substr(i)) : 0; n > 0) {
      out.append(cell.substr(i, n));
      i += n;
    } else {
      constexpr char kHex[] = "0123456789abcdef";
      out.append("\\x").append(1, kHex[b >> 4]).append(1, kHex[b & 0xF]);
      ++i;
    }
  }
  if (i >= cell.size()) return out.append(1, '\'');
  return out.append("...' (").append(std::to_string(cell.size())).append(" bytes)");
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

namespace {

std::string column_name_in(const std::vector<std::string>& header, std::size_t col) {
  if (col < header.size() && !header[col].empty()) return quote_cell(header[col]);
  return "column " + std::to_string(col + 1);
}

/// Resolves a header name or a 1-based index; `width` bounds an index.
CsvResult<std::size_t> find_column_in(const std::string& source,
                                      const std::vector<std::string>& header,
                                      std::size_t header_line, std::size_t width,
                                      std::string_view name_or_index) {
  const std::string_view wanted = trim(name_or_index);
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == wanted) return i;
  for (std::size_t i = 0; i < header.size(); ++i)
    if (iequals(header[i], wanted)) return i;
  const bool all_digits = !wanted.empty() && std::all_of(wanted.begin(), wanted.end(), [](char c) {
    return c >= '0' && c <= '9';
  });
  if (all_digits) {
    std::size_t index = 0;
    const auto [ptr, ec] = std::from_chars(wanted.data(), wanted.data() + wanted.size(), index);
    if (ec == std::errc() && index >= 1) {
      width = std::max(width, header.size());
      if (index <= width) return index - 1;
      return error_at(source, 0, 0,
                      "column " + std::string(wanted) + " requested but the widest row has " +
                          std::to_string(width) + " column(s)");
    }
    return error_at(source, 0, 0, "column indices start at 1, got " + quote_cell(wanted));
  }
  if (header.empty())
    return error_at(source, 0, 0,
                    "no column named " + quote_cell(wanted) +
                        ": the file has no header row; give a 1-based index");
  constexpr std::size_t kNamesShown = 12;
  std::string names;
  for (std::size_t i = 0; i < header.size() && i < kNamesShown; ++i)
    names += (names.empty() ? "" : ", ") + quote_cell(header[i]);
  if (header.size() > kNamesShown) names += ", ... (" + std::to_string(header.size()) + " columns)";
  return error_at(source, header_line, 0,
                  "no column named " + quote_cell(wanted) + " (header: " + names + ")");
}

}  // namespace

// --- CsvReader ---------------------------------------------------------------------------------

/// Where lines come from: a file read a line at a time, or text in memory.
struct CsvReader::Input {
  std::ifstream file;
  bool is_file = false;
  std::string_view text;
  std::size_t pos = 0;
  std::string buffer;  ///< the current line of a file
  std::size_t line_no = 0;
  std::size_t skip = 0;
  bool terminated = true;  ///< the last line read ended with '\n'

  /// The next raw line; false at the end. A read error sets `error`.
  bool read(std::string_view& out, const std::string& source, std::optional<CsvError>& error) {
    if (is_file) {
      if (!std::getline(file, buffer)) {
        if (file.bad())
          error = error_at(source, line_no + 1, 0, "read error", ErrorKind::kSystemFailure);
        return false;
      }
      terminated =
          !file.eof();  // getline stops at end of file without a '\n' only on the last line
      out = buffer;
    } else {
      if (pos > text.size()) return false;
      const std::size_t end = text.find('\n', pos);
      terminated = end != std::string_view::npos;
      out = text.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos);
      pos = (end == std::string_view::npos) ? text.size() + 1 : end + 1;
    }
    ++line_no;
    if (line_no == 1 && out.starts_with("\xEF\xBB\xBF"))
      out.remove_prefix(3);  // spreadsheet exports
    return true;
  }
};

CsvReader::CsvReader(CsvReader&&) noexcept = default;
CsvReader& CsvReader::operator=(CsvReader&&) noexcept = default;
CsvReader::~CsvReader() = default;

CsvResult<CsvReader> CsvReader::open(const std::filesystem::path& file, const CsvOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    return error_at(file.string(), 0, 0, "no such file", ErrorKind::kSystemFailure);
  if (std::filesystem::is_directory(file, ec))
    return error_at(file.string(), 0, 0, "is a directory, not a file", ErrorKind::kSystemFailure);
  CsvReader r;
  r.in_ = std::make_unique<Input>();
  r.in_->file.open(file, std::ios::binary);
  if (!r.in_->file)
    return error_at(file.string(), 0, 0, "cannot open for reading", ErrorKind::kSystemFailure);
  r.in_->is_file = true;
  r.source_ = file.string();
  r.start(options);
  if (r.error_) return *r.error_;
  return r;
}

CsvReader CsvReader::over_text(std::string_view text, std::string source,
                               const CsvOptions& options) {
  CsvReader r;
  r.in_ = std::make_unique<Input>();
  r.in_->text = text;
  r.source_ = std::move(source);
  r.start(options);
  return r;
}

bool CsvReader::next_line(std::string_view& line) {
  std::string_view raw;
  while (in_->read(raw, source_, error_)) {
    if (in_->line_no <= in_->skip) continue;
    line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    return true;
  }
  return false;
}

void CsvReader::start(const CsvOptions& options) {
  delimiter_ = options.delimiter;
  in_->skip = options.skip_lines;
  std::string_view line;
  if (!next_line(line)) return;
  std::vector<std::string_view> cells;
  split(line, delimiter_, cells);
  bool header = options.header == HeaderMode::kPresent;
  if (options.header == HeaderMode::kAuto)
    header = std::any_of(cells.begin(), cells.end(),
                         [](std::string_view c) { return !parse_number(c); });
  if (header) {
    header_.assign(cells.begin(), cells.end());
    header_line_ = in_->line_no;
    if (!next_line(line)) return;
    split(line, delimiter_, cells);
  }
  first_row_width_ = cells.size();
  pending_ = true;
  pending_line_ = in_->line_no;
  pending_text_ = line;  // stays valid: Input lives on the heap and is not read again until next()
  pending_terminated_ = in_->terminated;
}

bool CsvReader::next(CsvRowView& row) {
  if (pending_) {  // the first data line, read on opening, is still in the buffer or the text
    pending_ = false;
    row.line = pending_line_;
    row.terminated = pending_terminated_;
    split(pending_text_, delimiter_, row.cells);
    return true;
  }
  std::string_view line;
  if (!next_line(line)) return false;
  row.line = in_->line_no;
  row.terminated = in_->terminated;
  split(line, delimiter_, row.cells);
  return true;
}

CsvResult<std::size_t> CsvReader::find_column(std::string_view name_or_index) const {
  return find_column_in(source_, header_, header_line_, first_row_width_, name_or_index);
}

std::string CsvReader::column_name(std::size_t col) const { return column_name_in(header_, col); }

// --- CsvTable ----------------------------------------------------------------------------------

std::string CsvTable::column_name(std::size_t col) const { return column_name_in(header_, col); }

CsvResult<std::size_t> CsvTable::find_column(std::string_view name_or_index) const {
  return find_column_in(source_, header_, header_line_, widest_, name_or_index);
}

std::string_view CsvTable::cell(std::size_t r, std::size_t c) const {
  if (c >= width(r)) return {};
  const std::size_t i = row_first_cell(r) + c;
  const std::size_t begin = i == 0 ? 0 : cell_end_[i - 1];
  return std::string_view(text_).substr(begin, cell_end_[i] - begin);
}

CsvResult<std::vector<double>> CsvTable::numeric_column(std::size_t col,
                                                        NonFinite non_finite) const {
  std::vector<double> values;
  values.reserve(row_count());
  for (std::size_t r = 0; r < row_count(); ++r) {
    if (col >= width(r))
      return error_at(source_, line(r), col + 1,
                      "missing cell for " + column_name(col) + " (the row has " +
                          std::to_string(width(r)) + " cell(s))");
    const std::string_view cell_text = cell(r, col);
    const std::optional<double> v = parse_number(cell_text);
    if (!v)
      return error_at(source_, line(r), col + 1,
                      quote_cell(cell_text) + " in " + column_name(col) + " is not a number");
    if (non_finite == NonFinite::kReject && !std::isfinite(*v))
      return error_at(
          source_, line(r), col + 1,
          quote_cell(cell_text) + " in " + column_name(col) + " is not a finite number");
    values.push_back(*v);
  }
  return values;
}

CsvResult<CsvTable> read_all(CsvReader reader) {
  CsvTable table;
  table.source_ = reader.source();
  table.header_ = reader.header();
  table.header_line_ = reader.header_line();
  constexpr std::size_t kLimit = std::numeric_limits<std::uint32_t>::max();
  CsvRowView row;
  while (reader.next(row)) {
    std::size_t bytes = 0;
    for (std::string_view c : row.cells) bytes += c.size();
    if (table.text_.size() + bytes > kLimit || table.cell_end_.size() + row.cells.size() > kLimit ||
        row.line > kLimit)
      return error_at(table.source_, row.line, 0,
                      "the table is too large to hold in memory (over 4 GiB of cells); "
                      "read it a row at a time",
                      ErrorKind::kNotSupported);
    table.row_first_.push_back(static_cast<std::uint32_t>(table.cell_end_.size()));
    table.row_line_.push_back(static_cast<std::uint32_t>(row.line));
    for (std::string_view c : row.cells) {
      table.text_.append(c);
      table.cell_end_.push_back(static_cast<std::uint32_t>(table.text_.size()));
    }
    table.widest_ = std::max(table.widest_, row.cells.size());
  }
  if (reader.error()) return *reader.error();
  table.text_.shrink_to_fit();
  table.cell_end_.shrink_to_fit();
  table.row_first_.shrink_to_fit();
  table.row_line_.shrink_to_fit();
  return table;
}

CsvResult<CsvTable> parse_csv(std::string_view text, std::string source,
                              const CsvOptions& options) {
  return read_all(CsvReader::over_text(text, std::move(source), options));
}

CsvResult<CsvTable> read_csv(const std::filesystem::path& file, const CsvOptions& options) {
  auto reader = CsvReader::open(file, options);
  if (!reader) return reader.error();
  return read_all(std::move(reader).value());
}

}  // namespace rig::io
