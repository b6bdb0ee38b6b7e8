#include "cfid/model/polyhedron.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cfid/common/error.hpp"
#include "common/qhull_run.hpp"

namespace cfid {
namespace {

// qhull's default options in 3-d: pre-merge with a centrum test of 0 ('C-0'), which merges the
// coplanar triangles of a flat face into one facet and drops a point that lies within roundoff of
// a facet (inside a face or an edge) from the vertices; the caller checks that none was dropped.
// 'Qs' searches all points, not only those extreme in a coordinate, for the initial simplex of
// largest volume: a sturdier start for thin polyhedra, at a cost linear in the number of points.
constexpr char kQhullOptions[] = "qhull Qs";

// A hull facet as qhull gives it: its vertices in no particular order and its outward normal.
struct HullFacet {
  std::vector<int> vertices;
  Vector3 normal;
};

std::string Field(const char* name, std::size_t i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

// Checks what FromVertices promises to refuse and returns the hull's facets.
std::vector<HullFacet> HullFacets(const std::vector<Vector3>& points) {
  CFID_THROW_UNLESS(points.size() >= 4, "vertices: " + std::to_string(points.size()) +
                                            " points (a polyhedron needs at least 4)");
  for (std::size_t i = 0; i < points.size(); ++i) {
    CFID_THROW_UNLESS(points[i].allFinite(), Field("vertices", i) + ": not finite");
  }
  // qhull would only drop the copy; naming the point it repeats is more help.
  std::vector<int> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  const auto lexicographic = [&points](int a, int b) {
    return std::lexicographical_compare(points[a].begin(), points[a].end(), points[b].begin(),
                                        points[b].end());
  };
  std::sort(order.begin(), order.end(), lexicographic);
  for (std::size_t k = 1; k < order.size(); ++k) {
    const int a = std::min(order[k - 1], order[k]);
    const int b = std::max(order[k - 1], order[k]);
    CFID_THROW_UNLESS(points[a] != points[b],
                      Field("vertices", b) + ": same point as " + Field("vertices", a));
  }

  // qhull's determinants overflow long before the coordinates do (a tetrahedron of size 1e150
  // looks flat to it) and underflow as early; scaling by a power of two changes nothing else.
  double largest = 0.0;
  for (const Vector3& p : points) largest = std::max(largest, p.cwiseAbs().maxCoeff());
  const int exponent = std::ilogb(largest);  // the points are distinct, so not all 0
  std::vector<coordT> coordinates;
  coordinates.reserve(3 * points.size());
  for (const Vector3& p : points) {
    for (const double x : p) coordinates.push_back(std::ldexp(x, -exponent));
  }
  internal::QhullRun run;
  const int status = run.Run(3, coordinates, kQhullOptions);
  CFID_THROW_UNLESS(status != qh_ERRsingular,
                    "vertices: coplanar (the polyhedron has no interior)");
  CFID_THROW_UNLESS(status == qh_ERRnone, "vertices: qhull failed: " + run.ErrorLine());

  qhT* qh = run.qh();  // the name qhull's iteration macros expect
  std::vector<bool> is_vertex(points.size(), false);
  vertexT* vertex = nullptr;
  FORALLvertices {
    const int id = qh_pointid(qh, vertex->point);
    CFID_DEMAND(id >= 0 && static_cast<std::size_t>(id) < points.size());
    is_vertex[id] = true;
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    CFID_THROW_UNLESS(is_vertex[i], Field("vertices", i) + ": not a vertex of the convex hull");
  }
  std::vector<HullFacet> facets;
  facetT* facet = nullptr;
  FORALLfacets {
    HullFacet& f = facets.emplace_back();
    vertexT** vertexp = nullptr;
    FOREACHvertex_(facet->vertices) { f.vertices.push_back(qh_pointid(qh, vertex->point)); }
    f.normal = Vector3(facet->normal[0], facet->normal[1], facet->normal[2]);
  }
  return facets;
}

// The points of a face relative to their centroid, scaled first to the face's distance from the
// origin and then to its size, so that the products taken of them neither overflow nor underflow
// whatever the unit of length.
std::vector<Vector3> Local(const std::vector<Vector3>& points, const std::vector<int>& face) {
  double distance = 0.0;
  for (int v : face) distance = std::max(distance, points[v].cwiseAbs().maxCoeff());
  CFID_DEMAND(distance > 0.0);
  std::vector<Vector3> local;
  Vector3 centroid = Vector3::Zero();
  for (int v : face) {
    local.push_back(points[v] / distance);
    centroid += local.back() / static_cast<double>(face.size());
  }
  double size = 0.0;
  for (Vector3& p : local) {
    p -= centroid;
    size = std::max(size, p.cwiseAbs().maxCoeff());
  }
  CFID_DEMAND(size > 0.0);
  for (Vector3& p : local) p /= size;
  return local;
}

// The facet's vertices counter-clockwise around `outward`, from the lowest-numbered. A facet is a
// convex polygon, so sorting by angle around its centroid gives its boundary.
std::vector<int> CounterClockwise(const std::vector<Vector3>& points,
                                  const std::vector<int>& facet, const Vector3& outward) {
  const std::vector<Vector3> local = Local(points, facet);
  const Vector3 u = (local[0] - local[0].dot(outward) * outward).normalized();
  const Vector3 w = outward.cross(u);  // u x w = outward: increasing angle is counter-clockwise
  std::vector<std::pair<double, int>> by_angle;
  for (std::size_t k = 0; k < facet.size(); ++k) {
    by_angle.emplace_back(std::atan2(local[k].dot(w), local[k].dot(u)), facet[k]);
  }
  std::sort(by_angle.begin(), by_angle.end());
  std::vector<int> ordered;
  for (const auto& [angle, v] : by_angle) ordered.push_back(v);
  std::rotate(ordered.begin(), std::min_element(ordered.begin(), ordered.end()), ordered.end());
  return ordered;
}

// The plane from the vertices themselves (Newell's normal, the mean offset) rather than qhull's
// hyperplane, which belongs to one of the triangles merged into the face. For an axis-aligned
// rectangle both are exact.
PolyhedronFace MakeFace(const std::vector<Vector3>& points, std::vector<int> ccw) {
  const std::vector<Vector3> local = Local(points, ccw);
  Vector3 newell = Vector3::Zero();
  for (std::size_t k = 0; k < local.size(); ++k) {
    const Vector3& p = local[k];
    const Vector3& q = local[(k + 1) % local.size()];
    newell += Vector3((p.y() - q.y()) * (p.z() + q.z()), (p.z() - q.z()) * (p.x() + q.x()),
                      (p.x() - q.x()) * (p.y() + q.y()));
  }
  // Only a face far smaller than the polyhedron (sizes 1e160 apart) loses its normal to underflow.
  const double length = newell.stableNorm();
  CFID_THROW_UNLESS(length > 0.0, "vertices: a face is too small beside the polyhedron's size for its "
                                  "normal to be computed in double precision");
  PolyhedronFace face;
  face.normal = newell / length;
  face.offset = 0.0;
  for (int v : ccw) face.offset += face.normal.dot(points[v]) / static_cast<double>(ccw.size());
  face.vertices = std::move(ccw);
  return face;
}

PolyhedronFace MakeHullFace(const std::vector<Vector3>& points, const HullFacet& facet) {
  PolyhedronFace face = MakeFace(points, CounterClockwise(points, facet.vertices, facet.normal));
  CFID_DEMAND(face.normal.dot(facet.normal) > 0.0);
  return face;
}

std::string List(const std::vector<int>& indices) {
  std::string text;
  for (int i : indices) text += (text.empty() ? "" : ", ") + std::to_string(i);
  return text;
}

}  // namespace

ConvexPolyhedron ConvexPolyhedron::FromVertices(std::vector<Vector3> vertices) {
  std::vector<PolyhedronFace> faces;
  for (const HullFacet& facet : HullFacets(vertices)) {
    faces.push_back(MakeHullFace(vertices, facet));
  }
  return ConvexPolyhedron(std::move(vertices), std::move(faces));
}

ConvexPolyhedron ConvexPolyhedron::FromFaces(std::vector<Vector3> vertices,
                                             const std::vector<std::vector<int>>& faces) {
  const std::vector<HullFacet> facets = HullFacets(vertices);
  std::map<std::vector<int>, std::size_t> facet_of;  // sorted vertex indices -> facet
  for (std::size_t f = 0; f < facets.size(); ++f) {
    std::vector<int> key = facets[f].vertices;
    std::sort(key.begin(), key.end());
    facet_of.emplace(std::move(key), f);
  }

  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::vector<std::size_t> face_of_facet(facets.size(), kNone);
  std::vector<PolyhedronFace> result;
  for (std::size_t j = 0; j < faces.size(); ++j) {
    const std::vector<int>& face = faces[j];
    std::vector<bool> listed(vertices.size(), false);
    for (std::size_t k = 0; k < face.size(); ++k) {
      const int v = face[k];
      const std::string field = Field("faces", j) + "[" + std::to_string(k) + "]";
      CFID_THROW_UNLESS(v >= 0 && static_cast<std::size_t>(v) < vertices.size(),
                        field + ": index " + std::to_string(v) + " out of range (" +
                            std::to_string(vertices.size()) + " vertices)");
      CFID_THROW_UNLESS(!listed[v], field + ": index " + std::to_string(v) + " repeated");
      listed[v] = true;
    }
    std::vector<int> key = face;
    std::sort(key.begin(), key.end());
    const auto found = facet_of.find(key);
    CFID_THROW_UNLESS(found != facet_of.end(),
                      Field("faces", j) + ": not a facet of the convex hull of the vertices");
    const std::size_t f = found->second;
    CFID_THROW_UNLESS(face_of_facet[f] == kNone, Field("faces", j) + ": the same face as " +
                                                     Field("faces", face_of_facet[f]));
    face_of_facet[f] = j;
    PolyhedronFace made = MakeHullFace(vertices, facets[f]);
    std::rotate(made.vertices.begin(),
                std::find(made.vertices.begin(), made.vertices.end(), face.front()),
                made.vertices.end());
    result.push_back(std::move(made));
  }
  for (std::size_t f = 0; f < facets.size(); ++f) {
    CFID_THROW_UNLESS(face_of_facet[f] != kNone,
                      "faces: no face covers the hull facet on vertices " +
                          List(MakeHullFace(vertices, facets[f]).vertices));
  }
  return ConvexPolyhedron(std::move(vertices), std::move(result));
}

ConvexPolyhedron ConvexPolyhedron::Box(const Vector3& lower, const Vector3& upper) {
  for (int a = 0; a < 3; ++a) {
    CFID_THROW_UNLESS(std::isfinite(lower[a]), Field("lower", a) + ": not finite");
    CFID_THROW_UNLESS(std::isfinite(upper[a]), Field("upper", a) + ": not finite");
    if (!(lower[a] < upper[a])) {
      std::ostringstream out;
      out.precision(9);
      out << Field("lower", a) << " = " << lower[a] << " is not below " << Field("upper", a)
          << " = " << upper[a];
      throw Error(out.str());
    }
  }
  std::vector<Vector3> vertices(8);
  for (int i = 0; i < 8; ++i) {
    for (int a = 0; a < 3; ++a) vertices[i][a] = ((i >> a) & 1) != 0 ? upper[a] : lower[a];
  }
  std::vector<PolyhedronFace> faces;
  for (int a = 0; a < 3; ++a) {
    // With axes b and c following a cyclically (e_b x e_c = e_a), the corners (b, c) = (0, 0),
    // (1, 0), (1, 1), (0, 1) run counter-clockwise around +e_a; reversed, around -e_a.
    const int b = 1 << ((a + 1) % 3);
    const int c = 1 << ((a + 2) % 3);
    faces.push_back(MakeFace(vertices, {0, c, b | c, b}));
    const int side = 1 << a;
    faces.push_back(MakeFace(vertices, {side, side | b, side | b | c, side | c}));
  }
  return ConvexPolyhedron(std::move(vertices), std::move(faces));
}

Vector3 ConvexPolyhedron::VertexCentroid() const {
  Vector3 mean = Vector3::Zero();
  for (const Vector3& v : vertices_) mean += v / static_cast<double>(vertices_.size());
  return mean;
}

ConvexPolyhedron::ConvexPolyhedron(std::vector<Vector3> vertices,
                                   std::vector<PolyhedronFace> faces)
    : vertices_(std::move(vertices)), faces_(std::move(faces)) {
  // qhull's facets close up by construction. Only a face so degenerate that sorting its vertices
  // by angle fails could break the checks below, and then the input is to blame, not cfid.
  constexpr int kNoFace = -1;
  std::map<std::pair<int, int>, std::size_t> edge_of;
  for (std::size_t j = 0; j < faces_.size(); ++j) {
    const std::vector<int>& ccw = faces_[j].vertices;
    for (std::size_t k = 0; k < ccw.size(); ++k) {
      const int a = ccw[k];
      const int b = ccw[(k + 1) % ccw.size()];
      const auto [it, added] = edge_of.emplace(std::minmax(a, b), edges_.size());
      if (added) edges_.push_back({std::min(a, b), std::max(a, b), kNoFace, kNoFace});
      PolyhedronEdge& edge = edges_[it->second];
      int& side = a < b ? edge.left_face : edge.right_face;
      CFID_THROW_UNLESS(side == kNoFace, Field("faces", j) + ": edge " + std::to_string(a) + "-" +
                                             std::to_string(b) + " runs the same way in faces[" +
                                             std::to_string(side) + "] (degenerate hull)");
      side = static_cast<int>(j);
    }
  }
  for (const PolyhedronEdge& edge : edges_) {
    CFID_THROW_UNLESS(edge.left_face != kNoFace && edge.right_face != kNoFace,
                      "faces: edge " + std::to_string(edge.from) + "-" + std::to_string(edge.to) +
                          " is in only one face (degenerate hull)");
  }
}

}  // namespace cfid
