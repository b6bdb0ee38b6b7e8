#include "cfid/readings.hpp"

#include <array>

#include "cfid/error.hpp"
#include "csv.hpp"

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

std::vector<Wrench> LoadReadingsCsv(const std::string& path) {
  const internal::CsvTable table = internal::ReadCsv(path, internal::kWrenchHeader);
  const std::array<std::size_t, 6> column = internal::WrenchColumns(table, true);
  std::vector<Wrench> readings;
  readings.reserve(table.rows.size());
  for (const internal::CsvTable::Row& row : table.rows) {
    readings.push_back(internal::ParseWrenchColumns(table, row, column));
  }
  return readings;
}

}  // namespace cfid
