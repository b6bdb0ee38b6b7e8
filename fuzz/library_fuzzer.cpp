// Fuzz target: a library file, parsed from bytes as Library::Load parses a file; a library that
// loads is then used as a user would: inspected (every formation, its nesting and neighbours, as
// `cfid inspect` prints them) and given to an Identifier with the paper example's sensor to
// identify one reading, since a loaded but inconsistent library must not crash later either.
//
// Byte 0 steers the rest of the input:
//   bit 0  set: the rest gets a header whose payload size and checksum fit its payload (magic,
//          version, flags and reserved bytes stay as given), since a mutated payload almost
//          never matches the header's CRC-32 and would stop at the checksum; clear: the rest is
//          parsed exactly as it is.
//   bit 1  set: the Identifier is built for the specific method (its model: the nesting, the
//          dominant-contact cones, a solid angle per cone, about 100 ms per library under the
//          sanitizers); clear: for the paper method, which reads the same face forms in a
//          fraction of the time.

#include <zlib.h>

#include "offline/parsers.hpp"
#include "paper_identifier.hpp"

namespace {

// Header layout (docs/library-format.md): payload size at bytes 16..23, CRC-32 at 24..27.
constexpr std::size_t kHeaderSize = 32;

void PutLittleEndian(std::string& bytes, std::size_t offset, std::uint64_t value, int width) {
  for (int i = 0; i < width; ++i) bytes[offset + i] = static_cast<char>(value >> (8 * i));
}

std::string WithMatchingHeader(std::string bytes) {
  if (bytes.size() < kHeaderSize) return bytes;
  const std::size_t payload = bytes.size() - kHeaderSize;
  PutLittleEndian(bytes, 16, payload, 8);
  const auto* start = reinterpret_cast<const Bytef*>(bytes.data() + kHeaderSize);
  PutLittleEndian(bytes, 24, crc32(0L, start, static_cast<uInt>(payload)), 4);
  return bytes;
}

// Touches what `cfid inspect` prints, through the same accessors.
std::size_t Inspect(const cfid::Library& library) {
  std::size_t total = 0;
  for (std::size_t i = 0; i < library.size(); ++i) {
    const cfid::CompiledFormation& f = library.formations()[i];
    total += f.formation.name().size() + f.formation.contacts().size() +
             static_cast<std::size_t>(f.span.generators.cols() + f.face.inequalities().rows() +
                                      f.face.equalities().rows() + f.face.dimension());
    for (const auto* list : {&library.nesting().containers(i), &library.nesting().nested(i),
                             &library.neighbours().neighbours(i)}) {
      for (const std::uint32_t j : *list) total += library.formations().at(j).formation.name().size();
    }
  }
  return total;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::string bytes = cfid::fuzz::Bytes(data + 1, size - 1);
  if ((data[0] & 1) != 0) bytes = WithMatchingHeader(std::move(bytes));
  try {
    const cfid::Library library = cfid::internal::ParseLibrary(bytes, "library.cfid");
    (void)Inspect(library);
    cfid::IdentifyOptions options = cfid::fuzz::QuickOptions();
    if ((data[0] & 2) == 0) options.method = cfid::IdentifyMethod::kPaper;
    const cfid::Identifier identifier(library, {}, cfid::fuzz::PaperSensor(), options);
    cfid::Workspace workspace(identifier);
    (void)cfid::Identify(identifier, workspace, cfid::fuzz::PaperReading());
  } catch (const cfid::Error& e) {
    cfid::fuzz::CheckRefusal(e);
  }
  return 0;
}
