#pragma once
// A small, strict reader for delimiter-separated numeric tables (logs, exported traces).
//
// No quoting: cells are split at the delimiter and trimmed of blanks. Blank lines and lines whose
// first non-blank character is '#' are skipped, '\r' line endings and a UTF-8 byte-order mark are
// accepted. Every row keeps the line it came from, so every error names file, line and column.
// Two ways in: CsvReader streams a file a row at a time (long logs), CsvTable holds a table whose
// columns are wanted whole (it is built by the same reader).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace rig::io {

/// Who is at fault: the caller or the data (fix the input), the system (file not readable), or
/// a request the reader does not support.
enum class ErrorKind { kInvalidInput, kSystemFailure, kNotSupported };

/// An error with its location. line/column are 1-based; 0 means "not tied to a line/column".
struct CsvError {
  ErrorKind kind = ErrorKind::kInvalidInput;
  std::string source;  ///< file name (or the name given to parse_csv)
  std::size_t line = 0;
  std::size_t column = 0;
  std::string message;
  /// "FILE: line LINE, column COL: MESSAGE" (parts that are 0 are left out).
  std::string to_string() const;
};

/// Either a value or a CsvError.
template <typename T>
class CsvResult {
 public:
  CsvResult(T value) : v_(std::move(value)) {}         // NOLINT(google-explicit-constructor)
  CsvResult(CsvError error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }
  const T& value() const& { return std::get<T>(v_); }
  T& value() & { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  const CsvError& error() const { return std::get<CsvError>(v_); }

 private:
  std::variant<T, CsvError> v_;
};

/// Whether the first data line is a header.
enum class HeaderMode {
  kAuto,     ///< a header if any cell of the first line is not a number
  kPresent,  ///< the first line is a header
  kAbsent,   ///< every line is data
};

/// What numeric_column() does with "nan", "inf" cells.
enum class NonFinite { kReject, kAccept };

struct CsvOptions {
  /// Cell separator. ' ' means "any run of spaces and tabs" (whitespace-aligned tables).
  char delimiter = ',';
  HeaderMode header = HeaderMode::kAuto;
  /// Lines dropped before the table (a preamble in a format of its own); line numbers in errors
  /// stay those of the file.
  std::size_t skip_lines = 0;
};

/// One data row as the streaming reader hands it out: views into the reader's line buffer,
/// valid until the next call to CsvReader::next().
struct CsvRowView {
  std::size_t line = 0;  ///< 1-based line in the source
  std::vector<std::string_view> cells;
  /// False for a last line with no line end: what a logger leaves when it stops mid-write.
  bool terminated = true;
};

/// Reads a table a row at a time, holding one line in memory however long the file is: the reader
/// for logs that can be hours long (`rig replay`). The header (if any) is read on opening.
class CsvReader {
 public:
  /// Opens a file and reads up to its first data row. An unreadable file is kSystemFailure.
  static CsvResult<CsvReader> open(const std::filesystem::path& file,
                                   const CsvOptions& options = {});
  /// Reads text already in memory (which must outlive the reader); source names it in errors.
  static CsvReader over_text(std::string_view text, std::string source,
                             const CsvOptions& options = {});

  CsvReader(CsvReader&&) noexcept;
  CsvReader& operator=(CsvReader&&) noexcept;
  ~CsvReader();

  const std::string& source() const { return source_; }
  const std::vector<std::string>& header() const { return header_; }
  bool has_header() const { return !header_.empty(); }
  std::size_t header_line() const { return header_line_; }
  /// As CsvTable::find_column; an index is checked against the header and the first data row.
  CsvResult<std::size_t> find_column(std::string_view name_or_index) const;
  std::string column_name(std::size_t col) const;
  /// Cells in the first data row (0 when there is none): the width a complete row has.
  std::size_t first_row_width() const { return first_row_width_; }

  /// The next data row into `row` (its buffers are reused: no allocation once they have grown).
  /// False at the end of the input or on a read error (then error() says which).
  bool next(CsvRowView& row);
  /// A read error that ended next(), if any.
  const std::optional<CsvError>& error() const { return error_; }

 private:
  struct Input;
  CsvReader() = default;
  void start(const CsvOptions& options);
  /// The next line that is neither blank, a comment nor skipped; false at the end.
  bool next_line(std::string_view& line);

  std::unique_ptr<Input> in_;
  std::string source_;
  char delimiter_ = ',';
  std::vector<std::string> header_;
  std::size_t header_line_ = 0;
  std::size_t first_row_width_ = 0;
  bool pending_ = false;  ///< the first data line is in the line buffer, not yet handed out
  std::size_t pending_line_ = 0;
  std::string_view pending_text_;
  bool pending_terminated_ = true;
  std::optional<CsvError> error_;
};

/// A whole table in memory, compactly: the cells' text in one buffer and an offset per cell
/// (about the file's size plus 4 bytes per cell), for files that are read as columns.
class CsvTable {
 public:
  const std::string& source() const { return source_; }
  const std::vector<std::string>& header() const { return header_; }
  bool has_header() const { return !header_.empty(); }
  std::size_t header_line() const { return header_line_; }

  std::size_t row_count() const { return row_line_.size(); }
  /// 1-based source line of 0-based data row r.
  std::size_t line(std::size_t r) const { return row_line_[r]; }
  /// Number of cells in row r.
  std::size_t width(std::size_t r) const { return row_first_cell(r + 1) - row_first_cell(r); }
  /// Cell c of row r (trimmed); empty when the row is shorter.
  std::string_view cell(std::size_t r, std::size_t c) const;

  /// Resolves a column given by header name (exact match first, then case-insensitive) or by
  /// 1-based index ("2" = the second column). The error names the source and what was asked.
  CsvResult<std::size_t> find_column(std::string_view name_or_index) const;
  /// The cells of 0-based column `col` as numbers. A row that is too short or a cell that is not
  /// a number is an error naming its line and (1-based) column.
  CsvResult<std::vector<double>> numeric_column(std::size_t col,
                                                NonFinite non_finite = NonFinite::kReject) const;
  /// Display name of 0-based column col: its header, or "column N".
  std::string column_name(std::size_t col) const;

 private:
  friend CsvResult<CsvTable> read_all(CsvReader reader);
  std::size_t row_first_cell(std::size_t r) const {
    return r < row_first_.size() ? row_first_[r] : cell_end_.size();
  }
  std::string source_;
  std::vector<std::string> header_;
  std::size_t header_line_ = 0;
  std::size_t widest_ = 0;
  std::string text_;  ///< every cell's text, one after the other
  std::vector<std::uint32_t>
      cell_end_;  ///< end of each cell in text_ (its start: the previous end)
  std::vector<std::uint32_t> row_first_;  ///< index of each row's first cell
  std::vector<std::uint32_t> row_line_;
};

/// Parses text already in memory; source names it in errors.
CsvResult<CsvTable> parse_csv(std::string_view text, std::string source,
                              const CsvOptions& options = {});
/// Reads and parses a file. An unreadable file is ErrorKind::kSystemFailure.
CsvResult<CsvTable> read_csv(const std::filesystem::path& file, const CsvOptions& options = {});

/// A cell quoted for an error message: 'text', or its first 32 characters and its length when it
/// is longer (a hostile 1 MB cell must not become a 1 MB message).
std::string quote_cell(std::string_view cell);

/// Parses one trimmed cell as a double (whole cell, C locale). std::nullopt if it is not one.
std::optional<double> parse_number(std::string_view cell);

}  // namespace rig::io
