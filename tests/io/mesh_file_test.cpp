// Mesh files (OBJ, STL, PLY, OFF): the distinct vertices in file order, and one-line refusals of
// files that are not in their format.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "cfid/common/error.hpp"
#include "io/mesh_file.hpp"
#include "support/test_files.hpp"

namespace cfid::internal {
namespace {

using testing::ThrowsErrorWith;
using testing::WriteTestFile;

const std::vector<Vector3> kTetrahedron{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

std::vector<Vector3> Parse(const std::string& bytes, MeshFormat format) {
  return ParseMeshVertices(bytes, format, "m");
}

template <typename T>
void Append(std::string& bytes, T value, bool big_endian = false) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T); ++i) bytes += raw[big_endian ? sizeof(T) - 1 - i : i];
}

// A binary STL of the tetrahedron's four faces; its header begins with "solid", as some writers'
// do, so only the size tells it from ASCII.
std::string BinaryStl() {
  std::string bytes = "solid binary";
  bytes.resize(80, ' ');
  Append<std::uint32_t>(bytes, 4);
  const int faces[4][3] = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  for (const auto& face : faces) {
    for (int i = 0; i < 3; ++i) Append<float>(bytes, 0.0f);
    for (int v : face) {
      for (int i = 0; i < 3; ++i) Append<float>(bytes, static_cast<float>(kTetrahedron[v][i]));
    }
    Append<std::uint16_t>(bytes, 0);
  }
  return bytes;
}

TEST(MeshFile, ObjReadsTheVLinesOnceEachInFileOrder) {
  const std::string obj =
      "# a tetrahedron\n"
      "o part\n"
      "v 0 0 0\n"
      "v +1.0 0 0 1.0\n"           // a weight
      "v 0 1 -0.0 0.5 0.5 0.5\n"   // a colour, and -0.0 the same vertex as 0
      "vn 0 0 1\n"
      "vt 0.5 0.5\n"
      "v 0 0 1e0 # a comment\r\n"
      "v 0 0 0\n"                  // repeated
      "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  EXPECT_EQ(Parse(obj, MeshFormat::kObj), kTetrahedron);
}

TEST(MeshFile, ObjRefusals) {
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("v 0 0 0\nv 1 2\n", MeshFormat::kObj); },
                              {"m: line 2: v: expected a finite number, found the end of the line"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("v 0 0 nan\n", MeshFormat::kObj); }, {"line 1", "'nan'"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("v 0 0 1e999\n", MeshFormat::kObj); }, {"line 1", "'1e999'"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("v 0 0 1,5\n", MeshFormat::kObj); }, {"line 1", "'1,5'"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("f 1 2 3\n", MeshFormat::kObj); }, {"m: the mesh has no vertices"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("", MeshFormat::kObj); }, {"m: the mesh has no vertices"}));
}

TEST(MeshFile, AsciiStlJoinsTheVerticesThatFacetsRepeat) {
  std::string stl = "solid tetra\n";
  const int faces[4][3] = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  for (const auto& face : faces) {
    stl += "  facet normal 0 0 0\n    outer loop\n";
    for (int v : face) {
      stl += "      vertex " + std::to_string(kTetrahedron[v].x()) + " " + std::to_string(kTetrahedron[v].y()) +
             " " + std::to_string(kTetrahedron[v].z()) + "\n";
    }
    stl += "    endloop\n  endfacet\n";
  }
  stl += "endsolid tetra\n";
  EXPECT_EQ(Parse(stl, MeshFormat::kStl), kTetrahedron);
  // A second solid after the first.
  const std::string two = stl + "solid more\n facet normal 0 0 1\n outer loop\n vertex 2 0 0\n vertex 0 2 0\n"
                                " vertex 0 0 2\n endloop\n endfacet\nendsolid more\n";
  EXPECT_EQ(Parse(two, MeshFormat::kStl).size(), 7u);
}

