#pragma once
/// @file
/// Convex polyhedra: the held object W and the parts of the environment E (paper section 1,
/// assumption 1: the bodies are rigid polyhedra). The hull is computed by qhull.

#include <vector>

#include "cfid/model/wrench.hpp"

namespace cfid {

/// A face of a convex polyhedron: its vertices and its plane `normal . x = offset`.
struct PolyhedronFace {
  /// Indices into ConvexPolyhedron::vertices(), counter-clockwise seen from outside.
  std::vector<int> vertices;
  /// Unit outward normal.
  Vector3 normal = Vector3::UnitZ();
  /// The polyhedron lies in `normal . x <= offset`.
  double offset = 0.0;
};

/// An edge of a convex polyhedron: two vertices and the two faces that meet there.
struct PolyhedronEdge {
  int from = 0;  ///< index of a vertex, the smaller of the two
  int to = 0;    ///< index of the other vertex
  int left_face = 0;   ///< the face that lists `from` then `to` in its counter-clockwise order
  int right_face = 0;  ///< the face that lists `to` then `from`
};

/// A bounded convex polyhedron with a non-empty interior.
///
/// Invariants: at least four vertices, not coplanar; every vertex is a vertex of the convex hull
/// (no interior or duplicate points, no points inside a face or an edge); the faces are the hull's
/// facets, with coplanar triangles merged into one polygon, every vertex in counter-clockwise order
/// around the outward normal; every edge is shared by exactly two faces. Edges are numbered in
/// the order they first appear walking the faces in order, each face from its first vertex.
class ConvexPolyhedron {
 public:
  /// The convex hull of `vertices`, its faces computed by qhull and numbered in qhull's order,
  /// each starting at its lowest-numbered vertex.
  /// @throws cfid::Error if there are fewer than four points, a coordinate is not finite, the
  ///   points are coplanar, or a point is not a vertex of their hull (the message names it as
  ///   `vertices[i]`).
  [[nodiscard]] static ConvexPolyhedron FromVertices(std::vector<Vector3> vertices);

  /// The polyhedron with the given faces, each a list of vertex indices in either orientation;
  /// they are checked against the hull of `vertices` and keep the given numbering, each reordered
  /// counter-clockwise from outside, starting at its first listed vertex.
  /// @throws cfid::Error as FromVertices does, or if an index is out of range or repeated within a
  ///   face, or the faces are not exactly the facets of the hull (the message names the face as
  ///   `faces[j]`, or says which facet no face covers).
  [[nodiscard]] static ConvexPolyhedron FromFaces(std::vector<Vector3> vertices,
                                                  const std::vector<std::vector<int>>& faces);

  /// The axis-aligned box `lower <= x <= upper`. Vertex i takes its coordinate on axis a from
  /// `upper` when bit a of i is set (bit 0 for x, 1 for y, 2 for z), else from `lower`; faces are
  /// numbered -x, +x, -y, +y, -z, +z, each starting at its lowest-numbered vertex.
  /// @throws cfid::Error unless every `lower` component is below the `upper` one and both finite.
  [[nodiscard]] static ConvexPolyhedron Box(const Vector3& lower, const Vector3& upper);

  const std::vector<Vector3>& vertices() const { return vertices_; }
  const std::vector<PolyhedronFace>& faces() const { return faces_; }
  const std::vector<PolyhedronEdge>& edges() const { return edges_; }

  /// The mean of the vertices: a point strictly inside.
  [[nodiscard]] Vector3 VertexCentroid() const;

 private:
  ConvexPolyhedron(std::vector<Vector3> vertices, std::vector<PolyhedronFace> faces);

  std::vector<Vector3> vertices_;
  std::vector<PolyhedronFace> faces_;
  std::vector<PolyhedronEdge> edges_;
};

}  // namespace cfid
