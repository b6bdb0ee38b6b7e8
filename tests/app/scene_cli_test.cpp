// `cfid hypothesize` as a real process (docs/hypothesis.md, docs/file-formats.md): the bundled
// scene gives a hypotheses file that `cfid compile` accepts; a bad scene file or a bad argument
// gives exit status 2, nothing on stdout, no output file, and one stderr line `cfid: error: ...`
// that names the file, the field and the problem. Every bad scene is the bundled example with one
// change, so that each test fails for the reason it names.

#include <array>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_cfid.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using nlohmann::json;
using testing::Describe;
using testing::FailsWith;
using testing::Outcome;
using testing::ReadTestFile;
using testing::ReplacedOnce;
using testing::RunCfid;
using testing::TestPath;
using testing::WriteTestFile;

const std::string kExampleScene = std::string(CFID_SOURCE_DIR) + "/examples/scenes/block-on-plate.json";

// Pieces of the example's text that the tests change.
constexpr const char* kObjectBox = R"("box": { "lower": [-1.25, -4.12, -5.0], "upper": [1.25, 4.12, 5.0] },)";
constexpr const char* kPlate =
    R"({ "name": "plate", "box": { "lower": [-20, -20, -1], "upper": [20, 20, 0] } })";
constexpr const char* kIdentity = R"("rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]])";
// A tetrahedron's vertices, to stand in for the object's box.
constexpr const char* kTetrahedron = R"("vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],)";

std::string ExampleText() { return ReadTestFile(kExampleScene); }

// The example with `from` (which occurs once) replaced by `to`, written to the test's folder.
std::string SceneWith(const std::string& from, const std::string& to) {
  return WriteTestFile("scene.json", testing::ReplacedOnce(ExampleText(), from, to));
}

// The object given by `vertices_and_faces` (JSON members ending in a comma) instead of its box.
std::string SceneWithObject(const std::string& vertices_and_faces) {
  return SceneWith(kObjectBox, vertices_and_faces);
}

std::string OutputPath() { return TestPath("hypotheses.json"); }

// `cfid hypothesize scene -o OutputPath() extra...` fails cleanly (FailsWith), with a message
// that begins `cfid: error: SCENE: FIELD` and holds every string of `problem`, and writes no
// output file. `field` empty: only the scene's path is required after "cfid: error: ".
::testing::AssertionResult HypothesizeFails(const std::string& scene, const std::string& field,
                                            const std::vector<std::string>& problem,
                                            const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"hypothesize", scene, "-o", OutputPath()};
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<std::string> parts = {"cfid: error: " + scene + ": " + field};
  parts.insert(parts.end(), problem.begin(), problem.end());
  ::testing::AssertionResult result = FailsWith(args, parts);
  if (!result) return result;
  if (std::filesystem::exists(OutputPath())) {
    return ::testing::AssertionFailure() << "wrote " << OutputPath() << " although it failed";
  }
  return result;
}

// A bad command line for a good scene: exit status 2 and one line naming `option` and `problem`.
::testing::AssertionResult ArgumentsFail(const std::vector<std::string>& extra, const std::string& option,
                                         const std::string& problem) {
  std::vector<std::string> args = {"hypothesize", kExampleScene, "-o", OutputPath()};
  args.insert(args.end(), extra.begin(), extra.end());
  ::testing::AssertionResult result = FailsWith(args, {"cfid: error: " + option, problem});
  if (!result) return result;
  if (std::filesystem::exists(OutputPath())) {
    return ::testing::AssertionFailure() << "wrote " << OutputPath() << " although it failed";
  }
  return result;
}

// The lines of `text`.
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// ---------------------------------------------------------------------------------------------
// Success

