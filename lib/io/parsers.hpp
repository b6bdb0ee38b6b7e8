#pragma once
// The parsers behind the io layer's Load* functions, from bytes in memory: each Load* reads its
// file whole (or opens it as a stream) and parses it here, and the fuzz targets (fuzz/) feed
// these bytes directly. `source` names the bytes in messages as the path does for a file. The
// library's and the truth file's parsers sit in their own layers (lib/offline/parsers.hpp,
// lib/evaluation/parsers.hpp). Private to lib/.

#include <filesystem>
#include <istream>
#include <string>
#include <vector>

#include "cfid/io/scene.hpp"
#include "cfid/io/sensor.hpp"
#include "cfid/model/contact.hpp"
#include "cfid/model/wrench.hpp"

namespace cfid::internal {

/// LoadHypotheses of a file holding `text`.
[[nodiscard]] std::vector<ContactFormation> ParseHypotheses(const std::string& text, const std::string& source);

/// LoadSensorModel of a file holding `text`.
[[nodiscard]] SensorModel ParseSensorModel(const std::string& text, const std::string& source);

/// LoadScene of a file holding `text` in `folder` (where a part's relative mesh path starts).
[[nodiscard]] Scene ParseScene(const std::string& text, const std::string& source,
                               const std::filesystem::path& folder);

/// LoadReadingsCsv of the stream `in`, read to its end.
[[nodiscard]] std::vector<Wrench> ReadReadingsCsv(std::istream& in, const std::string& source);

}  // namespace cfid::internal
