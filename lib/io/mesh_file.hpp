#pragma once
// Reading the vertices of a mesh file (OBJ, STL, PLY, OFF) for a convex part given as a mesh.
// A part is the convex hull of its vertices, so only vertex positions are read: faces, normals,
// colours and materials are skipped. Private to lib/.

#include <string>
#include <string_view>
#include <vector>

#include "cfid/model/wrench.hpp"

namespace cfid::internal {

/// The mesh formats cfid reads, each as its common specification has it: OBJ (`v` lines), STL
/// (ASCII or binary, told apart by the binary form's size), PLY (ascii, binary_little_endian,
/// binary_big_endian; the `vertex` element's x, y and z) and OFF (also COFF, NOFF, CNOFF).
enum class MeshFormat { kObj, kStl, kPly, kOff };

/// The format that the extension of `path` names, in any case.
/// @throws cfid::Error naming the extension and the formats cfid reads if it names none of them.
[[nodiscard]] MeshFormat MeshFormatOf(const std::string& path);

/// The distinct vertices of the mesh file at `path` (in the format its extension names), in file
/// order, as doubles.
/// @throws cfid::Error `path: problem` if the file is missing or unreadable, not in its format, holds
///   a coordinate that is not a finite number, or holds no vertex.
[[nodiscard]] std::vector<Vector3> LoadMeshVertices(const std::string& path);

/// LoadMeshVertices of a file in `format` holding `bytes`; `source` names it in messages.
[[nodiscard]] std::vector<Vector3> ParseMeshVertices(std::string_view bytes, MeshFormat format,
                                                     const std::string& source);

}  // namespace cfid::internal
