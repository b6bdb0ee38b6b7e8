// Convex polyhedra from points (qhull), from faces checked against the hull, and boxes.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cfid/common/error.hpp"
#include "cfid/model/polyhedron.hpp"
#include "support/eigen_compare.hpp"

namespace cfid {
namespace {

using testing::CompareMatrices;

constexpr double kTolerance = 1e-12;

// The unit cube's corners in Box's numbering: bit a of i selects 1 on axis a.
std::vector<Vector3> CubeCorners() {
  std::vector<Vector3> corners;
  for (int i = 0; i < 8; ++i) corners.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  return corners;
}

// The message of the cfid::Error that `f` throws, or a failure if it throws none.
std::string ErrorMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no cfid::Error thrown";
  return "";
}

::testing::AssertionResult StartsWith(const std::string& text, const std::string& prefix) {
  if (text.rfind(prefix, 0) == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not start with \"" << prefix
                                       << "\"";
}

// Every invariant the class documents, checked from the outside.
void ExpectWellFormed(const ConvexPolyhedron& p) {
  const auto& vertices = p.vertices();
  const auto& faces = p.faces();
  const auto& edges = p.edges();
  ASSERT_GE(vertices.size(), 4u);
  const Vector3 inside = p.VertexCentroid();
  std::vector<int> faces_at_vertex(vertices.size(), 0);
  for (std::size_t j = 0; j < faces.size(); ++j) {
    const PolyhedronFace& face = faces[j];
    SCOPED_TRACE("face " + std::to_string(j));
    ASSERT_GE(face.vertices.size(), 3u);
    EXPECT_NEAR(face.normal.norm(), 1.0, kTolerance);
    EXPECT_LT(face.normal.dot(inside), face.offset - 1e-9);  // outward
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      EXPECT_LE(face.normal.dot(vertices[i]), face.offset + kTolerance) << "vertex " << i;
    }
    const std::size_t n = face.vertices.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Vector3& a = vertices[face.vertices[k]];
      const Vector3& b = vertices[face.vertices[(k + 1) % n]];
      const Vector3& c = vertices[face.vertices[(k + 2) % n]];
      EXPECT_NEAR(face.normal.dot(a), face.offset, kTolerance);
      // Counter-clockwise around the normal: every turn is to the left, and strictly (no vertex
      // inside an edge).
      EXPECT_GT((b - a).cross(c - b).dot(face.normal), 1e-9) << "at position " << k;
      ++faces_at_vertex[face.vertices[k]];
    }
  }
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    EXPECT_GE(faces_at_vertex[i], 3) << "vertex " << i;
  }

  // Edges in order of first appearance walking the faces, each face from its first vertex.
  std::vector<std::pair<int, int>> first_seen;
  std::set<std::pair<int, int>> seen;
  std::map<std::pair<int, int>, int> directed;  // (a, b) -> the face listing a then b
  for (std::size_t j = 0; j < faces.size(); ++j) {
    const std::vector<int>& ccw = faces[j].vertices;
    for (std::size_t k = 0; k < ccw.size(); ++k) {
      const int a = ccw[k];
      const int b = ccw[(k + 1) % ccw.size()];
      if (seen.insert(std::minmax(a, b)).second) first_seen.push_back(std::minmax(a, b));
      EXPECT_TRUE(directed.emplace(std::make_pair(a, b), static_cast<int>(j)).second)
          << a << "->" << b << " twice";
    }
  }
  ASSERT_EQ(edges.size(), first_seen.size());
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const PolyhedronEdge& edge = edges[e];
    SCOPED_TRACE("edge " + std::to_string(e));
    EXPECT_LT(edge.from, edge.to);
    EXPECT_EQ(std::make_pair(edge.from, edge.to), first_seen[e]);
    ASSERT_EQ(directed.count({edge.from, edge.to}), 1u);
    ASSERT_EQ(directed.count({edge.to, edge.from}), 1u);
    EXPECT_EQ(edge.left_face, directed.at({edge.from, edge.to}));
    EXPECT_EQ(edge.right_face, directed.at({edge.to, edge.from}));
    EXPECT_NE(edge.left_face, edge.right_face);
  }
  EXPECT_EQ(2 * edges.size(), directed.size());  // every directed side has its opposite
  EXPECT_EQ(static_cast<int>(vertices.size()) - static_cast<int>(edges.size()) +
                static_cast<int>(faces.size()),
            2);  // Euler: a closed surface of genus 0
}