TEST(SceneCli, BundledExampleWritesHypothesesThatCompile) {
  const std::vector<std::string> args = {"hypothesize", kExampleScene, "-o", OutputPath()};
  const Outcome o = RunCfid(args);
  ASSERT_TRUE(o.exited && o.status == 0) << Describe(args, o);
  EXPECT_EQ(o.err, "");
  ASSERT_FALSE(o.out.empty());
  EXPECT_EQ(o.out.back(), '\n');
  const std::vector<std::string> lines = Lines(o.out);
  ASSERT_EQ(lines.size(), 1u) << o.out;
  EXPECT_EQ(lines[0].rfind("cfid: 9 orientations", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find(OutputPath()), std::string::npos) << lines[0];

  ASSERT_TRUE(std::filesystem::exists(OutputPath()));
  json hypotheses;
  try {
    hypotheses = json::parse(ReadTestFile(OutputPath()));
  } catch (const json::exception& e) {
    FAIL() << OutputPath() << " is not JSON: " << e.what();
  }
  ASSERT_TRUE(hypotheses.is_object());
  EXPECT_EQ(hypotheses.value("format", ""), "cfid-hypotheses/1");
  ASSERT_TRUE(hypotheses.contains("hypotheses") && hypotheses["hypotheses"].is_array());
  const std::size_t count = hypotheses["hypotheses"].size();
  EXPECT_GT(count, 0u);
  // The summary's count is the file's.
  EXPECT_NE(lines[0].find("wrote " + std::to_string(count) + " hypotheses"), std::string::npos) << lines[0];
  // The scene's friction defaults are carried over.
  EXPECT_EQ(hypotheses["defaults"], json::parse(R"({"mu": 0.3, "pyramid_sides": 8})"));

  const std::string library = TestPath("block.cfidlib");
  const std::vector<std::string> compile = {"compile", OutputPath(), "-o", library};
  const Outcome c = RunCfid(compile);
  EXPECT_TRUE(c.exited && c.status == 0) << Describe(compile, c);
  EXPECT_EQ(testing::WithoutProgress(c.err), "") << Describe(compile, c);
  EXPECT_TRUE(std::filesystem::exists(library));
}

TEST(SceneCli, ResolutionOptionOverridesTheScenes) {
  const std::vector<std::string> args = {"hypothesize", kExampleScene, "-o", OutputPath(), "--resolution", "1"};
  const Outcome o = RunCfid(args);
  ASSERT_TRUE(o.exited && o.status == 0) << Describe(args, o);
  EXPECT_EQ(o.out.rfind("cfid: 1 orientation", 0), 0u) << o.out;
  EXPECT_TRUE(std::filesystem::exists(OutputPath()));
}

TEST(SceneCli, FailureLeavesAnExistingOutputFileAlone) {
  const std::string output = WriteTestFile("hypotheses.json", "previous contents");
  const std::string scene = SceneWith(R"("tolerance": 1e-6,)", R"("tolerance": 0,)");
  const std::vector<std::string> args = {"hypothesize", scene, "-o", output};
  EXPECT_TRUE(FailsWith(args, {scene, "tolerance"}));
  EXPECT_EQ(ReadTestFile(output), "previous contents");
}

// ---------------------------------------------------------------------------------------------
// The file as a whole

TEST(SceneCli, MissingSceneFile) {
  EXPECT_TRUE(HypothesizeFails(TestPath("no-such-scene.json"), "", {"cannot open", "No such file"}));
}

TEST(SceneCli, SceneIsADirectory) {
  EXPECT_TRUE(HypothesizeFails(testing::TestDir(), "", {"cannot read"}));
}

TEST(SceneCli, MalformedJson) {
  const std::string scene = SceneWith(R"("tolerance": 1e-6,)", R"("tolerance": 1e-6)");
  EXPECT_TRUE(HypothesizeFails(scene, "invalid JSON", {"line 14"}));
}

TEST(SceneCli, EmptyFile) {
  EXPECT_TRUE(HypothesizeFails(WriteTestFile("scene.json", ""), "invalid JSON", {}));
}

TEST(SceneCli, TopLevelNotAnObject) {
  EXPECT_TRUE(HypothesizeFails(WriteTestFile("scene.json", "[1, 2]"), "top level", {"object"}));
}

TEST(SceneCli, WrongFormatTag) {
  const std::string scene = SceneWith(R"("cfid-scene/1")", R"("cfid-hypotheses/1")");
  EXPECT_TRUE(HypothesizeFails(scene, "format", {"cfid-scene/1", "cfid-hypotheses/1"}));
}

TEST(SceneCli, UnknownTopLevelField) {
  const std::string scene = SceneWith(R"("tolerance": 1e-6,)", R"("tolerance": 1e-6, "tolerence": 1,)");
  EXPECT_TRUE(HypothesizeFails(scene, "top level", {"unknown field", "tolerence"}));
}

TEST(SceneCli, DuplicateField) {
  const std::string scene = SceneWith(R"("tolerance": 1e-6,)", R"("tolerance": 1e-6, "tolerance": 1e-3,)");
  EXPECT_TRUE(HypothesizeFails(scene, "tolerance", {"duplicate"}));
}

TEST(SceneCli, UnknownFieldInsideObject) {
  const std::string scene =
      SceneWith(R"("center_of_gravity": [0, 0, 0])", R"("center_of_gravity": [0, 0, 0], "mass": 2)");
  EXPECT_TRUE(HypothesizeFails(scene, "object", {"unknown field", "mass"}));
}

TEST(SceneCli, UnknownFieldInsideBox) {
  const std::string scene =
      SceneWith(R"("upper": [20, 20, 0] })", R"("upper": [20, 20, 0], "size": 1 })");
  EXPECT_TRUE(HypothesizeFails(scene, "environment[0].box", {"unknown field", "size"}));
}

TEST(SceneCli, MissingCenterOfGravity) {
  const std::string scene = SceneWith(",\n    \"center_of_gravity\": [0, 0, 0]", "");
  EXPECT_TRUE(HypothesizeFails(scene, "object.center_of_gravity", {"missing"}));
}

TEST(SceneCli, MissingDefaults) {
  const std::string scene = SceneWith(R"("defaults": { "mu": 0.3, "pyramid_sides": 8 },)", "");
  EXPECT_TRUE(HypothesizeFails(scene, "defaults", {"missing"}));
}

TEST(SceneCli, NonFiniteNumber) {
  const std::string scene = SceneWith(R"("translation": [0, 0, 5])", R"("translation": [0, 0, 1e999])");
  EXPECT_TRUE(HypothesizeFails(scene, "pose.translation[2]", {"finite"}));
}

TEST(SceneCli, NumberOfTheWrongType) {
  const std::string scene = SceneWith(R"("tolerance": 1e-6,)", R"("tolerance": "small",)");
  EXPECT_TRUE(HypothesizeFails(scene, "tolerance", {"must be a number"}));
}

// ---------------------------------------------------------------------------------------------
// Polyhedra. ConvexPolyhedron's own message names `vertices[i]` or `faces[j]`; the loader puts
// the polyhedron's field before it, so both appear.

TEST(SceneCli, FewerThanFourVertices) {
  const std::string scene = SceneWithObject(R"("vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],)");
  EXPECT_TRUE(HypothesizeFails(scene, "object", {"vertices", "at least 4"}));
}

