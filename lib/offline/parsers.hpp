#pragma once
// The library file's parser, from bytes in memory (the io layer's parsers, lib/io/parsers.hpp,
// say why). Private to lib/.

#include <string>

#include "cfid/offline/library.hpp"

namespace cfid::internal {

/// Library::Load of a file holding `bytes`.
[[nodiscard]] Library ParseLibrary(const std::string& bytes, const std::string& source);

}  // namespace cfid::internal