std::multiset<std::size_t> FaceSizes(const ConvexPolyhedron& p) {
  std::multiset<std::size_t> sizes;
  for (const PolyhedronFace& face : p.faces()) sizes.insert(face.vertices.size());
  return sizes;
}

std::vector<int> Sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v;
}

// The face whose outward normal is `normal`, failing if there is none.
const PolyhedronFace& FaceWithNormal(const ConvexPolyhedron& p, const Vector3& normal) {
  for (const PolyhedronFace& face : p.faces()) {
    if ((face.normal - normal).norm() < 1e-9) return face;
  }
  ADD_FAILURE() << "no face with normal " << normal.transpose();
  return p.faces().front();
}

TEST(ConvexPolyhedronTest, CubeFromVerticesHasSixSquaresAndTwelveEdges) {
  const ConvexPolyhedron cube = ConvexPolyhedron::FromVertices(CubeCorners());
  ExpectWellFormed(cube);
  EXPECT_EQ(cube.faces().size(), 6u);
  EXPECT_EQ(cube.edges().size(), 12u);
  EXPECT_EQ(FaceSizes(cube), (std::multiset<std::size_t>{4, 4, 4, 4, 4, 4}));
  EXPECT_TRUE(CompareMatrices(cube.VertexCentroid(), Vector3(0.5, 0.5, 0.5), kTolerance));
  for (int a = 0; a < 3; ++a) {
    for (const double sign : {-1.0, 1.0}) {
      const PolyhedronFace& face = FaceWithNormal(cube, sign * Vector3::Unit(a));
      EXPECT_NEAR(face.offset, sign > 0 ? 1.0 : 0.0, kTolerance);
      std::vector<int> expected;
      for (int i = 0; i < 8; ++i) {
        if ((((i >> a) & 1) != 0) == (sign > 0)) expected.push_back(i);
      }
      EXPECT_EQ(Sorted(face.vertices), expected);
      EXPECT_EQ(face.vertices.front(), expected.front());  // from the lowest-numbered vertex
    }
  }
}

TEST(ConvexPolyhedronTest, BoxNumbersVerticesByBitsAndFacesByAxis) {
  const Vector3 lower(-1, -2, -3);
  const Vector3 upper(1, 2.5, 3);
  const ConvexPolyhedron box = ConvexPolyhedron::Box(lower, upper);
  ExpectWellFormed(box);
  ASSERT_EQ(box.vertices().size(), 8u);
  for (int i = 0; i < 8; ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(box.vertices()[i][a], ((i >> a) & 1) != 0 ? upper[a] : lower[a]);
    }
  }
  // -x, +x, -y, +y, -z, +z, each counter-clockwise from outside from its lowest vertex.
  const std::vector<std::vector<int>> expected = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                                  {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  ASSERT_EQ(box.faces().size(), 6u);
  for (int j = 0; j < 6; ++j) {
    const PolyhedronFace& face = box.faces()[j];
    const int axis = j / 2;
    const double sign = j % 2 == 0 ? -1.0 : 1.0;
    EXPECT_EQ(face.vertices, expected[j]) << "face " << j;
    EXPECT_EQ(face.normal, sign * Vector3::Unit(axis)) << "face " << j;  // exactly
    EXPECT_EQ(face.offset, sign > 0 ? upper[axis] : -lower[axis]) << "face " << j;
  }
  // The first face's sides come first, in its order.
  ASSERT_EQ(box.edges().size(), 12u);
  EXPECT_EQ(box.edges()[0].from, 0);
  EXPECT_EQ(box.edges()[0].to, 4);
  EXPECT_EQ(box.edges()[0].left_face, 0);   // -x lists 0 then 4
  EXPECT_EQ(box.edges()[0].right_face, 2);  // -y lists 4 then 0
  EXPECT_EQ(box.edges()[3].from, 0);
  EXPECT_EQ(box.edges()[3].to, 2);
  EXPECT_EQ(box.edges()[3].left_face, 4);  // -z lists 0 then 2
  EXPECT_EQ(box.edges()[3].right_face, 0);
}

