#pragma once
// The truth file's parser, from a stream (the io layer's parsers, lib/io/parsers.hpp, say why).
// Private to lib/.

#include <istream>
#include <string>
#include <vector>

#include "cfid/evaluation/simulate.hpp"

namespace cfid::internal {

/// LoadTruthCsv of the stream `in`, read to its end.
[[nodiscard]] std::vector<TruthRecord> ReadTruthCsv(std::istream& in, const std::string& source);

}  // namespace cfid::internal
