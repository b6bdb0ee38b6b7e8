#include "cfid/offline/hypothesize.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <tuple>
#include <utility>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cfid/common/error.hpp"
#include "cfid/io/hypotheses.hpp"
#include "common/file_io.hpp"

namespace cfid {
namespace {

// Two facet normals closer than this are one direction; two directions whose cross product is
// shorter than this are parallel. Far below any tolerance a user sets, far above rounding.
constexpr double kDirectionEpsilon = 1e-9;
// Planes whose normals' cross product (or triple product) is below this are treated as parallel
// when intersecting contact surfaces: their intersection would lie far outside any pose box.
constexpr double kIntersectionEpsilon = 1e-6;

using Vector2 = Eigen::Vector2d;

double Cross2(const Vector2& a, const Vector2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Edge index by its (smaller, larger) vertex pair.
std::map<std::pair<int, int>, int> EdgeIndex(const ConvexPolyhedron& shape) {
  std::map<std::pair<int, int>, int> index;
  for (std::size_t e = 0; e < shape.edges().size(); ++e) {
    index[{shape.edges()[e].from, shape.edges()[e].to}] = static_cast<int>(e);
  }
  return index;
}

// A support set of a polyhedron (the vertices extreme in one direction), projected onto the plane
// normal to that direction: a convex polygon, a segment or a point, its vertices counter-clockwise
// around the direction. `edges[i]` is the polyhedron's edge from vertex i to i + 1 of the polygon,
// or -1 when those two vertices span no edge (a support set cut by the tolerance from a face).
struct SupportPolygon {
  std::vector<int> vertices;
  std::vector<Vector2> points;
  std::vector<int> edges;
  Feature feature;  // the smallest feature that holds the whole support set
};

// The convex hull (Andrew's monotone chain) of the projected support set, counter-clockwise.
SupportPolygon MakeSupportPolygon(const std::vector<int>& ids, const std::vector<Vector3>& points3,
                                  const Vector3& u, const Vector3& v, double tolerance,
                                  const std::map<std::pair<int, int>, int>& edge_index,
                                  const ConvexPolyhedron& shape, const Vector3& direction) {
  std::vector<std::pair<Vector2, int>> pts;
  for (int id : ids) pts.push_back({Vector2(u.dot(points3[id]), v.dot(points3[id])), id});
  std::sort(pts.begin(), pts.end(), [](const auto& p, const auto& q) {
    return std::tie(p.first.x(), p.first.y()) < std::tie(q.first.x(), q.first.y());
  });
  // Projected points within the tolerance of one another are one point.
  std::vector<std::pair<Vector2, int>> distinct;
  for (const auto& p : pts) {
    const bool near = std::any_of(distinct.begin(), distinct.end(), [&](const auto& q) {
      return (p.first - q.first).norm() <= tolerance;
    });
    if (!near) distinct.push_back(p);
  }
  std::vector<std::pair<Vector2, int>> hull = distinct;
  if (distinct.size() > 2) {
    // A point within the tolerance of the line through its neighbours is not a corner.
    const auto corner = [&](const Vector2& a, const Vector2& b, const Vector2& c) {
      return Cross2(b - a, c - a) / (b - a).norm() > tolerance;
    };
    hull.assign(2 * distinct.size(), {});
    std::size_t k = 0;
    for (std::size_t i = 0; i < distinct.size(); ++i) {
      while (k >= 2 && !corner(hull[k - 2].first, hull[k - 1].first, distinct[i].first)) --k;
      hull[k++] = distinct[i];
    }
    for (std::size_t i = distinct.size() - 1, lower = k + 1; i-- > 0;) {
      while (k >= lower && !corner(hull[k - 2].first, hull[k - 1].first, distinct[i].first)) --k;
      hull[k++] = distinct[i];
    }
    hull.resize(k - 1);
  }
  SupportPolygon polygon;
  for (const auto& [point, id] : hull) {
    polygon.points.push_back(point);
    polygon.vertices.push_back(id);
  }
  const std::size_t n = polygon.vertices.size();
  const std::size_t edge_count = n == 1 ? 0 : (n == 2 ? 1 : n);
  for (std::size_t i = 0; i < edge_count; ++i) {
    const int a = polygon.vertices[i];
    const int b = polygon.vertices[(i + 1) % n];
    const auto found = edge_index.find({std::min(a, b), std::max(a, b)});
    polygon.edges.push_back(found == edge_index.end() ? -1 : found->second);
  }
  if (n == 1) {
    polygon.feature = {Feature::Kind::kVertex, polygon.vertices[0]};
  } else if (n == 2 && polygon.edges[0] >= 0) {
    polygon.feature = {Feature::Kind::kEdge, polygon.edges[0]};
  } else {
    // The face holding every support vertex whose normal is nearest the direction.
    int best = -1;
    double best_alignment = -2;
    for (std::size_t f = 0; f < shape.faces().size(); ++f) {
      const std::vector<int>& face = shape.faces()[f].vertices;
      const bool holds = std::all_of(ids.begin(), ids.end(), [&](int id) {
        return std::find(face.begin(), face.end(), id) != face.end();
      });
      const double alignment = shape.faces()[f].normal.dot(direction);
      if (holds && alignment > best_alignment) {
        best = static_cast<int>(f);
        best_alignment = alignment;
      }
    }
    polygon.feature = best >= 0 ? Feature{Feature::Kind::kFace, best}
                                : Feature{Feature::Kind::kVertex, polygon.vertices[0]};
  }
  return polygon;
}

// Whether the 2-D point lies in the polygon (a point or segment when it has one or two vertices),
// up to `tolerance`.
bool Inside(const Vector2& p, const SupportPolygon& polygon, double tolerance) {
  const std::vector<Vector2>& q = polygon.points;
  if (q.size() == 1) return (p - q[0]).norm() <= tolerance;
  if (q.size() == 2) {
    const Vector2 d = q[1] - q[0];
    const double s = std::clamp((p - q[0]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    return (q[0] + s * d - p).norm() <= tolerance;
  }
  for (std::size_t i = 0; i < q.size(); ++i) {
    const Vector2 d = q[(i + 1) % q.size()] - q[i];
    if (Cross2(d, p - q[i]) / d.norm() < -tolerance) return false;
  }
  return true;
}

// A facet of the configuration-space obstacle of W against one part, `part ⊕ (-W_R)` in the
// translations t of C's origin: `a . t <= h` holds on the obstacle, so at `a . t = h` W touches the
// part across the plane with normal a, and `a . t > h` for some facet means W is clear of it.
// The facet normals are the part's face normals, W's negated face normals, and the normals of
// edge pairs that support both bodies (the Minkowski sum's three kinds of facet).
struct Facet {
  Vector3 a;
  double h = 0;
  int part = 0;
  Vector3 u, v;  // an orthonormal basis of the contact plane, (u, v, a) right-handed
  SupportPolygon object;       // W's support in -a, at t = 0
  SupportPolygon environment;  // the part's support in a
};

struct ElementaryContact {
  std::string label;
  Contact contact;
  ContactFeatures features;
};

// W at one orientation, against the whole environment.
class OrientedScene {
 public:
  OrientedScene(const Scene& scene, const Matrix3& rotation) : scene_(scene), rotation_(rotation) {
    const ConvexPolyhedron& w = scene.object;
    for (const Vector3& vertex : w.vertices()) {
      object_.push_back(rotation * (vertex - scene.center_of_gravity));
    }
    const auto object_edges = EdgeIndex(w);
    for (std::size_t k = 0; k < scene.environment.size(); ++k) {
      const ConvexPolyhedron& e = scene.environment[k].shape;
      const auto environment_edges = EdgeIndex(e);
      std::vector<Vector3> normals;
      for (const PolyhedronFace& face : e.faces()) normals.push_back(face.normal);
      for (const PolyhedronFace& face : w.faces()) normals.push_back(-(rotation * face.normal));
      for (const PolyhedronEdge& we : w.edges()) {
        const Vector3 dw = object_[we.to] - object_[we.from];
        for (const PolyhedronEdge& ee : e.edges()) {
          const Vector3 de = e.vertices()[ee.to] - e.vertices()[ee.from];
          Vector3 m = dw.cross(de);
          if (m.norm() <= kDirectionEpsilon * dw.norm() * de.norm()) continue;
          m.normalize();
          for (const Vector3& a : {m, Vector3(-m)}) {
            if (Supports(e.vertices(), {ee.from, ee.to}, a) &&
                Supports(object_, {we.from, we.to}, -a)) {
              normals.push_back(a);
            }
          }
        }
      }
      part_begin_.push_back(facets_.size());
      for (const Vector3& a : normals) {
        const bool seen = std::any_of(facets_.begin() + part_begin_.back(), facets_.end(),
                                      [&](const Facet& f) { return (f.a - a).norm() < kDirectionEpsilon; });
        if (!seen) facets_.push_back(MakeFacet(a, static_cast<int>(k), object_edges, environment_edges));
      }
    }
    part_begin_.push_back(facets_.size());
  }

  const std::vector<Facet>& facets() const { return facets_; }

  // How deep C's origin at t lies inside part k's obstacle: negative when W is clear of it, and
  // then minus a lower bound of the clearance (the separating axis theorem over all facets).
  double Penetration(const Vector3& t, int part) const {
    double separation = -std::numeric_limits<double>::infinity();
    for (std::size_t i = part_begin_[part]; i < part_begin_[part + 1]; ++i) {
      separation = std::max(separation, facets_[i].a.dot(t) - facets_[i].h);
    }
    return -separation;
  }

  // The contacts at translation t, or nothing if W interpenetrates a part deeper than the
  // tolerance. Empty when W touches nothing. A contact that two facets of one part both hold
  // (facets whose normals differ by less than the tolerance allows) is kept once: its normal is
  // the one its features give, whichever facet found it.
  std::optional<std::vector<ElementaryContact>> ContactsAt(const Vector3& t) const {
    const double tol = scene_.tolerance;
    std::vector<ElementaryContact> contacts;
    for (std::size_t k = 0; k < scene_.environment.size(); ++k) {
      const double depth = Penetration(t, static_cast<int>(k));
      if (depth > tol) return std::nullopt;
      if (depth < -tol) continue;
      for (std::size_t i = part_begin_[k]; i < part_begin_[k + 1]; ++i) {
        if (facets_[i].a.dot(t) - facets_[i].h >= -tol) AddFacetContacts(facets_[i], t, contacts);
      }
    }
    std::sort(contacts.begin(), contacts.end(),
              [](const ElementaryContact& x, const ElementaryContact& y) { return x.label < y.label; });
    const auto same = [&](const ElementaryContact& x, const ElementaryContact& y) {
      return x.label == y.label && (x.contact.point - y.contact.point).norm() <= tol &&
             (x.contact.normal - y.contact.normal).norm() <= kDirectionEpsilon;
    };
    contacts.erase(std::unique(contacts.begin(), contacts.end(), same), contacts.end());
    return contacts;
  }

 private:
  bool Supports(const std::vector<Vector3>& points, std::array<int, 2> ids, const Vector3& a) const {
    double top = -std::numeric_limits<double>::infinity();
    for (const Vector3& p : points) top = std::max(top, a.dot(p));
    const double slack = kDirectionEpsilon * (1.0 + std::abs(top));
    return top - a.dot(points[ids[0]]) <= slack && top - a.dot(points[ids[1]]) <= slack;
  }

  Facet MakeFacet(const Vector3& a, int part, const std::map<std::pair<int, int>, int>& object_edges,
                  const std::map<std::pair<int, int>, int>& environment_edges) const {
    const ConvexPolyhedron& e = scene_.environment[part].shape;
    const double tol = scene_.tolerance;
    Facet f;
    f.a = a;
    f.part = part;
    const int axis = [&] {
      int i;
      a.cwiseAbs().minCoeff(&i);
      return i;
    }();
    f.u = Vector3::Unit(axis).cross(a).normalized();
    f.v = a.cross(f.u);
    double low = std::numeric_limits<double>::infinity();
    double high = -std::numeric_limits<double>::infinity();
    for (const Vector3& w : object_) low = std::min(low, a.dot(w));
    for (const Vector3& p : e.vertices()) high = std::max(high, a.dot(p));
    f.h = high - low;
    std::vector<int> object_ids, environment_ids;
    for (std::size_t i = 0; i < object_.size(); ++i) {
      if (a.dot(object_[i]) <= low + tol) object_ids.push_back(static_cast<int>(i));
    }
    for (std::size_t i = 0; i < e.vertices().size(); ++i) {
      if (a.dot(e.vertices()[i]) >= high - tol) environment_ids.push_back(static_cast<int>(i));
    }
    f.object = MakeSupportPolygon(object_ids, object_, f.u, f.v, tol, object_edges, scene_.object,
                                  rotation_.transpose() * -a);
    f.environment = MakeSupportPolygon(environment_ids, e.vertices(), f.u, f.v, tol, environment_edges, e, a);
    return f;
  }

  // SPEC §2's normal for a contact of these features: E's face normal (B), minus W's rotated face
  // normal (A), the edges' common perpendicular (C). The facet's own normal equals it unless the
  // facet was merged with a nearby one; for a degenerate touch (a vertex on an edge) it is the
  // facet's normal, which lies between the faces' normals there.
  Vector3 SpecNormal(const Facet& f, const ContactFeatures& features) const {
    using Kind = Feature::Kind;
    const ConvexPolyhedron& e = scene_.environment[f.part].shape;
    if (features.object.kind == Kind::kVertex && features.environment.kind == Kind::kFace) {
      return e.faces()[features.environment.index].normal;
    }
    if (features.object.kind == Kind::kFace && features.environment.kind == Kind::kVertex) {
      return -(rotation_ * scene_.object.faces()[features.object.index].normal);
    }
    if (features.object.kind == Kind::kEdge && features.environment.kind == Kind::kEdge) {
      const PolyhedronEdge& we = scene_.object.edges()[features.object.index];
      const PolyhedronEdge& ee = e.edges()[features.environment.index];
      const Vector3 m = (object_[we.to] - object_[we.from]).cross(e.vertices()[ee.to] - e.vertices()[ee.from]);
      return (m.dot(f.a) < 0 ? -m : m).normalized();
    }
    return f.a;
  }

  void AddFacetContacts(const Facet& f, const Vector3& t, std::vector<ElementaryContact>& out) const {
    const double tol = scene_.tolerance;
    const Vector2 shift(f.u.dot(t), f.v.dot(t));
    SupportPolygon placed = f.object;
    for (Vector2& p : placed.points) p += shift;
    std::vector<ElementaryContact> found;
    const auto add = [&](ContactType type, const Vector3& point, ContactFeatures features) {
      for (const ElementaryContact& c : found) {
        if ((c.contact.point - point).norm() <= tol) return;
      }
      ElementaryContact c;
      c.contact.type = type;
      c.contact.point = point;
      c.contact.normal = SpecNormal(f, features);
      c.contact.mu = scene_.mu;
      c.contact.pyramid_sides = scene_.pyramid_sides;
      c.features = features;
      c.label = FeatureLabel(scene_, features);
      found.push_back(std::move(c));
    };
    const ConvexPolyhedron& e = scene_.environment[f.part].shape;
    for (std::size_t i = 0; i < placed.points.size(); ++i) {
      if (Inside(placed.points[i], f.environment, tol)) {
        add(ContactType::kB, object_[placed.vertices[i]],
            {{Feature::Kind::kVertex, placed.vertices[i]}, f.part, f.environment.feature});
      }
    }
    for (std::size_t i = 0; i < f.environment.points.size(); ++i) {
      if (Inside(f.environment.points[i], placed, tol)) {
        add(ContactType::kA, e.vertices()[f.environment.vertices[i]] - t,
            {placed.feature, f.part, {Feature::Kind::kVertex, f.environment.vertices[i]}});
      }
    }
    for (std::size_t i = 0; i < placed.edges.size(); ++i) {
      if (placed.edges[i] < 0) continue;
      const std::size_t i1 = (i + 1) % placed.points.size();
      const Vector2 p = placed.points[i];
      const Vector2 dp = placed.points[i1] - p;
      for (std::size_t j = 0; j < f.environment.edges.size(); ++j) {
        if (f.environment.edges[j] < 0) continue;
        const Vector2 q = f.environment.points[j];
        const Vector2 dq = f.environment.points[(j + 1) % f.environment.points.size()] - q;
        const double den = Cross2(dp, dq);
        if (std::abs(den) <= kDirectionEpsilon * dp.norm() * dq.norm()) continue;
        const double s = Cross2(q - p, dq) / den;
        const double r = Cross2(q - p, dp) / den;
        if (s < -tol / dp.norm() || s > 1 + tol / dp.norm() || r < -tol / dq.norm() ||
            r > 1 + tol / dq.norm()) {
          continue;
        }
        const Vector3 from = object_[placed.vertices[i]];
        const Vector3 to = object_[placed.vertices[i1]];
        add(ContactType::kC, from + std::clamp(s, 0.0, 1.0) * (to - from),
            {{Feature::Kind::kEdge, placed.edges[i]}, f.part, {Feature::Kind::kEdge, f.environment.edges[j]}});
      }
    }
    out.insert(out.end(), found.begin(), found.end());
  }

  const Scene& scene_;
  Matrix3 rotation_;
  std::vector<Vector3> object_;  // R (v - cog): W's vertices in frame C
  std::vector<Facet> facets_;    // part by part
  std::vector<std::size_t> part_begin_;  // part k's facets are [part_begin_[k], part_begin_[k + 1])
};

// The translations of C's origin to test at one orientation: on every contact surface (a facet
// plane that meets the translation box), every line where two meet or one meets a face of the box,
// and every point where three of these planes meet; surfaces and lines are sampled on a grid of
// the box's free axes, plus the point of each nearest the nominal.
class TranslationSampler {
 public:
  TranslationSampler(const Vector3& nominal, const Vector3& bound, int samples, double tolerance)
      : nominal_(nominal), bound_(bound), tolerance_(tolerance) {
    for (int i = 0; i < 3; ++i) {
      for (double side : bound[i] == 0 ? std::vector<double>{0.0} : std::vector<double>{-1.0, 1.0}) {
        Facet face;
        face.a = Vector3::Unit(i);
        face.h = nominal[i] + side * bound[i];
        box_faces_.push_back(face);
      }
      if (bound[i] == 0 || samples == 1) {
        values_[i] = {nominal[i]};
        continue;
      }
      for (int j = 0; j < samples; ++j) {
        values_[i].push_back(nominal[i] - bound[i] + 2 * bound[i] * j / (samples - 1));
      }
    }
  }

  // The planes of the box's faces, one per axis whose bound is 0.
  const std::vector<Facet>& BoxFaces() const { return box_faces_; }

  // Whether the plane a . t = h passes through the box.
  bool Meets(const Facet& f) const {
    return std::abs(f.a.dot(nominal_) - f.h) <= f.a.cwiseAbs().dot(bound_) + tolerance_;
  }

  template <typename Visit>
  void Plane(const Facet& f, Visit&& visit) const {
    const int k = FreestAxis(f.a);
    const int i1 = (k + 1) % 3, i2 = (k + 2) % 3;
    for (double x : values_[i1]) {
      for (double y : values_[i2]) {
        Vector3 t;
        t[i1] = x;
        t[i2] = y;
        t[k] = (f.h - f.a[i1] * x - f.a[i2] * y) / f.a[k];
        Offer(t, visit);
      }
    }
    Offer(Vector3(nominal_ + (f.h - f.a.dot(nominal_)) * f.a), visit);
  }

  template <typename Visit>
  void Line(const Facet& f, const Facet& g, Visit&& visit) const {
    const Vector3 d = f.a.cross(g.a);
    if (d.norm() <= kIntersectionEpsilon) return;
    const int k = FreestAxis(d);
    const int i1 = (k + 1) % 3, i2 = (k + 2) % 3;
    Eigen::Matrix2d m;
    m << f.a[i1], f.a[i2], g.a[i1], g.a[i2];
    const Eigen::Matrix2d inverse = m.inverse();
    for (double x : values_[k]) {
      const Eigen::Vector2d rest = inverse * Eigen::Vector2d(f.h - f.a[k] * x, g.h - g.a[k] * x);
      Vector3 t;
      t[k] = x;
      t[i1] = rest[0];
      t[i2] = rest[1];
      Offer(t, visit);
    }
    Eigen::Matrix<double, 2, 3> a;
    a.row(0) = f.a.transpose();
    a.row(1) = g.a.transpose();
    const Eigen::Vector2d residual = Eigen::Vector2d(f.h, g.h) - a * nominal_;
    Offer(Vector3(nominal_ + a.transpose() * (a * a.transpose()).inverse() * residual), visit);
  }

  template <typename Visit>
  void Point(const Facet& f, const Facet& g, const Facet& l, Visit&& visit) const {
    Matrix3 a;
    a.row(0) = f.a.transpose();
    a.row(1) = g.a.transpose();
    a.row(2) = l.a.transpose();
    if (std::abs(a.determinant()) <= kIntersectionEpsilon) return;
    Offer(Vector3(a.inverse() * Vector3(f.h, g.h, l.h)), visit);
  }

 private:
  // The axis along which to solve (a plane's normal) or step (a line's direction): the largest
  // component among the axes the box is not flat in, so that solutions stay in the box.
  int FreestAxis(const Vector3& v) const {
    Vector3 weight = v.cwiseAbs();
    for (int i = 0; i < 3; ++i) {
      if (bound_[i] == 0) weight[i] *= kIntersectionEpsilon;
    }
    int k;
    weight.maxCoeff(&k);
    return k;
  }

  template <typename Visit>
  void Offer(const Vector3& t, Visit&& visit) const {
    if (((t - nominal_).cwiseAbs() - bound_).maxCoeff() <= tolerance_) visit(t);
  }

  Vector3 nominal_;
  Vector3 bound_;
  double tolerance_;
  std::array<std::vector<double>, 3> values_;
  std::vector<Facet> box_faces_;
};

// A formation found at one orientation, at the sampled translation nearest the nominal one.
struct Candidate {
  std::vector<ElementaryContact> contacts;
  Vector3 translation;
  double offset = 0;
};

std::string KindLetter(Feature::Kind kind) {
  switch (kind) {
    case Feature::Kind::kVertex:
      return "v";
    case Feature::Kind::kEdge:
      return "e";
    case Feature::Kind::kFace:
      return "f";
  }
  CFID_DEMAND(false);
}

// Whether two contact sets are the same up to order: every contact of one has a contact of the
// other at the same point (within the tolerance) with the same normal.
bool SameContacts(const std::vector<Contact>& x, const std::vector<Contact>& y, double tolerance) {
  if (x.size() != y.size()) return false;
  const auto has = [&](const std::vector<Contact>& set, const Contact& c) {
    return std::any_of(set.begin(), set.end(), [&](const Contact& d) {
      return (c.point - d.point).norm() <= tolerance && (c.normal - d.normal).norm() <= kDirectionEpsilon;
    });
  };
  return std::all_of(x.begin(), x.end(), [&](const Contact& c) { return has(y, c); }) &&
         std::all_of(y.begin(), y.end(), [&](const Contact& c) { return has(x, c); });
}

// A key equal for contact sets that SameContacts may find equal: the count and the sorted normals
// rounded to 1e-6 (two normals within kDirectionEpsilon straddle a rounding boundary only
// rarely, and then a duplicate is kept, never a distinct formation dropped).
std::vector<long long> ShapeKey(const std::vector<Contact>& contacts) {
  std::vector<std::array<long long, 3>> normals;
  for (const Contact& c : contacts) {
    normals.push_back({std::llround(c.normal.x() * 1e6), std::llround(c.normal.y() * 1e6),
                       std::llround(c.normal.z() * 1e6)});
  }
  std::sort(normals.begin(), normals.end());
  std::vector<long long> key = {static_cast<long long>(contacts.size())};
  for (const auto& n : normals) key.insert(key.end(), n.begin(), n.end());
  return key;
}

nlohmann::json Json(const Vector3& v) { return {v.x(), v.y(), v.z()}; }

// A formation's short label: the environment parts it touches, each with its number of contacts,
// in the scene's order, then its orientation: `floor(4) + wall_xm(4) @o0`. A label beyond
// kMaxLabelLength is cut (at a UTF-8 character) with "...".
std::string ShortLabel(const Scene& scene, const std::vector<ContactFeatures>& features, std::size_t orientation) {
  std::vector<int> count(scene.environment.size(), 0);
  for (const ContactFeatures& f : features) ++count[static_cast<std::size_t>(f.part)];
  std::string label;
  for (std::size_t p = 0; p < count.size(); ++p) {
    if (count[p] == 0) continue;
    if (!label.empty()) label += " + ";
    label += scene.environment[p].name + "(" + std::to_string(count[p]) + ")";
  }
  const std::string pose = " @o" + std::to_string(orientation);
  if (label.size() + pose.size() > kMaxLabelLength) {
    std::size_t cut = kMaxLabelLength - pose.size() - 3;
    while (cut > 0 && (static_cast<unsigned char>(label[cut]) & 0xC0) == 0x80) --cut;  // not inside a character
    label = label.substr(0, cut) + "...";
  }
  return label + pose;
}

}  // namespace

std::string FeatureLabel(const Scene& scene, const ContactFeatures& features) {
  return "W." + KindLetter(features.object.kind) + std::to_string(features.object.index) + "~" +
         scene.environment.at(features.part).name + "." + KindLetter(features.environment.kind) +
         std::to_string(features.environment.index);
}

Matrix3 EulerXyz(const Vector3& offset) {
  return (Eigen::AngleAxisd(offset.x(), Vector3::UnitX()) * Eigen::AngleAxisd(offset.y(), Vector3::UnitY()) *
          Eigen::AngleAxisd(offset.z(), Vector3::UnitZ()))
      .toRotationMatrix();
}

std::vector<Vector3> OrientationGrid(const Scene& scene) {
  std::array<std::vector<double>, 3> values;
  const int levels = scene.resolution.rotation_levels;
  for (int i = 0; i < 3; ++i) {
    const double bound = scene.uncertainty.rotation[i];
    if (bound == 0 || levels == 1) {
      values[i] = {0.0};
      continue;
    }
    for (int j = 0; j < levels; ++j) {
      // The middle level is exactly 0, the nominal orientation.
      values[i].push_back(2 * j == levels - 1 ? 0.0 : bound * (2.0 * j / (levels - 1) - 1));
    }
  }
  std::vector<Vector3> grid;
  for (double a : values[0]) {
    for (double b : values[1]) {
      for (double c : values[2]) grid.emplace_back(a, b, c);
    }
  }
  const auto key = [](const Vector3& o) {
    return std::make_tuple((o.array() != 0).count(), o.cwiseAbs().sum(), o.x(), o.y(), o.z());
  };
  std::stable_sort(grid.begin(), grid.end(), [&](const Vector3& p, const Vector3& q) { return key(p) < key(q); });
  return grid;
}

HypothesisSet Hypothesize(const Scene& scene, std::size_t max_hypotheses) {
  HypothesisSet set;
  long long orientations = 1;
  for (int i = 0; i < 3; ++i) {
    if (scene.uncertainty.rotation[i] > 0) orientations *= scene.resolution.rotation_levels;
  }
  CFID_THROW_UNLESS(orientations <= kMaxOrientations,
                    "the orientation grid would have " + std::to_string(orientations) + " orientations (at most " +
                        std::to_string(kMaxOrientations) + "): lower the rotation resolution");
  const std::vector<Vector3> grid = OrientationGrid(scene);
  set.orientations = static_cast<int>(grid.size());
  // C's origin at the nominal pose; rotations turn W about it, so it stays put.
  const Vector3 origin = scene.nominal.rotation * scene.center_of_gravity + scene.nominal.translation;
  const TranslationSampler sampler(origin, scene.uncertainty.translation, scene.resolution.translation_samples,
                                   scene.tolerance);
  // Formations that may be duplicates share a key, so each is compared with few others.
  std::map<std::vector<long long>, std::vector<std::size_t>> by_shape;
  for (std::size_t o = 0; o < grid.size(); ++o) {
    const Matrix3 rotation = EulerXyz(grid[o]) * scene.nominal.rotation;
    const OrientedScene oriented(scene, rotation);
    std::vector<const Facet*> reachable;
    for (const Facet& f : oriented.facets()) {
      if (sampler.Meets(f)) reachable.push_back(&f);
    }
    std::map<std::string, Candidate> found;
    const auto visit = [&](const Vector3& t) {
      ++set.poses_tested;
      std::optional<std::vector<ElementaryContact>> contacts = oriented.ContactsAt(t);
      if (!contacts) {
        ++set.poses_interpenetrating;
        return;
      }
      if (contacts->empty()) return;
      ++set.poses_in_contact;
      std::string key;
      for (const ElementaryContact& c : *contacts) key += (key.empty() ? "" : "+") + c.label;
      const double offset = (t - origin).norm();
      const auto it = found.find(key);
      if (it == found.end() || offset < it->second.offset) found[key] = {std::move(*contacts), t, offset};
    };
    // The box's faces join the contact surfaces' lines and points, so that contact regions cut by
    // the box (or lying in a flat box, where a bound is 0) are sampled where they are.
    std::vector<const Facet*> planes = reachable;
    for (const Facet& f : sampler.BoxFaces()) planes.push_back(&f);
    for (std::size_t i = 0; i < reachable.size(); ++i) {
      sampler.Plane(*planes[i], visit);
      for (std::size_t j = i + 1; j < planes.size(); ++j) {
        sampler.Line(*planes[i], *planes[j], visit);
        for (std::size_t k = j + 1; k < planes.size(); ++k) {
          sampler.Point(*planes[i], *planes[j], *planes[k], visit);
        }
      }
    }
    std::vector<std::pair<std::string, Candidate>> ordered(found.begin(), found.end());
    std::stable_sort(ordered.begin(), ordered.end(), [](const auto& x, const auto& y) {
      return x.second.contacts.size() > y.second.contacts.size();
    });
    for (auto& [key, candidate] : ordered) {
      std::vector<Contact> contacts;
      std::vector<ContactFeatures> features;
      for (const ElementaryContact& c : candidate.contacts) {
        contacts.push_back(c.contact);
        features.push_back(c.features);
      }
      std::vector<std::size_t>& bucket = by_shape[ShapeKey(contacts)];
      const bool duplicate = std::any_of(bucket.begin(), bucket.end(), [&](std::size_t g) {
        return SameContacts(set.formations[g].formation.contacts(), contacts, scene.tolerance);
      });
      if (duplicate) {
        ++set.duplicates;
        continue;
      }
      PoseElement pose;
      pose.orientation = static_cast<int>(o);
      pose.rotation_offset = grid[o];
      pose.pose.rotation = rotation;
      pose.pose.translation = candidate.translation - rotation * scene.center_of_gravity;
      CFID_THROW_UNLESS(set.formations.size() < max_hypotheses,
                        "more than " + std::to_string(max_hypotheses) + " hypotheses by orientation " + std::to_string(o) +
                            " of " + std::to_string(grid.size()) +
                            " (the limit; --max-hypotheses raises it, a lower resolution gives fewer)");
      bucket.push_back(set.formations.size());
      std::string label = ShortLabel(scene, features, o);
      set.formations.push_back({ContactFormation(key + "@o" + std::to_string(o), std::move(contacts),
                                                 pose.rotation_offset, std::move(label)),
                                std::move(features), pose});
    }
  }
  CFID_THROW_UNLESS(!set.formations.empty(),
                    "no pose within the uncertainty touches the environment without interpenetrating it (" +
                        std::to_string(set.poses_tested) + " poses tested, " +
                        std::to_string(set.poses_interpenetrating) + " interpenetrating)");
  return set;
}

void SaveHypotheses(const std::string& path, const Scene& scene, const HypothesisSet& set) {
  std::ostringstream out;
  out << "{\n  \"format\": \"" << kHypothesesFormat << "\",\n"
      << "  \"defaults\": " << nlohmann::json{{"mu", scene.mu}, {"pyramid_sides", scene.pyramid_sides}}.dump()
      << ",\n  \"hypotheses\": [";
  for (std::size_t i = 0; i < set.formations.size(); ++i) {
    const GeneratedFormation& g = set.formations[i];
    const Matrix3& r = g.pose.pose.rotation;
    const nlohmann::json pose = {
        {"orientation", g.pose.orientation},
        {"rotation_offset", Json(g.pose.rotation_offset)},
        {"rotation", {Json(r.row(0)), Json(r.row(1)), Json(r.row(2))}},
        {"translation", Json(g.pose.pose.translation)}};
    out << (i == 0 ? "\n" : ",\n") << "    {\n      \"name\": " << nlohmann::json(g.formation.name()).dump()
        << ",\n      \"label\": " << nlohmann::json(g.formation.label()).dump() << ",\n      \"pose\": " << pose.dump() << ",\n      \"contacts\": [";
    const std::vector<Contact>& contacts = g.formation.contacts();
    for (std::size_t j = 0; j < contacts.size(); ++j) {
      const nlohmann::json contact = {{"type", to_string(contacts[j].type)},
                                      {"point", Json(contacts[j].point)},
                                      {"normal", Json(contacts[j].normal)}};
      out << (j == 0 ? "\n" : ",\n") << "        " << contact.dump();
    }
    out << "\n      ]\n    }";
  }
  out << "\n  ]\n}\n";
  internal::WriteFileAtomically(path, out.str(), "hypotheses");
}

}  // namespace cfid