TEST(ConvexPolyhedronTest, FromFacesKeepsTheNumberingAndOrientsEachFace) {
  // The cube's faces in an order of our own, some listed clockwise, starting anywhere.
  const std::vector<std::vector<int>> given = {
      {5, 7, 3, 1},  // +x, clockwise
      {6, 2, 3, 7},  // +y, clockwise
      {4, 5, 7, 6},  // +z, counter-clockwise
      {0, 1, 3, 2},  // -z, clockwise
      {2, 0, 4, 6},  // -x, counter-clockwise, not from its lowest vertex
      {1, 0, 4, 5},  // -y, clockwise
  };
  const ConvexPolyhedron cube = ConvexPolyhedron::FromFaces(CubeCorners(), given);
  ExpectWellFormed(cube);
  const std::vector<Vector3> normals = {Vector3::UnitX(),  Vector3::UnitY(),  Vector3::UnitZ(),
                                        -Vector3::UnitZ(), -Vector3::UnitX(), -Vector3::UnitY()};
  const std::vector<std::vector<int>> expected = {{5, 1, 3, 7}, {6, 7, 3, 2}, {4, 5, 7, 6},
                                                  {0, 2, 3, 1}, {2, 0, 4, 6}, {1, 5, 4, 0}};
  ASSERT_EQ(cube.faces().size(), 6u);
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(cube.faces()[j].vertices, expected[j]) << "face " << j;
    EXPECT_TRUE(CompareMatrices(cube.faces()[j].normal, normals[j], kTolerance)) << "face " << j;
  }
}

TEST(ConvexPolyhedronTest, TetrahedronHasFourTriangles) {
  const ConvexPolyhedron t = ConvexPolyhedron::FromVertices(
      {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0, 1, 0), Vector3(0, 0, 1)});
  ExpectWellFormed(t);
  EXPECT_EQ(FaceSizes(t), (std::multiset<std::size_t>{3, 3, 3, 3}));
  EXPECT_EQ(t.edges().size(), 6u);
  const PolyhedronFace& slanted = FaceWithNormal(t, Vector3(1, 1, 1).normalized());
  EXPECT_NEAR(slanted.offset, 1 / std::sqrt(3.0), kTolerance);
}

TEST(ConvexPolyhedronTest, OctahedronHasEightTriangles) {
  const ConvexPolyhedron o = ConvexPolyhedron::FromVertices(
      {Vector3(1, 0, 0), Vector3(-1, 0, 0), Vector3(0, 1, 0), Vector3(0, -1, 0), Vector3(0, 0, 1),
       Vector3(0, 0, -1)});
  ExpectWellFormed(o);
  EXPECT_EQ(FaceSizes(o), (std::multiset<std::size_t>{3, 3, 3, 3, 3, 3, 3, 3}));
  EXPECT_EQ(o.edges().size(), 12u);
  for (const PolyhedronFace& face : o.faces()) {
    EXPECT_NEAR(face.offset, 1 / std::sqrt(3.0), kTolerance);
  }
}

TEST(ConvexPolyhedronTest, TriangularPrismHasTwoTrianglesAndThreeRectangles) {
  const ConvexPolyhedron prism = ConvexPolyhedron::FromVertices(
      {Vector3(0, 0, 0), Vector3(2, 0, 0), Vector3(0, 1, 0), Vector3(0, 0, 3), Vector3(2, 0, 3),
       Vector3(0, 1, 3)});
  ExpectWellFormed(prism);
  EXPECT_EQ(FaceSizes(prism), (std::multiset<std::size_t>{3, 3, 4, 4, 4}));
  EXPECT_EQ(prism.edges().size(), 9u);
  const PolyhedronFace& slanted = FaceWithNormal(prism, Vector3(1, 2, 0).normalized());
  EXPECT_EQ(Sorted(slanted.vertices), (std::vector<int>{1, 2, 4, 5}));
  EXPECT_NEAR(slanted.offset, 2 / std::sqrt(5.0), kTolerance);
  EXPECT_NEAR(FaceWithNormal(prism, Vector3::UnitZ()).offset, 3.0, kTolerance);
}