TEST(SceneCli, CoplanarObjectVertices) {
  const std::string scene = SceneWithObject(R"("vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]],)");
  EXPECT_TRUE(HypothesizeFails(scene, "object", {"vertices", "coplanar"}));
}

TEST(SceneCli, ObjectVertexInsideTheHull) {
  const std::string scene =
      SceneWithObject(R"("vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0.1, 0.1, 0.1]],)");
  EXPECT_TRUE(HypothesizeFails(scene, "object", {"vertices[4]", "not a vertex of the convex hull"}));
}

TEST(SceneCli, EnvironmentVertexInsideTheHull) {
  const std::string scene = SceneWith(
      R"("box": { "lower": [-20, -20, -1], "upper": [20, 20, 0] })",
      R"("vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0.1, 0.1, 0.1]])");
  EXPECT_TRUE(HypothesizeFails(scene, "environment[0]", {"vertices[4]", "not a vertex"}));
}

TEST(SceneCli, FacesThatAreNotTheHullsFacets) {
  const std::string scene = SceneWithObject(std::string(kTetrahedron) +
                                            R"( "faces": [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2]],)");
  EXPECT_TRUE(HypothesizeFails(scene, "object", {"faces[3]", "not a facet"}));
}

TEST(SceneCli, FacesMissingAFacet) {
  const std::string scene =
      SceneWithObject(std::string(kTetrahedron) + R"( "faces": [[0, 1, 2], [0, 1, 3], [0, 2, 3]],)");
  EXPECT_TRUE(HypothesizeFails(scene, "object", {"faces", "no face covers"}));
}

