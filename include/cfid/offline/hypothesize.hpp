#pragma once
/// @file
/// The hypothesis phase (paper section 1): from a scene's geometry and pose uncertainty, the
/// discrete set D_s of poses and the contact formations possible at each (docs/hypothesis.md).

#include <cstddef>
#include <string>
#include <vector>

#include "cfid/io/scene.hpp"
#include "cfid/model/contact.hpp"

namespace cfid {

/// A vertex, edge or face of a polyhedron, by its index there.
struct Feature {
  enum class Kind { kVertex, kEdge, kFace };
  Kind kind = Kind::kVertex;
  int index = 0;
};

/// Which features touch in one generated contact. The contact's type follows from them: a vertex
/// of W on a face of E is type B, a face of W on a vertex of E type A, and an edge of W crossing
/// an edge of E type C. A degenerate touch, a W vertex on an E edge or vertex, is type B, and an
/// E vertex on a W edge or vertex is type A.
struct ContactFeatures {
  Feature object;
  /// Index into Scene::environment.
  int part = 0;
  Feature environment;
};

/// `W.v3~plate.f5`: the object's feature, `~`, the environment part's name and feature.
[[nodiscard]] std::string FeatureLabel(const Scene& scene, const ContactFeatures& features);

/// One element of D_s: a pose of W, and which orientation of the grid it has.
struct PoseElement {
  /// Index into the orientation grid (OrientationGrid), nominal first.
  int orientation = 0;
  /// The XYZ Euler angles `(a, b, c)` of this orientation relative to the nominal one.
  Vector3 rotation_offset = Vector3::Zero();
  /// The pose of W's body frame, as in Scene::nominal.
  Pose pose;
};

/// One hypothesis the phase generates.
///
/// Invariant: `features` is parallel to `formation.contacts()`; every contact has the normal that
/// SPEC §2 gives its features (a degenerate touch has the normal of the obstacle facet it was
/// found on); points and normals are in frame C.
struct GeneratedFormation {
  /// Named by its sorted feature labels joined with `+`, then `@o` and the orientation index:
  /// `W.v0~plate.f5+W.v1~plate.f5@o0`.
  ContactFormation formation;
  std::vector<ContactFeatures> features;
  /// The pose it was found at: of the sampled poses in this orientation with exactly these
  /// contacts, the one nearest the nominal translation.
  PoseElement pose;
};

/// The output of the hypothesis phase, with counts that show how D_s was sampled.
struct HypothesisSet {
  /// Ordered by orientation, then by contact count (most first), then by the feature labels.
  std::vector<GeneratedFormation> formations;
  /// The number of orientations in the grid.
  int orientations = 0;
  /// Translations tested over all orientations (on contact surfaces, lines and points).
  long long poses_tested = 0;
  /// Of those, the ones rejected because W and E interpenetrate deeper than the tolerance.
  long long poses_interpenetrating = 0;
  /// Of those, the ones where W touches E: the elements of D_s.
  long long poses_in_contact = 0;
  /// Formations dropped because an earlier one has the same contacts (points within the tolerance,
  /// normals within 1e-9, in any order): at another orientation, or on another part at the same
  /// places.
  int duplicates = 0;
};

/// The orientation grid: the offsets `(a, b, c)` of SceneResolution::rotation_levels evenly spaced
/// values per axis with a non-zero bound (only 0 on the others), ordered by how many offsets are
/// non-zero, then by their sum of magnitudes, then lexicographically, so the nominal is first.
[[nodiscard]] std::vector<Vector3> OrientationGrid(const Scene& scene);

/// `Rx(a) Ry(b) Rz(c)` for `offset = (a, b, c)`.
[[nodiscard]] Matrix3 EulerXyz(const Vector3& offset);

/// The default limit on the formations one run of Hypothesize keeps (cfid hypothesize
/// --max-hypotheses): each takes a few kilobytes here and a conversion in cfid compile, and a
/// scene at the grid limit (kMaxOrientations, kMaxResolution) can give millions.
inline constexpr std::size_t kDefaultMaxHypotheses = 100'000;

/// Runs the hypothesis phase on `scene` (docs/hypothesis.md describes the method).
/// @throws cfid::Error if the orientation grid would exceed kMaxOrientations, if more than
///   `max_hypotheses` formations are found (the run stops at the first beyond), or if no pose
///   within the uncertainty touches E without interpenetrating it.
[[nodiscard]] HypothesisSet Hypothesize(const Scene& scene, std::size_t max_hypotheses = kDefaultMaxHypotheses);

/// Writes `set` as a `cfid-hypotheses/1` file, atomically; each hypothesis carries its pose.
/// @throws cfid::Error if the file cannot be written.
void SaveHypotheses(const std::string& path, const Scene& scene, const HypothesisSet& set);

}  // namespace cfid
