#include "cfid/io/scene.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include "cfid/common/error.hpp"
#include "cfid/model/contact.hpp"
#include "cfid/model/wrench.hpp"
#include "common/file_io.hpp"
#include "io/json_reader.hpp"
#include "io/mesh_file.hpp"
#include "io/parsers.hpp"

namespace cfid {
namespace {

using internal::AtField;
using internal::JsonField;
using internal::Quoted;

Vector3 ReadPoint(const JsonField& field) {
  const Vector3 p = field.Vector3Value();
  if (p.cwiseAbs().maxCoeff() > kMaxSceneCoordinate) {
    std::ostringstream out;
    out << "coordinates must be at most " << kMaxSceneCoordinate << " in magnitude";
    field.Fail(out.str());
  }
  return p;
}

std::vector<Vector3> ReadPoints(const JsonField& field) {
  const std::size_t n = field.RequireArray(/*non_empty=*/true);
  std::vector<Vector3> points;
  for (std::size_t i = 0; i < n; ++i) points.push_back(ReadPoint(field[i]));
  return points;
}

double ShortestEdge(const ConvexPolyhedron& shape) {
  double shortest = std::numeric_limits<double>::infinity();
  for (const PolyhedronEdge& e : shape.edges()) {
    shortest = std::min(shortest, (shape.vertices()[e.to] - shape.vertices()[e.from]).norm());
  }
  return shortest;
}

// A polyhedron is a `box` (lower and upper corners), a `mesh` file (the hull of its vertices, path
// relative to the scene file's folder), or `vertices` with optional `faces`.
ConvexPolyhedron ReadPolyhedron(const JsonField& field, std::initializer_list<const char*> keys,
                                const std::filesystem::path& folder) {
  field.RequireObject(keys);
  const int ways = field.Has("box") + field.Has("mesh") + field.Has("vertices");
  if (ways > 1) field.Fail("give one of box, mesh or vertices");
  if (field.Has("faces") && !field.Has("vertices")) field.FailAt("faces", "only with vertices");
  if (field.Has("box")) {
    const JsonField box = field["box"];
    box.RequireObject({"lower", "upper"});
    const Vector3 lower = ReadPoint(box["lower"]);
    const Vector3 upper = ReadPoint(box["upper"]);
    return AtField(box, [&] { return ConvexPolyhedron::Box(lower, upper); });
  }
  if (field.Has("mesh")) {
    const JsonField mesh = field["mesh"];
    const std::string file = (folder / mesh.String()).string();
    std::vector<Vector3> vertices;
    try {
      vertices = internal::LoadMeshVertices(file);
    } catch (const Error& e) {
      mesh.Fail(e.what());
    }
    try {
      return ConvexPolyhedron::FromVertices(vertices);
    } catch (const Error& e) {
      // Vertex indices count distinct vertices, not a file's lines, so name the vertex by where it is.
      std::string problem = e.what();
      std::size_t index = 0;
      if (std::sscanf(problem.c_str(), "vertices[%zu]", &index) == 1 && index < vertices.size()) {
        std::ostringstream at;
        at << "vertex (" << vertices[index].x() << ", " << vertices[index].y() << ", " << vertices[index].z()
           << ")";
        problem = at.str() + problem.substr(problem.find(']') + 1);
      }
      mesh.Fail(file + ": " + problem + " (a part must be convex)");
    }
  }
  if (!field.Has("vertices")) field.FailAt("vertices", "missing (give box, mesh or vertices)");
  std::vector<Vector3> vertices = ReadPoints(field["vertices"]);
  const auto faces_field = field.Optional("faces");
  if (!faces_field) return AtField(field, [&] { return ConvexPolyhedron::FromVertices(std::move(vertices)); });
  const std::size_t n = faces_field->RequireArray(/*non_empty=*/true);
  std::vector<std::vector<int>> faces;
  for (std::size_t j = 0; j < n; ++j) {
    const JsonField face = (*faces_field)[j];
    const std::size_t m = face.RequireArray(/*non_empty=*/true);
    std::vector<int> indices;
    for (std::size_t k = 0; k < m; ++k) {
      const long long index = face[k].Integer();
      if (index < 0 || index >= static_cast<long long>(vertices.size())) {
        face[k].Fail("vertex index " + std::to_string(index) + " out of range (" +
                     std::to_string(vertices.size()) + " vertices)");
      }
      indices.push_back(static_cast<int>(index));
    }
    faces.push_back(std::move(indices));
  }
  return AtField(field, [&] { return ConvexPolyhedron::FromFaces(std::move(vertices), faces); });
}

Vector3 ReadBounds(const JsonField& field) {
  const Vector3 bounds = field.Vector3Value();
  if ((bounds.array() < 0).any()) field.Fail("bounds must be >= 0");
  return bounds;
}

int ReadLevels(const JsonField& field, bool odd) {
  const long long levels = field.Integer();
  if (levels < 1 || levels > kMaxResolution || (odd && levels % 2 == 0)) {
    field.Fail(std::string("must be ") + (odd ? "an odd integer" : "an integer") + " in [1, " +
               std::to_string(kMaxResolution) + "] (got " + std::to_string(levels) + ")");
  }
  return static_cast<int>(levels);
}

// Part names appear in feature labels `NAME.f3`, joined by `~`, `+` and `@`.
bool ValidPartName(const std::string& name) {
  return !name.empty() && name != "W" && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

}  // namespace

double LargestTolerance(const Scene& scene) {
  double shortest = ShortestEdge(scene.object);
  for (const EnvironmentPart& part : scene.environment) shortest = std::min(shortest, ShortestEdge(part.shape));
  return kMaxToleranceFraction * shortest;
}

}  // namespace cfid

namespace cfid::internal {

Scene ParseScene(const std::string& text, const std::string& source, const std::filesystem::path& folder) {
  const nlohmann::json json = JsonField::Parse(text, source);
  const JsonField root(json, source);
  root.RequireObject(
      {"format", "defaults", "object", "environment", "pose", "uncertainty", "tolerance", "resolution"});
  const std::string format = root["format"].String();
  if (format != kSceneFormat) {
    root["format"].Fail("must be \"" + std::string(kSceneFormat) + "\" (got " + Quoted(format) + ")");
  }
  Scene scene{ReadPolyhedron(root["object"], {"vertices", "faces", "box", "mesh", "center_of_gravity"}, folder)};

  const JsonField defaults = root["defaults"];
  defaults.RequireObject({"mu", "pyramid_sides"});
  scene.mu = internal::ReadFriction(defaults["mu"]);
  if (const auto sides = defaults.Optional("pyramid_sides")) scene.pyramid_sides = internal::ReadPyramidSides(*sides);
  {
    // Every generated contact gets these, so the contact's rules (mu at most kMaxFriction, a
    // pyramid with some depth) are checked here, at defaults, not at a contact the file lacks.
    Contact contact;
    contact.mu = scene.mu;
    contact.pyramid_sides = scene.pyramid_sides;
    const std::string problem = ContactProblem(contact);  // "mu: too large ..."
    if (!problem.empty()) defaults.FailAtNamedField(problem);
  }

  const JsonField object = root["object"];
  scene.center_of_gravity = ReadPoint(object["center_of_gravity"]);

  const JsonField environment = root["environment"];
  const std::size_t parts = environment.RequireArray(/*non_empty=*/true);
  std::set<std::string> names;
  for (std::size_t k = 0; k < parts; ++k) {
    const JsonField part = environment[k];
    ConvexPolyhedron shape = ReadPolyhedron(part, {"name", "vertices", "faces", "box", "mesh"}, folder);
    std::string name = parts == 1 ? "E" : "E" + std::to_string(k + 1);
    if (const auto given = part.Optional("name")) {
      name = given->String();
      if (!ValidPartName(name)) {
        given->Fail("must be letters, digits, '_' or '-', and not \"W\" (got " + Quoted(name) + ")");
      }
    }
    if (!names.insert(name).second) part.FailAt("name", "duplicate part name " + Quoted(name));
    scene.environment.push_back({name, std::move(shape)});
  }

  const JsonField pose = root["pose"];
  pose.RequireObject({"rotation", "translation"});
  scene.nominal.translation = ReadPoint(pose["translation"]);
  if (const auto rotation = pose.Optional("rotation")) {
    scene.nominal.rotation = rotation->Matrix3Value();
    // The one check of a rotation matrix, shared with the sensor frame.
    (void)AtField(*rotation, [&] { return SensorFrame(scene.nominal.rotation, Vector3::Zero()); });
  }

  if (const auto uncertainty = root.Optional("uncertainty")) {
    uncertainty->RequireObject({"translation", "rotation"});
    if (const auto t = uncertainty->Optional("translation")) scene.uncertainty.translation = ReadBounds(*t);
    if (const auto r = uncertainty->Optional("rotation")) {
      scene.uncertainty.rotation = ReadBounds(*r);
      if (scene.uncertainty.rotation.maxCoeff() > kMaxRotationBound) {
        std::ostringstream out;
        out << "rotation bounds must be at most " << kMaxRotationBound << " rad (got "
            << scene.uncertainty.rotation.maxCoeff() << ")";
        r->Fail(out.str());
      }
    }
  }
  const double largest = LargestTolerance(scene);
  if (const auto tolerance = root.Optional("tolerance")) {
    scene.tolerance = tolerance->Number();
    if (!(scene.tolerance > 0)) tolerance->Fail("must be > 0");
  }
  if (!(scene.tolerance < largest)) {
    std::ostringstream out;
    out << "must be below " << kMaxToleranceFraction << " times the shortest edge of W and E, " << largest
        << " here (got " << scene.tolerance << ")";
    root.FailAt("tolerance", out.str());
  }
  if (const auto resolution = root.Optional("resolution")) {
    resolution->RequireObject({"rotation", "translation"});
    if (const auto r = resolution->Optional("rotation")) scene.resolution.rotation_levels = ReadLevels(*r, true);
    if (const auto t = resolution->Optional("translation")) {
      scene.resolution.translation_samples = ReadLevels(*t, false);
    }
  }
  return scene;
}

}  // namespace cfid::internal

namespace cfid {

Scene LoadScene(const std::string& path) {
  return internal::ParseScene(internal::ReadWholeFile(path, ""), path,
                              std::filesystem::path(path).parent_path());
}

}  // namespace cfid