TEST(SceneCli, FaceIndexOutOfRange) {
  const std::string scene = SceneWithObject(std::string(kTetrahedron) +
                                            R"( "faces": [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 4]],)");
  EXPECT_TRUE(HypothesizeFails(scene, "object.faces[3][2]", {"out of range"}));
}

TEST(SceneCli, NegativeFaceIndex) {
  const std::string scene = SceneWithObject(std::string(kTetrahedron) +
                                            R"( "faces": [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, -1]],)");
  EXPECT_TRUE(HypothesizeFails(scene, "object.faces[3][2]", {"out of range"}));
}

TEST(SceneCli, BothBoxAndVertices) {
  const std::string scene = SceneWithObject(std::string(kObjectBox) + " " + kTetrahedron);
  EXPECT_TRUE(HypothesizeFails(scene, "object", {"one of box, mesh or vertices"}));
}

// The paper's block as an ASCII STL file: two triangles per face, every vertex repeated.
std::string BlockStl() {
  const double x = 1.25, y = 4.12, z = 5;
  const std::vector<std::vector<std::array<double, 3>>> quads = {
      {{-x, -y, -z}, {-x, y, -z}, {x, y, -z}, {x, -y, -z}}, {{-x, -y, z}, {x, -y, z}, {x, y, z}, {-x, y, z}},
      {{-x, -y, -z}, {x, -y, -z}, {x, -y, z}, {-x, -y, z}}, {{-x, y, -z}, {-x, y, z}, {x, y, z}, {x, y, -z}},
      {{-x, -y, -z}, {-x, -y, z}, {-x, y, z}, {-x, y, -z}}, {{x, -y, -z}, {x, y, -z}, {x, y, z}, {x, -y, z}}};
  std::ostringstream out;
  out << "solid block\n";
  for (const auto& q : quads) {
    for (const std::array<int, 3>& t : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}}) {
      out << " facet normal 0 0 0\n  outer loop\n";
      for (int i : t) out << "   vertex " << q[i][0] << " " << q[i][1] << " " << q[i][2] << "\n";
      out << "  endloop\n endfacet\n";
    }
  }
  out << "endsolid block\n";
  return out.str();
}

