#pragma once
// The one CSV reader behind readings and ground-truth files: a header line naming the columns,
// then one record per non-empty line, fields separated by commas (no quoting: cfid's files hold
// numbers and names without commas).

#include <array>
#include <cstddef>
#include <fstream>
#include <istream>
#include <string>
#include <vector>

#include "cfid/model/wrench.hpp"

namespace cfid::internal {

struct CsvTable {
  std::string path;
  std::vector<std::string> header;
  struct Row {
    std::size_t line;  // 1-based line number in the file
    std::vector<std::string> fields;
  };
  std::vector<Row> rows;

  /// The index of column `name`, or header.size() when `required` is false and it is absent.
  /// @throws cfid::Error if the column appears twice, or is absent and required.
  [[nodiscard]] std::size_t Column(const std::string& name, bool required,
                                   const std::string& expected) const;
  /// Where row `row` is, for messages: "PATH: line N: ".
  [[nodiscard]] std::string Where(const Row& row) const;
};

/// Reads a CSV stream record by record, for input that arrives while it is processed.
class CsvReader {
 public:
  /// Reads the header from `in` (a UTF-8 byte order mark is skipped); `path` names the stream in
  /// messages, `expected` describes the header (e.g. "fx,fy,fz,mx,my,mz").
  /// @throws cfid::Error for an unreadable or empty stream.
  CsvReader(std::istream& in, std::string path, const std::string& expected);

  /// The path and header (rows stay empty).
  [[nodiscard]] const CsvTable& table() const { return table_; }

  /// Reads the next non-empty line into `row`; false at the end of the stream.
  /// @throws cfid::Error for a read error or a line whose field count differs from the header's.
  bool Next(CsvTable::Row& row);

 private:
  std::istream& in_;
  CsvTable table_;
  std::size_t line_ = 1;
};

/// The most records a file read whole (ReadCsv, LoadReadingsCsv) may hold: beyond it the file is
/// refused before it takes memory without bound. A stream read record by record has no limit.
inline constexpr std::size_t kMaxRecordsReadWhole = 1'000'000;

/// The message of a file with more than kMaxRecordsReadWhole records, its record at `line` the first
/// beyond; `what` names them ("readings").
[[nodiscard]] std::string TooManyRecords(const std::string& path, std::size_t line, const std::string& what);

/// Reads a CSV stream to its end; `path` names it in messages, `expected` describes the header
/// (e.g. "fx,fy,fz,mx,my,mz"). A UTF-8 byte order mark is skipped; fields are trimmed of blanks.
/// @throws cfid::Error naming the stream (and line) for an unreadable or empty stream, a line
///   whose field count differs from the header's, or more than kMaxRecordsReadWhole records.
[[nodiscard]] CsvTable ReadCsv(std::istream& in, const std::string& path, const std::string& expected);

/// The file at `path`, opened for reading.
/// @throws cfid::Error naming `path` if it cannot be opened.
[[nodiscard]] std::ifstream OpenCsvFile(const std::string& path);

/// Splits one line at its commas, trimming blanks around every field.
[[nodiscard]] std::vector<std::string> SplitFields(const std::string& line);

/// A finite number filling the whole field; `ok` false otherwise.
double ParseNumber(const std::string& field, bool& ok);

/// The wrench columns, in wrench order, and the header that names them.
inline constexpr std::array<const char*, 6> kWrenchColumns = {"fx", "fy", "fz", "mx", "my", "mz"};
inline constexpr const char* kWrenchHeader = "fx,fy,fz,mx,my,mz";

/// The indices of the six wrench columns; when `required` is false and none of them is present,
/// every index is table.header.size().
/// @throws cfid::Error if a column repeats, or if some (or, when required, any) are missing.
[[nodiscard]] std::array<std::size_t, 6> WrenchColumns(const CsvTable& table, bool required);

/// The wrench in `row` at `columns`.
/// @throws cfid::Error naming the file, line and column of a value that is not a finite number.
[[nodiscard]] Wrench ParseWrenchColumns(const CsvTable& table, const CsvTable::Row& row,
                                        const std::array<std::size_t, 6>& columns);

/// `value` with 17 significant digits, so that reading it back gives the same double.
[[nodiscard]] std::string FormatNumber(double value);

}  // namespace cfid::internal
