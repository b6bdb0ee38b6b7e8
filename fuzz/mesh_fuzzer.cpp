// Fuzz target: a mesh file, read by assimp from memory (the scene reads a part's mesh file with
// the same import flags), then the convex hull the scene makes of its vertices. The first byte
// picks the extension assimp tries first; assimp falls back on the content for the others.

#include "cfid/polyhedron.hpp"
#include "fuzz_support.hpp"
#include "mesh_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* const kHints[] = {"obj", "stl", "ply", "off"};
  const char* hint = kHints[data[0] % (sizeof kHints / sizeof kHints[0])];
  try {
    (void)cfid::ConvexPolyhedron::FromVertices(
        cfid::internal::LoadMeshVerticesFromMemory(cfid::fuzz::Bytes(data + 1, size - 1), hint));
  } catch (const cfid::Error& e) {
    cfid::fuzz::CheckRefusal(e);
  }
  return 0;
}