TEST(SceneCli, MeshFileGivesTheSameFormationsAsTheBox) {
  WriteTestFile("block.stl", BlockStl());
  WriteTestFile("plate.obj",
                "v -20 -20 -1\nv 20 -20 -1\nv -20 20 -1\nv 20 20 -1\nv -20 -20 0\nv 20 -20 0\nv -20 20 0\n"
                "v 20 20 0\nf 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n");
  std::string text = testing::ReplacedOnce(ExampleText(), kObjectBox, R"("mesh": "block.stl",)");
  text = testing::ReplacedOnce(text, R"("box": { "lower": [-20, -20, -1], "upper": [20, 20, 0] })",
                               R"("mesh": "plate.obj")");
  const std::string scene = WriteTestFile("scene.json", text);
  const Outcome o = RunCfid({"hypothesize", scene, "-o", OutputPath()});
  ASSERT_TRUE(o.exited && o.status == 0) << Describe({"hypothesize", scene}, o);
  EXPECT_EQ(o.err, "");
  const json h = json::parse(ReadTestFile(OutputPath()));
  ASSERT_EQ(h["hypotheses"].size(), 9u);
  // Face-face first, its four contacts at the block's bottom corners (STL is single precision).
  const json& face_face = h["hypotheses"][0];
  ASSERT_EQ(face_face["contacts"].size(), 4u) << face_face.dump();
  for (const json& c : face_face["contacts"]) {
    EXPECT_NEAR(std::abs(c["point"][0].get<double>()), 1.25, 1e-6) << c.dump();
    EXPECT_NEAR(std::abs(c["point"][1].get<double>()), 4.12, 1e-6) << c.dump();
    EXPECT_NEAR(c["point"][2].get<double>(), -5, 1e-6) << c.dump();
    EXPECT_EQ(c["normal"], json::array({0.0, 0.0, 1.0})) << c.dump();
  }
}

TEST(SceneCli, MissingMeshFile) {
  const std::string scene = SceneWithObject(R"("mesh": "no-such.stl",)");
  EXPECT_TRUE(HypothesizeFails(scene, "object.mesh", {"no-such.stl: cannot open mesh file"}));
}

TEST(SceneCli, MeshFileOfAFormatCfidDoesNotRead) {
  WriteTestFile("part.dae", "<COLLADA/>");
  const std::string scene = SceneWithObject(R"("mesh": "part.dae",)");
  EXPECT_TRUE(HypothesizeFails(scene, "object.mesh", {"part.dae: a mesh file's extension must be .obj, .stl, .ply or .off"}));
}

TEST(SceneCli, CorruptMeshFile) {
  WriteTestFile("corrupt.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 1 2\n");
  const std::string scene = SceneWithObject(R"("mesh": "corrupt.stl",)");
  EXPECT_TRUE(HypothesizeFails(scene, "object.mesh", {"corrupt.stl: line 4: vertex: expected a finite number"}));
}

// A tetrahedron with a fifth vertex pushed inside: the mesh is not convex.
TEST(SceneCli, NonConvexMesh) {
  WriteTestFile("dent.obj",
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 0.2 0.2 0.2\n"
                "f 1 3 2\nf 1 2 5\nf 2 4 5\nf 4 1 5\nf 1 4 3\nf 2 3 4\n");
  const std::string scene = SceneWithObject(R"("mesh": "dent.obj",)");
  EXPECT_TRUE(HypothesizeFails(scene, "object.mesh", {"dent.obj: vertex (0.2, 0.2, 0.2): not a vertex of the convex hull", "must be convex"}));
}

TEST(SceneCli, NeitherBoxNorVertices) {
  const std::string scene = SceneWithObject("");
  EXPECT_TRUE(HypothesizeFails(scene, "object.vertices", {"missing"}));
}

TEST(SceneCli, BoxLowerEqualToUpper) {
  const std::string scene = SceneWith(R"("upper": [20, 20, 0])", R"("upper": [20, 20, -1])");
  EXPECT_TRUE(HypothesizeFails(scene, "environment[0].box", {"lower[2]", "not below"}));
}

TEST(SceneCli, BoxLowerAboveUpper) {
  const std::string scene = SceneWith(R"("upper": [1.25, 4.12, 5.0])", R"("upper": [-2, 4.12, 5.0])");
  EXPECT_TRUE(HypothesizeFails(scene, "object.box", {"lower[0]", "not below"}));
}

// ---------------------------------------------------------------------------------------------
// The environment