TEST(MeshFile, AsciiStlRefusals) {
  EXPECT_TRUE(ThrowsErrorWith(
      [] { (void)Parse("solid x\n facet normal 0 0 1\n  outer loop\n   vertex 1 2\n", MeshFormat::kStl); },
      {"m: line 4: vertex: expected a finite number, found the end of the line"}));
  EXPECT_TRUE(ThrowsErrorWith(
      [] {
        (void)Parse("solid x\n facet normal 0 0 1\n  outer loop\n   vertex 1 2 3\n   vertex 1 2 4\n",
                    MeshFormat::kStl);
      },
      {"m: line 5: expected 'vertex', found the end of the file"}));
  EXPECT_TRUE(ThrowsErrorWith(
      [] {
        (void)Parse("solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0 0\n vertex 0 1 0\n"
                    " endloop\n endfacet\n",
                    MeshFormat::kStl);
      },
      {"m: line 8: expected 'facet' or 'endsolid', found the end of the file"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("solid x\nendsolid x\n", MeshFormat::kStl); }, {"no vertices"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("hello", MeshFormat::kStl); },
                              {"m: neither an ASCII STL", "(5 bytes)"}));
}

TEST(MeshFile, BinaryStlIsToldFromAsciiByItsSize) {
  EXPECT_EQ(Parse(BinaryStl(), MeshFormat::kStl), kTetrahedron);
  // One byte more: no longer a binary STL of its size, and not ASCII STL either.
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse(BinaryStl() + "x", MeshFormat::kStl); },
                              {"line 1: expected 'facet' or 'endsolid'"}));
  std::string no_solid = BinaryStl() + "x";
  no_solid.replace(0, 5, "STLB ");
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Parse(no_solid, MeshFormat::kStl); },
                              {"neither an ASCII STL", "285 bytes", "states 4 triangles"}));
  std::string nan = BinaryStl();
  const float not_a_number = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + 84 + 50 + 12 + 4, &not_a_number, 4);
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Parse(nan, MeshFormat::kStl); }, {"triangle 1 vertex 1: not a finite"}));
}

std::string PlyHeader(const std::string& format) {
  return "ply\nformat " + format + " 1.0\ncomment made by hand\n"
         "element camera 1\nproperty float view\nproperty list uchar int ids\n"
         "element vertex 4\nproperty uchar red\nproperty double z\nproperty float x\nproperty int y\n"
         "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
}

TEST(MeshFile, PlyReadsTheVertexElementAfterTheElementsBeforeIt) {
  std::string ascii = PlyHeader("ascii") + "7.5 3 1 2 3\n";
  for (const Vector3& v : kTetrahedron) {
    ascii += "255 " + std::to_string(v.z()) + " " + std::to_string(v.x()) + " " + std::to_string(int(v.y())) + "\n";
  }
  ascii += "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  EXPECT_EQ(Parse(ascii, MeshFormat::kPly), kTetrahedron);

  for (const bool big : {false, true}) {
    std::string binary = PlyHeader(big ? "binary_big_endian" : "binary_little_endian");
    Append<float>(binary, 7.5f, big);
    Append<std::uint8_t>(binary, 2, big);
    Append<std::int32_t>(binary, -1, big);
    Append<std::int32_t>(binary, 70000, big);
    for (const Vector3& v : kTetrahedron) {
      Append<std::uint8_t>(binary, 255, big);
      Append<double>(binary, v.z(), big);
      Append<float>(binary, static_cast<float>(v.x()), big);
      Append<std::int32_t>(binary, static_cast<std::int32_t>(v.y()), big);
    }
    EXPECT_EQ(Parse(binary, MeshFormat::kPly), kTetrahedron) << (big ? "big" : "little") << " endian";
    // Cut inside the last vertex.
    const std::string cut = binary.substr(0, binary.size() - 2);
    EXPECT_TRUE(ThrowsErrorWith([&] { (void)Parse(cut, MeshFormat::kPly); }, {"m: the body ends inside an element"}));
  }
}

// Found by mesh_fuzzer (fuzz/corpus/mesh/ply-list-before-xyz): a list property before x, y and
// z in the vertex element, whose values once shifted where x, y and z were looked up.
TEST(MeshFile, PlyListPropertyBeforeTheCoordinates) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty list uchar int ids\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n3 7 8 9 1 2 3\n0 4 5 6\n";
  EXPECT_EQ(Parse(ply, MeshFormat::kPly), (std::vector<Vector3>{{1, 2, 3}, {4, 5, 6}}));
}

