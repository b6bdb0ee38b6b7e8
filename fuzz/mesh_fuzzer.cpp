// Fuzz target: a mesh file, read as the scene reads a part's mesh file, then the convex hull the
// scene makes of its vertices. The first byte picks the format (the scene takes it from the
// file's extension).

#include "cfid/model/polyhedron.hpp"
#include "fuzz_support.hpp"
#include "io/mesh_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  using cfid::internal::MeshFormat;
  static constexpr MeshFormat kFormats[] = {MeshFormat::kObj, MeshFormat::kStl, MeshFormat::kPly, MeshFormat::kOff};
  const MeshFormat format = kFormats[data[0] % (sizeof kFormats / sizeof kFormats[0])];
  try {
    (void)cfid::ConvexPolyhedron::FromVertices(
        cfid::internal::ParseMeshVertices(cfid::fuzz::Bytes(data + 1, size - 1), format, "mesh"));
  } catch (const cfid::Error& e) {
    cfid::fuzz::CheckRefusal(e);
  }
  return 0;
}