TEST(ConvexPolyhedronTest, RotatedBoxHasTheRotatedNormals) {
  // Rounding leaves the rotated corners of a face slightly off one plane: qhull still merges them.
  const Matrix3 rotation =
      Eigen::AngleAxisd(0.7, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  const Vector3 shift(0.3, -2, 5);
  const Vector3 half(0.5, 1, 2);
  std::vector<Vector3> corners;
  for (int i = 0; i < 8; ++i) {
    const Vector3 local((i & 1) != 0 ? half.x() : -half.x(), (i & 2) != 0 ? half.y() : -half.y(),
                        (i & 4) != 0 ? half.z() : -half.z());
    corners.push_back(rotation * local + shift);
  }
  const ConvexPolyhedron box = ConvexPolyhedron::FromVertices(corners);
  ExpectWellFormed(box);
  EXPECT_EQ(FaceSizes(box), (std::multiset<std::size_t>{4, 4, 4, 4, 4, 4}));
  for (int a = 0; a < 3; ++a) {
    for (const double sign : {-1.0, 1.0}) {
      const Vector3 normal = sign * rotation.col(a);
      const PolyhedronFace& face = FaceWithNormal(box, normal);
      EXPECT_NEAR(face.offset, normal.dot(shift) + half[a], kTolerance);
    }
  }
}

TEST(ConvexPolyhedronTest, RefusesTooFewNonFiniteOrRepeatedPoints) {
  EXPECT_EQ(ErrorMessage([] {
              (void)ConvexPolyhedron::FromVertices(
                  {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0, 1, 0)});
            }),
            "vertices: 3 points (a polyhedron needs at least 4)");
  std::vector<Vector3> points = CubeCorners();
  points[3].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ErrorMessage([&] { (void)ConvexPolyhedron::FromVertices(points); }),
            "vertices[3]: not finite");
  points = CubeCorners();
  points[6].z() = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(ErrorMessage([&] { (void)ConvexPolyhedron::FromVertices(points); }),
            "vertices[6]: not finite");
  points = CubeCorners();
  points.insert(points.begin() + 2, points[5]);
  EXPECT_EQ(ErrorMessage([&] { (void)ConvexPolyhedron::FromVertices(points); }),
            "vertices[6]: same point as vertices[2]");
}

TEST(ConvexPolyhedronTest, RefusesCoplanarPoints) {
  const std::vector<Vector3> square = {Vector3(0, 0, 1), Vector3(1, 0, 1), Vector3(1, 1, 1),
                                       Vector3(0, 1, 1), Vector3(0.5, 0.2, 1)};
  EXPECT_EQ(ErrorMessage([&] { (void)ConvexPolyhedron::FromVertices(square); }),
            "vertices: coplanar (the polyhedron has no interior)");
  const std::vector<Vector3> slanted = {Vector3(0, 0, 0), Vector3(1, 1, 1), Vector3(2, 0, 2),
                                        Vector3(3, 5, 3)};  // all on x = z
  EXPECT_EQ(ErrorMessage([&] { (void)ConvexPolyhedron::FromVertices(slanted); }),
            "vertices: coplanar (the polyhedron has no interior)");
  // Within qhull's roundoff (about 1e-15 of the largest coordinate) of a plane counts as on it.
  std::vector<Vector3> nearly = square;
  nearly.back().z() += 1e-16;
  EXPECT_EQ(ErrorMessage([&] { (void)ConvexPolyhedron::FromVertices(nearly); }),
            "vertices: coplanar (the polyhedron has no interior)");
}

TEST(ConvexPolyhedronTest, AQhullFailureIsAnErrorOfOneLineAndNothingOnStderr) {
  // Five points 1e-13 from a plane: qhull merges its initial facets away ("topology error").
  const std::vector<Vector3> flat = {
      Vector3(-0.44320802051712116, -1.4656871372644651, -9.2792376359565984e-14),
      Vector3(0.61439759735916599, 0.55964817959175106, 6.5969256527189271e-15),
      Vector3(-0.21048454306486716, -0.35138843194952379, 2.9867736527161381e-14),
      Vector3(-1.2294540727656755, -1.1065887479632561, 8.9279368912190093e-14),
      Vector3(-1.6311053973283127, -1.6284574376454051, 7.657534711584811e-14)};
  ::testing::internal::CaptureStderr();
  const std::string error = ErrorMessage([&] { (void)ConvexPolyhedron::FromVertices(flat); });
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_TRUE(StartsWith(error, "vertices: qhull failed: QH6227 qhull topology error:")) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
}

// A cube with one point added where it is not a corner of the hull.
std::string CubeWithExtraPointError(const Vector3& extra) {
  std::vector<Vector3> points = CubeCorners();
  points.push_back(extra);
  return ErrorMessage([&] { (void)ConvexPolyhedron::FromVertices(points); });
}