TEST(SceneCli, DuplicatePartName) {
  const std::string scene = SceneWith(
      kPlate, std::string(kPlate) +
                  R"(, { "name": "plate", "box": { "lower": [30, 30, -1], "upper": [40, 40, 0] } })");
  EXPECT_TRUE(HypothesizeFails(scene, "environment[1].name", {"duplicate", "\"plate\""}));
}

TEST(SceneCli, PartNamedW) {
  const std::string scene = SceneWith(R"("name": "plate")", R"("name": "W")");
  EXPECT_TRUE(HypothesizeFails(scene, "environment[0].name", {"not \"W\"", "(got \"W\")"}));
}

TEST(SceneCli, PartNameWithAPlus) {
  const std::string scene = SceneWith(R"("name": "plate")", R"("name": "pl+ate")");
  EXPECT_TRUE(HypothesizeFails(scene, "environment[0].name", {"letters, digits", "pl+ate"}));
}

TEST(SceneCli, EmptyPartName) {
  const std::string scene = SceneWith(R"("name": "plate")", R"("name": "")");
  EXPECT_TRUE(HypothesizeFails(scene, "environment[0].name", {"(got \"\")"}));
}

TEST(SceneCli, EmptyEnvironment) {
  const std::string scene = SceneWith(kPlate, "");
  EXPECT_TRUE(HypothesizeFails(scene, "environment", {"must not be empty"}));
}

// ---------------------------------------------------------------------------------------------
// The pose and its uncertainty

TEST(SceneCli, ScaledRotation) {
  const std::string scene = SceneWith(kIdentity, R"("rotation": [[2, 0, 0], [0, 2, 0], [0, 0, 2]])");
  EXPECT_TRUE(HypothesizeFails(scene, "pose.rotation", {"not a rotation"}));
}

TEST(SceneCli, ReflectionIsNotARotation) {
  const std::string scene = SceneWith(kIdentity, R"("rotation": [[1, 0, 0], [0, 1, 0], [0, 0, -1]])");
  EXPECT_TRUE(HypothesizeFails(scene, "pose.rotation", {"not a rotation", "det"}));
}

TEST(SceneCli, RotationOfTheWrongShape) {
  const std::string scene = SceneWith(kIdentity, R"("rotation": [[1, 0, 0], [0, 1, 0]])");
  EXPECT_TRUE(HypothesizeFails(scene, "pose.rotation", {"3 rows of 3"}));
}

TEST(SceneCli, NegativeTranslationBound) {
  const std::string scene =
      SceneWith(R"("translation": [0.5, 0.5, 0.1])", R"("translation": [0.5, -0.5, 0.1])");
  EXPECT_TRUE(HypothesizeFails(scene, "uncertainty.translation", {">= 0"}));
}

TEST(SceneCli, NegativeRotationBound) {
  const std::string scene = SceneWith(R"("rotation": [0.01, 0.01, 0])", R"("rotation": [0.01, -0.01, 0])");
  EXPECT_TRUE(HypothesizeFails(scene, "uncertainty.rotation", {">= 0"}));
}

TEST(SceneCli, RotationBoundAboveHalfARadian) {
  const std::string scene = SceneWith(R"("rotation": [0.01, 0.01, 0])", R"("rotation": [0.01, 0.6, 0])");
  EXPECT_TRUE(HypothesizeFails(scene, "uncertainty.rotation", {"at most 0.5", "0.6"}));
}

// ---------------------------------------------------------------------------------------------
// Resolution, tolerance and friction in the file

TEST(SceneCli, EvenRotationResolution) {
  const std::string scene = SceneWith(R"("rotation": 3,)", R"("rotation": 4,)");
  EXPECT_TRUE(HypothesizeFails(scene, "resolution.rotation", {"odd", "got 4"}));
}