TEST(MeshFile, PlyRefusals) {
  const std::string ascii = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n";
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Parse(ascii + "property float w\nend_header\n1 2 3\n", MeshFormat::kPly); },
                              {"m: the vertex element lacks x, y or z"}));
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Parse(ascii + "property float z\nend_header\n1 2\n", MeshFormat::kPly); },
                              {"m: line 8: vertex: expected a finite number, found the end of the file"}));
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Parse(ascii + "property float z\nend_header\n1 2 inf\n", MeshFormat::kPly); },
                              {"'inf'"}));
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Parse(ascii + "property quad z\nend_header\n", MeshFormat::kPly); },
                              {"m: line 6: property: unknown type 'quad'"}));
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Parse(ascii + "property float z\n", MeshFormat::kPly); },
                              {"found the end of the file"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("ply\nformat binary 1.0\n", MeshFormat::kPly); },
                              {"m: line 2: format: expected ascii, binary_little_endian or binary_big_endian"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("ply\nformat ascii 1.0\nelement face 2\nend_header\n", MeshFormat::kPly); },
                              {"m: the header declares no vertex element"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("OFF\n", MeshFormat::kPly); }, {"m: line 1: expected 'ply', found 'OFF'"}));
  // A count that the body cannot hold is refused before any vertex is read.
  EXPECT_TRUE(ThrowsErrorWith(
      [] {
        (void)Parse("ply\nformat binary_little_endian 1.0\nelement vertex 18446744073709551615\n"
                    "property float x\nproperty float y\nproperty float z\nend_header\n0000",
                    MeshFormat::kPly);
      },
      {"m: element vertex: 18446744073709551615 declared, more than the body's 4 bytes hold"}));
}

TEST(MeshFile, OffReadsTheFirstThreeNumbersOfEachVertexLine) {
  EXPECT_EQ(Parse("OFF\n# a tetrahedron\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
                  MeshFormat::kOff),
            kTetrahedron);
  EXPECT_EQ(Parse("COFF 4 4 6\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n0 0 1 9 9 9 255\n",
                  MeshFormat::kOff),
            kTetrahedron);
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("OFF\n4 4 6\n0 0 0\n1 0 0\n", MeshFormat::kOff); },
                              {"the file ends after 2 of 4 vertices"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("OFF\n-4 4 6\n", MeshFormat::kOff); },
                              {"m: line 2: vertex count: expected a count, found '-4'"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)Parse("ply\n", MeshFormat::kOff); },
                              {"m: line 1: expected OFF, COFF, NOFF or CNOFF, found 'ply'"}));
}

TEST(MeshFile, TheExtensionNamesTheFormat) {
  EXPECT_EQ(MeshFormatOf("a/b.obj"), MeshFormat::kObj);
  EXPECT_EQ(MeshFormatOf("PART.STL"), MeshFormat::kStl);
  EXPECT_EQ(MeshFormatOf("x.Ply"), MeshFormat::kPly);
  EXPECT_EQ(MeshFormatOf("x.off"), MeshFormat::kOff);
  EXPECT_TRUE(ThrowsErrorWith([] { (void)MeshFormatOf("part.dae"); },
                              {"part.dae: a mesh file's extension must be .obj, .stl, .ply or .off, not .dae"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)MeshFormatOf("part"); }, {"(it has none)"}));
}

TEST(MeshFile, LoadReadsTheFileItsExtensionNames) {
  const std::string path = WriteTestFile("tetra.STL", BinaryStl());
  EXPECT_EQ(LoadMeshVertices(path), kTetrahedron);
  EXPECT_TRUE(ThrowsErrorWith([] { (void)LoadMeshVertices(testing::TestPath("none.obj")); },
                              {"none.obj: cannot open mesh file"}));
  const std::string wrong = WriteTestFile("tetra.obj", BinaryStl());
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)LoadMeshVertices(wrong); }, {"tetra.obj", "no vertices"}));
}

}  // namespace
}  // namespace cfid::internal
