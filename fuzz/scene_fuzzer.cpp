// Fuzz target: a scene file (cfid-scene/1), parsed from bytes as LoadScene parses a file. Its
// relative mesh paths start in a folder holding one small mesh of each kind the tests use
// (part.obj, part.stl), written once, so a scene may name a real mesh as well as a missing one.

#include <filesystem>
#include <fstream>

#include "fuzz_support.hpp"
#include "io/parsers.hpp"

namespace {

std::filesystem::path MeshFolder() {
  static const std::filesystem::path folder = [] {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "cfid-scene-fuzzer";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "part.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    std::ofstream(dir / "part.stl") << "solid t\nfacet normal 0 0 -1\nouter loop\nvertex 0 0 0\n"
                                       "vertex 0 1 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid t\n";
    return dir;
  }();
  return folder;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)cfid::internal::ParseScene(cfid::fuzz::Bytes(data, size), "scene.json", MeshFolder());
  } catch (const cfid::Error& e) {
    cfid::fuzz::CheckRefusal(e);
  }
  return 0;
}