TEST(SceneCli, RotationResolutionAboveTheMaximum) {
  const std::string scene = SceneWith(R"("rotation": 3,)", R"("rotation": 103,)");
  EXPECT_TRUE(HypothesizeFails(scene, "resolution.rotation", {"[1, 101]", "got 103"}));
}

TEST(SceneCli, FractionalRotationResolution) {
  const std::string scene = SceneWith(R"("rotation": 3,)", R"("rotation": 3.5,)");
  EXPECT_TRUE(HypothesizeFails(scene, "resolution.rotation", {"integer"}));
}

TEST(SceneCli, ZeroTranslationResolution) {
  const std::string scene = SceneWith(R"("translation": 5 })", R"("translation": 0 })");
  EXPECT_TRUE(HypothesizeFails(scene, "resolution.translation", {"[1, 101]", "got 0"}));
}

TEST(SceneCli, ZeroTolerance) {
  const std::string scene = SceneWith(R"("tolerance": 1e-6,)", R"("tolerance": 0,)");
  EXPECT_TRUE(HypothesizeFails(scene, "tolerance", {"> 0"}));
}

TEST(SceneCli, NegativeTolerance) {
  const std::string scene = SceneWith(R"("tolerance": 1e-6,)", R"("tolerance": -1e-6,)");
  EXPECT_TRUE(HypothesizeFails(scene, "tolerance", {"> 0"}));
}

TEST(SceneCli, NegativeFriction) {
  const std::string scene = SceneWith(R"("mu": 0.3)", R"("mu": -0.1)");
  EXPECT_TRUE(HypothesizeFails(scene, "defaults.mu", {">= 0", "-0.1"}));
}

// The contacts' own limits on mu, which every generated contact gets: refused at defaults.mu,
// not at a contact of a hypotheses file never written.
TEST(SceneCli, FrictionAboveTheContactsMaximum) {
  const std::string scene = SceneWith(R"("mu": 0.3)", R"("mu": 2000)");
  EXPECT_TRUE(HypothesizeFails(scene, "defaults.mu", {"too large", "2000"}));
}

TEST(SceneCli, FrictionTooSmallForThePyramid) {
  const std::string scene = SceneWith(R"("mu": 0.3)", R"("mu": 1e-9)");
  EXPECT_TRUE(HypothesizeFails(scene, "defaults.mu", {"too small", "8-sided"}));
}

TEST(SceneCli, TwoPyramidSides) {
  const std::string scene = SceneWith(R"("pyramid_sides": 8)", R"("pyramid_sides": 2)");
  EXPECT_TRUE(HypothesizeFails(scene, "defaults.pyramid_sides", {"got 2"}));
}

// ---------------------------------------------------------------------------------------------
// A valid file that yields nothing, and an output that cannot be written

TEST(SceneCli, EnvironmentOutOfReach) {
  // The block's bottom at z = 45, the plate's top at 0, with 0.1 of vertical uncertainty.
  const std::string scene = SceneWith(R"("translation": [0, 0, 5])", R"("translation": [0, 0, 50])");
  EXPECT_TRUE(HypothesizeFails(scene, "", {"no pose within the uncertainty"}));
}

TEST(SceneCli, OutputInAMissingDirectory) {
  const std::string output = TestPath("no-such-dir/hypotheses.json");
  const std::vector<std::string> args = {"hypothesize", kExampleScene, "-o", output};
  EXPECT_TRUE(FailsWith(args, {"cfid: error: " + output + ": ", "cannot"}));
  EXPECT_FALSE(std::filesystem::exists(TestPath("no-such-dir")));
}

TEST(SceneCli, OutputIsADirectory) {
  const std::string output = TestPath("out");
  std::filesystem::create_directories(output);
  const std::vector<std::string> args = {"hypothesize", kExampleScene, "-o", output};
  EXPECT_TRUE(FailsWith(args, {"cfid: error: " + output + ": ", "cannot write"}));
}

