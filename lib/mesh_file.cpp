#include "mesh_file.hpp"

#include <algorithm>
#include <memory>

#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "cfid/error.hpp"

namespace cfid::internal {
namespace {

using ImportedScene = std::unique_ptr<const aiScene, decltype(&aiReleaseImport)>;

// Node transforms are applied so that a part is where the file places it; identical vertices
// are joined because STL repeats every vertex once per triangle.
constexpr unsigned kImportFlags = aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices;

std::vector<Vector3> DistinctVertices(const ImportedScene& scene) {
  if (scene == nullptr) {
    std::string reason = aiGetErrorString();
    std::replace(reason.begin(), reason.end(), '\n', ' ');
    throw Error("cannot read the mesh (assimp: " + reason + ")");
  }
  std::vector<Vector3> vertices;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh& mesh = *scene->mMeshes[m];
    for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
      const Vector3 v(mesh.mVertices[i].x, mesh.mVertices[i].y, mesh.mVertices[i].z);
      // Meshes of one file may share vertices.
      if (std::find(vertices.begin(), vertices.end(), v) == vertices.end()) vertices.push_back(v);
    }
  }
  CFID_THROW_UNLESS(!vertices.empty(), "the mesh has no vertices");
  return vertices;
}

}  // namespace

std::vector<Vector3> LoadMeshVertices(const std::string& path) {
  return DistinctVertices(ImportedScene(aiImportFile(path.c_str(), kImportFlags), &aiReleaseImport));
}

std::vector<Vector3> LoadMeshVerticesFromMemory(const std::string& bytes, const std::string& hint) {
  return DistinctVertices(ImportedScene(
      aiImportFileFromMemory(bytes.data(), static_cast<unsigned>(bytes.size()), kImportFlags, hint.c_str()),
      &aiReleaseImport));
}

}  // namespace cfid::internal
