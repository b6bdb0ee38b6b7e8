#include "io/csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "cfid/common/error.hpp"

namespace cfid::internal {
namespace {

// A line of a readings or truth file is a few hundred bytes; a longer one is no record, and
// reading it whole (a stream without newlines) could take any amount of memory.
constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;

// std::getline, refusing a line longer than kMaxLineBytes before it is all read; `path` and
// `number` name the line in the message.
bool ReadLine(std::istream& in, std::string& line, const std::string& path, std::size_t number) {
  line.clear();
  bool any = false;
  while (true) {
    char chunk[4096];
    in.get(chunk, sizeof chunk, '\n');
    const std::streamsize n = in.gcount();
    line.append(chunk, static_cast<std::size_t>(n));
    any = any || n > 0;
    CFID_THROW_UNLESS(line.size() <= kMaxLineBytes, path + ": line " + std::to_string(number) + ": longer than " +
                                                        std::to_string(kMaxLineBytes) + " bytes, the limit of a line");
    if (in.bad()) return false;
    if (in.eof()) return any;
    if (in.fail()) in.clear();  // nothing stored: the line's next character is its newline
    if (in.peek() == '\n') {
      in.ignore();
      return true;
    }
  }
}

}  // namespace

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    std::string field = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const std::size_t first = field.find_first_not_of(" \t\r");
    const std::size_t last = field.find_last_not_of(" \t\r");
    fields.push_back(first == std::string::npos ? "" : field.substr(first, last - first + 1));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

// Overflow ("1e999") gives ±HUGE_VAL and fails the finiteness test; underflow ("1e-400") is a
// finite number, read as the nearest double (0 or subnormal), although strtod flags it with
// ERANGE too.
double ParseNumber(const std::string& field, bool& ok) {
  char* end = nullptr;
  const double value = std::strtod(field.c_str(), &end);
  ok = !field.empty() && end == field.c_str() + field.size() && std::isfinite(value);
  return value;
}

std::string FormatNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

CsvReader::CsvReader(std::istream& in, std::string path, const std::string& expected) : in_(in) {
  table_.path = std::move(path);
  std::string line;
  errno = 0;
  if (!ReadLine(in_, line, table_.path, 1)) {
    // A read error (for example a directory opened as a file) is not an empty file.
    if (in_.bad()) {
      throw Error(table_.path + ": cannot read (" + std::strerror(errno != 0 ? errno : EIO) + ")");
    }
    throw Error(table_.path + ": empty file (expected a header " + expected + ")");
  }
  // A UTF-8 byte order mark, as spreadsheet exports write, is not part of the first column name.
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
  table_.header = SplitFields(line);
}

bool CsvReader::Next(CsvTable::Row& row) {
  std::string line;
  while (ReadLine(in_, line, table_.path, line_ + 1)) {
    ++line_;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    row = CsvTable::Row{line_, SplitFields(line)};
    CFID_THROW_UNLESS(row.fields.size() == table_.header.size(),
                      table_.Where(row) + std::to_string(row.fields.size()) +
                          " fields, the header has " + std::to_string(table_.header.size()));
    return true;
  }
  if (in_.bad()) throw Error(table_.path + ": read error");
  return false;
}

std::string TooManyRecords(const std::string& path, std::size_t line, const std::string& what) {
  return path + ": line " + std::to_string(line) + ": more than " + std::to_string(kMaxRecordsReadWhole) + " " +
         what + ", the limit of a file read whole";
}

std::ifstream OpenCsvFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw Error(path + ": cannot open (" + std::strerror(errno) + ")");
  return file;
}

CsvTable ReadCsv(std::istream& in, const std::string& path, const std::string& expected) {
  CsvReader reader(in, path, expected);
  CsvTable table = reader.table();
  CsvTable::Row row;
  while (reader.Next(row)) {
    CFID_THROW_UNLESS(table.rows.size() < kMaxRecordsReadWhole, TooManyRecords(path, row.line, "records"));
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::size_t CsvTable::Column(const std::string& name, bool required,
                             const std::string& expected) const {
  std::size_t found = header.size();
  for (std::size_t j = 0; j < header.size(); ++j) {
    if (header[j] == name) {
      CFID_THROW_UNLESS(found == header.size(), path + ": line 1: column " + name + " appears twice");
      found = j;
    }
  }
  CFID_THROW_UNLESS(found < header.size() || !required,
                    path + ": line 1: the header has no column " + name + " (it needs " + expected + ")");
  return found;
}

std::string CsvTable::Where(const Row& row) const {
  return path + ": line " + std::to_string(row.line) + ": ";
}

std::array<std::size_t, 6> WrenchColumns(const CsvTable& table, bool required) {
  std::array<std::size_t, 6> columns{};
  int present = 0;
  for (int i = 0; i < 6; ++i) {
    columns[i] = table.Column(kWrenchColumns[i], required, kWrenchHeader);
    present += columns[i] < table.header.size();
  }
  CFID_THROW_UNLESS(present == 0 || present == 6,
                    table.path + ": line 1: give all six columns " + kWrenchHeader + " or none");
  return columns;
}

Wrench ParseWrenchColumns(const CsvTable& table, const CsvTable::Row& row,
                          const std::array<std::size_t, 6>& columns) {
  Wrench w;
  for (int i = 0; i < 6; ++i) {
    bool ok = false;
    const std::string& field = row.fields[columns[i]];
    w[i] = ParseNumber(field, ok);
    CFID_THROW_UNLESS(ok, table.Where(row) + kWrenchColumns[i] + " is not a finite number (\"" +
                              field + "\")");
  }
  return w;
}

}  // namespace cfid::internal