// ---------------------------------------------------------------------------------------------
// The command line. CLI11's parse errors reach main's handler, which prints them as one
// `cfid: error: ... (see cfid --help)` line and exits with 2, like every other bad input.

TEST(SceneCli, EvenResolutionOption) { EXPECT_TRUE(ArgumentsFail({"--resolution", "4"}, "--resolution", "odd")); }

TEST(SceneCli, ResolutionOptionOutOfRange) {
  EXPECT_TRUE(ArgumentsFail({"--resolution", "0"}, "--resolution", "range"));
  EXPECT_TRUE(ArgumentsFail({"--resolution", "103"}, "--resolution", "range"));
  EXPECT_TRUE(ArgumentsFail({"--resolution", "abc"}, "--resolution", "abc"));
  EXPECT_TRUE(ArgumentsFail({"--resolution", "99999999999"}, "--resolution", "range"));
}

TEST(SceneCli, TranslationSamplesOptionOutOfRange) {
  EXPECT_TRUE(ArgumentsFail({"--translation-samples", "0"}, "--translation-samples", "range"));
}

TEST(SceneCli, ToleranceNotWellBelowTheShortestEdge) {
  // The plate is 1 thick: its shortest edge is 1, so the tolerance must be below 0.01.
  const std::string scene = SceneWith(R"("tolerance": 1e-6)", R"("tolerance": 0.5)");
  EXPECT_TRUE(HypothesizeFails(scene, "tolerance", {"shortest edge", "0.01"}));
}

TEST(SceneCli, ToleranceOptionNotWellBelowTheShortestEdge) {
  EXPECT_TRUE(FailsWith({"hypothesize", kExampleScene, "-o", OutputPath(), "--tolerance", "0.02"},
                        {"--tolerance", "shortest edge"}));
}

TEST(SceneCli, CoordinateTooLarge) {
  const std::string scene = SceneWith(R"("translation": [0, 0, 5])", R"("translation": [0, 0, 5e12])");
  EXPECT_TRUE(HypothesizeFails(scene, "pose.translation", {"at most 1e+12"}));
}

TEST(SceneCli, OrientationGridTooLarge) {
  // 51 levels on each of three axes: 132,651 orientations.
  const std::string scene = SceneWith(R"("rotation": [0.01, 0.01, 0])", R"("rotation": [0.01, 0.01, 0.01])");
  EXPECT_TRUE(FailsWith({"hypothesize", scene, "-o", OutputPath(), "--resolution", "51"},
                        {scene, "132651 orientations", "at most 100000"}));
}

TEST(SceneCli, ToleranceOptionNotPositive) {
  EXPECT_TRUE(ArgumentsFail({"--tolerance", "0"}, "--tolerance", "> 0"));
  EXPECT_TRUE(ArgumentsFail({"--tolerance", "-1e-6"}, "--tolerance", "> 0"));
}

TEST(SceneCli, ToleranceOptionNotFinite) {
  EXPECT_TRUE(ArgumentsFail({"--tolerance", "nan"}, "--tolerance", "finite"));
  EXPECT_TRUE(ArgumentsFail({"--tolerance", "inf"}, "--tolerance", "finite"));
  EXPECT_TRUE(ArgumentsFail({"--tolerance", "1e999"}, "--tolerance", "finite"));
}

TEST(SceneCli, MissingOutputOption) {
  EXPECT_TRUE(FailsWith({"hypothesize", kExampleScene}, {"cfid: error: ", "--output", "required"}));
}

TEST(SceneCli, MissingSceneArgument) {
  EXPECT_TRUE(FailsWith({"hypothesize", "-o", OutputPath()}, {"cfid: error: ", "scene", "required"}));
  EXPECT_FALSE(std::filesystem::exists(OutputPath()));
}

TEST(SceneCli, UnknownOption) { EXPECT_TRUE(ArgumentsFail({"--bogus"}, "", "--bogus")); }

}  // namespace
}  // namespace cfid