TEST(ConvexPolyhedronTest, RefusesPointsThatAreNotHullVertices) {
  const std::string message = "vertices[8]: not a vertex of the convex hull";
  EXPECT_EQ(CubeWithExtraPointError(Vector3(0.5, 0.5, 0.5)), message);  // inside
  EXPECT_EQ(CubeWithExtraPointError(Vector3(0.2, 0.9, 0.3)), message);  // inside, off-centre
  EXPECT_EQ(CubeWithExtraPointError(Vector3(0.5, 0.5, 1.0)), message);  // inside the +z face
  EXPECT_EQ(CubeWithExtraPointError(Vector3(1.0, 0.3, 0.8)), message);  // inside the +x face
  EXPECT_EQ(CubeWithExtraPointError(Vector3(0.5, 0.0, 0.0)), message);  // inside an edge
  EXPECT_EQ(CubeWithExtraPointError(Vector3(1.0, 1.0, 0.25)), message);  // inside another edge

  // A 2x1x1 box whose long faces are split in two by a ring of edge midpoints.
  std::vector<Vector3> split;
  for (const Vector3& c : CubeCorners()) split.push_back(Vector3(2 * c.x(), c.y(), c.z()));
  for (int i = 0; i < 4; ++i) split.push_back(Vector3(1, i & 1, (i >> 1) & 1));
  const std::string error = ErrorMessage([&] { (void)ConvexPolyhedron::FromVertices(split); });
  EXPECT_TRUE(StartsWith(error, "vertices[8]: not a vertex of the convex hull")) << error;
}

TEST(ConvexPolyhedronTest, FromFacesRefusesFacesThatAreNotTheHullFacets) {
  const std::vector<std::vector<int>> faces = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                               {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  ASSERT_NO_THROW((void)ConvexPolyhedron::FromFaces(CubeCorners(), faces));
  const auto error = [](const std::vector<std::vector<int>>& f) {
    return ErrorMessage([&] { (void)ConvexPolyhedron::FromFaces(CubeCorners(), f); });
  };

  std::vector<std::vector<int>> bad = faces;
  bad[2] = {0, 1, 7, 6};  // a diagonal section, not on the boundary
  EXPECT_EQ(error(bad), "faces[2]: not a facet of the convex hull of the vertices");
  bad = faces;
  bad[5] = {4, 5, 7};  // part of the +z face
  EXPECT_EQ(error(bad), "faces[5]: not a facet of the convex hull of the vertices");
  bad = faces;
  bad[4] = {3, 1, 0, 2};  // -z again, listed otherwise
  bad[5] = {0, 2, 3, 1};
  EXPECT_EQ(error(bad), "faces[5]: the same face as faces[4]");
  bad = faces;
  bad.erase(bad.begin() + 3);
  EXPECT_EQ(error(bad), "faces: no face covers the hull facet on vertices 2, 6, 7, 3");
  bad = faces;
  bad[1][2] = 9;
  EXPECT_EQ(error(bad), "faces[1][2]: index 9 out of range (8 vertices)");
  bad[1][2] = -1;
  EXPECT_EQ(error(bad), "faces[1][2]: index -1 out of range (8 vertices)");
  bad = faces;
  bad[1] = {1, 3, 7, 3, 5};
  EXPECT_EQ(error(bad), "faces[1][3]: index 3 repeated");

  // The vertices are checked as FromVertices checks them.
  std::vector<Vector3> points = CubeCorners();
  points.push_back(Vector3(0.5, 0.5, 0.5));
  EXPECT_EQ(ErrorMessage([&] { (void)ConvexPolyhedron::FromFaces(points, faces); }),
            "vertices[8]: not a vertex of the convex hull");
}

TEST(ConvexPolyhedronTest, BoxRefusesEmptyOrNonFiniteBounds) {
  EXPECT_EQ(ErrorMessage([] { (void)ConvexPolyhedron::Box(Vector3(0, 2, 0), Vector3(1, 2, 1)); }),
            "lower[1] = 2 is not below upper[1] = 2");
  EXPECT_EQ(
      ErrorMessage([] { (void)ConvexPolyhedron::Box(Vector3(0, 0, 1.5), Vector3(1, 1, -1)); }),
      "lower[2] = 1.5 is not below upper[2] = -1");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ErrorMessage([&] { (void)ConvexPolyhedron::Box(Vector3(nan, 0, 0), Vector3::Ones()); }),
            "lower[0]: not finite");
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ErrorMessage([&] { (void)ConvexPolyhedron::Box(Vector3::Zero(), Vector3(1, inf, 1)); }),
            "upper[1]: not finite");
}

}  // namespace
}  // namespace cfid
