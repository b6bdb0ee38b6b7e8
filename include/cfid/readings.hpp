#pragma once
/// @file
/// Sensor readings from the command line and from CSV files (SPEC §4).

#include <string>
#include <vector>

#include "cfid/wrench.hpp"

namespace cfid {

/// Parses `fx,fy,fz,mx,my,mz`: six comma-separated finite numbers.
/// @throws cfid::Error naming `what` (e.g. "--wrench") if the text is not that.
[[nodiscard]] Wrench ParseWrench(const std::string& text, const std::string& what);

/// Reads a CSV file of sensor-frame readings. The first line is a header that names the columns
/// `fx,fy,fz,mx,my,mz` (in any order; other columns, such as a time stamp `t`, are ignored); every
/// other non-empty line is one reading.
/// @throws cfid::Error naming the file and line for a missing file, a header without the six
///   columns, a line with the wrong number of fields, or a value that is not a finite number.
[[nodiscard]] std::vector<Wrench> LoadReadingsCsv(const std::string& path);

}  // namespace cfid
