#pragma once
/// @file
/// Sensor readings from the command line and from CSV files (SPEC §4).

#include <array>
#include <istream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cfid/model/wrench.hpp"

namespace cfid {

/// Parses `fx,fy,fz,mx,my,mz`: six comma-separated finite numbers.
/// @throws cfid::Error naming `what` (e.g. "--wrench") if the text is not that.
[[nodiscard]] Wrench ParseWrench(const std::string& text, const std::string& what);

namespace internal {
class CsvReader;
}

/// Sensor-frame readings read one at a time from a CSV stream (the format of LoadReadingsCsv),
/// for readings that arrive while they are identified (`cfid identify --input -`).
class ReadingsCsvStream {
 public:
  /// Reads the header from `in`; `name` names the stream in messages.
  /// @throws cfid::Error for an empty stream or a header without the six columns.
  ReadingsCsvStream(std::istream& in, const std::string& name);
  ~ReadingsCsvStream();
  ReadingsCsvStream(const ReadingsCsvStream&) = delete;
  ReadingsCsvStream& operator=(const ReadingsCsvStream&) = delete;

  /// The next reading, or nullopt at the end of the stream.
  /// @throws cfid::Error naming the line for a wrong field count, a line longer than 1 MiB, or a
  ///   value that is not a finite number.
  [[nodiscard]] std::optional<Wrench> Next();
  /// The line number of the reading Next returned last (1 is the header).
  [[nodiscard]] std::size_t line() const { return line_; }

 private:
  std::unique_ptr<internal::CsvReader> reader_;
  std::array<std::size_t, 6> columns_{};
  std::size_t line_ = 1;
};

/// Reads a CSV file of sensor-frame readings. The first line is a header that names the columns
/// `fx,fy,fz,mx,my,mz` (in any order; other columns, such as a time stamp `t`, are ignored); every
/// other non-empty line is one reading.
/// @throws cfid::Error naming the file and line for a missing file, a header without the six
///   columns, a line with the wrong number of fields or longer than 1 MiB, a value that is not a
///   finite number, or more than 10^6 readings (ReadingsCsvStream reads any number).
[[nodiscard]] std::vector<Wrench> LoadReadingsCsv(const std::string& path);

}  // namespace cfid
