#pragma once
// Aligned text columns whose cells may hold any one line of UTF-8 (a formation's label or name):
// widths count characters, not bytes, so that a label with an umlaut lines up with the rest.

#include <cstddef>
#include <string>

namespace cfid::app {

/// The number of characters (code points) of valid UTF-8 text: its bytes that do not continue
/// a character.
[[nodiscard]] inline std::size_t CharacterCount(const std::string& text) {
  std::size_t count = 0;
  for (const char c : text) count += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return count;
}

/// `text` followed by spaces up to `width` characters (unchanged when it has that many).
[[nodiscard]] inline std::string PadRight(const std::string& text, std::size_t width) {
  const std::size_t count = CharacterCount(text);
  return count >= width ? text : text + std::string(width - count, ' ');
}

}  // namespace cfid::app
