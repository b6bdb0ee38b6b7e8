#pragma once
// The parsers behind the Load* functions, from bytes in memory: each Load* reads its file whole
// (or opens it as a stream) and parses it here, and the fuzz targets (fuzz/) feed these bytes
// directly. `source` names the bytes in messages as the path does for a file. Private to lib/.

#include <filesystem>
#include <istream>
#include <string>
#include <vector>

#include "cfid/contact.hpp"
#include "cfid/library.hpp"
#include "cfid/scene.hpp"
#include "cfid/sensor.hpp"
#include "cfid/simulate.hpp"

namespace cfid::internal {

/// LoadHypotheses of a file holding `text`.
[[nodiscard]] std::vector<ContactFormation> ParseHypotheses(const std::string& text, const std::string& source);

/// LoadSensorModel of a file holding `text`.
[[nodiscard]] SensorModel ParseSensorModel(const std::string& text, const std::string& source);

/// LoadScene of a file holding `text` in `folder` (where a part's relative mesh path starts).
[[nodiscard]] Scene ParseScene(const std::string& text, const std::string& source,
                               const std::filesystem::path& folder);

/// Library::Load of a file holding `bytes`.
[[nodiscard]] Library ParseLibrary(const std::string& bytes, const std::string& source);

/// LoadReadingsCsv of the stream `in`, read to its end.
[[nodiscard]] std::vector<Wrench> ReadReadingsCsv(std::istream& in, const std::string& source);

/// LoadTruthCsv of the stream `in`, read to its end.
[[nodiscard]] std::vector<TruthRecord> ReadTruthCsv(std::istream& in, const std::string& source);

}  // namespace cfid::internal
