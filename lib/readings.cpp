#include "cfid/readings.hpp"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "cfid/error.hpp"

namespace cfid {
namespace {

constexpr std::array<const char*, 6> kColumns = {"fx", "fy", "fz", "mx", "my", "mz"};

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

// A finite number filling the whole field, or failure through `ok`. Overflow ("1e999") gives
// ±HUGE_VAL and fails the finiteness test; underflow ("1e-400") is a finite number, read as the
// nearest double (0 or subnormal), although strtod flags it with ERANGE too.
double ParseNumber(const std::string& field, bool& ok) {
  char* end = nullptr;
  const double value = std::strtod(field.c_str(), &end);
  ok = !field.empty() && end == field.c_str() + field.size() && std::isfinite(value);
  return value;
}

}  // namespace

Wrench ParseWrench(const std::string& text, const std::string& what) {
  const std::vector<std::string> fields = SplitFields(text);
  CFID_THROW_UNLESS(fields.size() == 6, what + ": expected 6 comma-separated numbers fx,fy,fz,mx,my,mz (got " +
                                            std::to_string(fields.size()) + " fields)");
  Wrench w;
  for (int i = 0; i < 6; ++i) {
    bool ok = false;
    w[i] = ParseNumber(fields[i], ok);
    CFID_THROW_UNLESS(ok, what + ": " + kColumns[i] + " is not a finite number (\"" + fields[i] + "\")");
  }
  return w;
}

std::vector<Wrench> LoadReadingsCsv(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw Error(path + ": cannot open (" + std::strerror(errno) + ")");
  std::string line;
  errno = 0;
  if (!std::getline(file, line)) {
    // A read error (for example `path` is a directory) is not an empty file.
    if (file.bad()) {
      throw Error(path + ": cannot read (" + std::strerror(errno != 0 ? errno : EIO) + ")");
    }
    throw Error(path + ": empty file (expected a header fx,fy,fz,mx,my,mz)");
  }
  // A UTF-8 byte order mark, as spreadsheet exports write, is not part of the first column name.
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
  const std::vector<std::string> header = SplitFields(line);
  std::array<std::size_t, 6> column{};
  for (int i = 0; i < 6; ++i) {
    std::size_t found = header.size();
    for (std::size_t j = 0; j < header.size(); ++j) {
      if (header[j] == kColumns[i]) {
        CFID_THROW_UNLESS(found == header.size(),
                          path + ": line 1: column " + kColumns[i] + " appears twice");
        found = j;
      }
    }
    CFID_THROW_UNLESS(found < header.size(), path + ": line 1: the header has no column " +
                                                 kColumns[i] + " (it needs fx,fy,fz,mx,my,mz)");
    column[i] = found;
  }
  std::vector<Wrench> readings;
  for (std::size_t number = 2; std::getline(file, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> fields = SplitFields(line);
    const std::string where = path + ": line " + std::to_string(number) + ": ";
    CFID_THROW_UNLESS(fields.size() == header.size(),
                      where + std::to_string(fields.size()) + " fields, the header has " +
                          std::to_string(header.size()));
    Wrench w;
    for (int i = 0; i < 6; ++i) {
      bool ok = false;
      w[i] = ParseNumber(fields[column[i]], ok);
      CFID_THROW_UNLESS(ok, where + kColumns[i] + " is not a finite number (\"" + fields[column[i]] + "\")");
    }
    readings.push_back(w);
  }
  if (file.bad()) throw Error(path + ": read error");
  return readings;
}

}  // namespace cfid
