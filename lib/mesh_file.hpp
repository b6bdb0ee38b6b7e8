#pragma once
// Reading the vertices of a triangle mesh file (OBJ, STL and the other formats assimp reads), for a
// convex part given as a mesh. Private to lib/; assimp stays inside mesh_file.cpp.

#include <string>
#include <vector>

#include "cfid/wrench.hpp"

namespace cfid::internal {

/// The distinct vertices of every mesh in the file at `path`, in file order, after assimp joins
/// identical vertices and applies the file's node transforms.
/// @throws cfid::Error with assimp's reason if the file is missing, unreadable or not a mesh
///   assimp knows, or if it holds no vertices; the message does not name the file (the caller does).
[[nodiscard]] std::vector<Vector3> LoadMeshVertices(const std::string& path);

/// LoadMeshVertices of a mesh file held in memory; `hint` is its extension ("obj", "stl"), which
/// assimp tries first. Formats that refer to other files (an OBJ's materials) read only `bytes`.
/// @throws cfid::Error as LoadMeshVertices.
[[nodiscard]] std::vector<Vector3> LoadMeshVerticesFromMemory(const std::string& bytes, const std::string& hint);

}  // namespace cfid::internal
