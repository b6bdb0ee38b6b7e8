#include "cfid/io/readings.hpp"

#include <array>
#include <fstream>

#include "cfid/common/error.hpp"
#include "io/csv.hpp"
#include "io/parsers.hpp"

namespace cfid {

Wrench ParseWrench(const std::string& text, const std::string& what) {
  const std::vector<std::string> fields = internal::SplitFields(text);
  CFID_THROW_UNLESS(fields.size() == 6, what + ": expected 6 comma-separated numbers fx,fy,fz,mx,my,mz (got " +
                                            std::to_string(fields.size()) + " fields)");
  Wrench w;
  for (int i = 0; i < 6; ++i) {
    bool ok = false;
    w[i] = internal::ParseNumber(fields[i], ok);
    CFID_THROW_UNLESS(ok, what + ": " + internal::kWrenchColumns[i] + " is not a finite number (\"" + fields[i] + "\")");
  }
  return w;
}

ReadingsCsvStream::ReadingsCsvStream(std::istream& in, const std::string& name)
    : reader_(std::make_unique<internal::CsvReader>(in, name, internal::kWrenchHeader)),
      columns_(internal::WrenchColumns(reader_->table(), true)) {}

ReadingsCsvStream::~ReadingsCsvStream() = default;

std::optional<Wrench> ReadingsCsvStream::Next() {
  internal::CsvTable::Row row;
  if (!reader_->Next(row)) return std::nullopt;
  line_ = row.line;
  return internal::ParseWrenchColumns(reader_->table(), row, columns_);
}

std::vector<Wrench> internal::ReadReadingsCsv(std::istream& in, const std::string& source) {
  ReadingsCsvStream stream(in, source);
  std::vector<Wrench> readings;
  while (const std::optional<Wrench> w = stream.Next()) {
    // Standard input read whole (`--input /dev/stdin`) could otherwise take any amount of memory.
    CFID_THROW_UNLESS(readings.size() < internal::kMaxRecordsReadWhole,
                      internal::TooManyRecords(source, stream.line(), "readings") +
                          " (cfid identify --input - reads standard input reading by reading, without a limit)");
    readings.push_back(*w);
  }
  return readings;
}

std::vector<Wrench> LoadReadingsCsv(const std::string& path) {
  std::ifstream file = internal::OpenCsvFile(path);
  return internal::ReadReadingsCsv(file, path);
}

}  // namespace cfid
