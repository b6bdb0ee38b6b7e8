#pragma once
// What the fuzz targets share: the input as bytes, the bundled example files, and the check that
// a refused input is refused the way the CLI reports it (one line).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cfid/common/error.hpp"

namespace cfid::fuzz {

/// The fuzzer's input as a string.
inline std::string Bytes(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// The path of a file under examples/ in the source tree.
inline std::string ExampleFile(const std::string& relative) {
  return std::string(CFID_SOURCE_DIR) + "/examples/" + relative;
}

/// Aborts, a finding, when a refusal's message is not the one line the CLI prints after
/// `cfid: error: ` (empty, or broken by a newline).
inline void CheckRefusal(const Error& e) {
  const std::string message = e.what();
  if (message.empty() || message.find('\n') != std::string::npos) {
    std::fprintf(stderr, "refusal message is not one line: \"%s\"\n", message.c_str());
    std::abort();
  }
}

}  // namespace cfid::fuzz
