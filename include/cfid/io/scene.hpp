#pragma once
/// @file
/// The scene file, `cfid-scene/1`: the geometry and pose uncertainty that the hypothesis phase
/// starts from (paper section 1; fields in docs/file-formats.md, method in docs/hypothesis.md).

#include <string>
#include <utility>
#include <vector>

#include "cfid/model/polyhedron.hpp"
#include "cfid/model/wrench.hpp"

namespace cfid {

/// The `format` value of a scene file.
inline constexpr const char* kSceneFormat = "cfid-scene/1";

/// A rigid placement of W's body frame in the world: `x_world = rotation * x_body + translation`.
struct Pose {
  Matrix3 rotation = Matrix3::Identity();
  Vector3 translation = Vector3::Zero();
};

/// Bounds on how far the true pose may be from the nominal one. The true pose is
/// `R = Rx(a) Ry(b) Rz(c) R_nominal`, `t = t_nominal + d`, with `|a|, |b|, |c| <= rotation` (XYZ
/// Euler angles in radians, about world axes through the centre of gravity, as the paper's
/// `(0, δβ, δγ)`) and `|d_i| <= translation_i` (length units).
struct PoseUncertainty {
  Vector3 translation = Vector3::Zero();
  Vector3 rotation = Vector3::Zero();
};

/// How finely the hypothesis phase samples the pose uncertainty (docs/hypothesis.md).
struct SceneResolution {
  /// Orientations per uncertain rotation axis, evenly spaced over `[-bound, bound]`; odd, so that
  /// the nominal orientation is one of them.
  int rotation_levels = 3;
  /// Samples per uncertain translation axis on each contact surface and contact line.
  int translation_samples = 5;
};

/// The largest rotation bound accepted: beyond it "uncertainty" is a different task (a search).
inline constexpr double kMaxRotationBound = 0.5;
/// The most rotation levels or translation samples accepted per axis.
inline constexpr int kMaxResolution = 101;
/// The most orientations the grid may have (levels to the power of the uncertain axes).
inline constexpr long long kMaxOrientations = 100000;
/// The largest coordinate accepted in a scene (vertices, centre of gravity, pose): beyond it the
/// geometry's products lose the precision the tolerance needs.
inline constexpr double kMaxSceneCoordinate = 1e12;
/// The tolerance must be below this fraction of the shortest edge of W and of every part, so that
/// distinct features never merge.
inline constexpr double kMaxToleranceFraction = 0.01;

/// One convex part of the environment E, in world coordinates.
struct EnvironmentPart {
  /// Names its features in hypothesis names (`plate.f5`); unique, and never `W`.
  std::string name;
  ConvexPolyhedron shape;
};

/// Everything the hypothesis phase needs.
///
/// Invariants (LoadScene checks them): at least one environment part; every coordinate at most
/// kMaxSceneCoordinate in magnitude; the bounds are non-negative and the rotation bounds at most
/// kMaxRotationBound; `nominal.rotation` is a rotation
/// (orthonormal with determinant +1 within 1e-6, as SensorFrame checks); `tolerance > 0`; `mu >= 0`; `pyramid_sides` within
/// the contact's range; resolution levels odd and within kMaxResolution.
struct Scene {
  /// A scene of `object` alone; the loader fills in the rest.
  explicit Scene(ConvexPolyhedron object_shape) : object(std::move(object_shape)) {}

  /// W in its body frame.
  ConvexPolyhedron object;
  /// W's centre of gravity in its body frame: frame C's origin (SPEC §2).
  Vector3 center_of_gravity = Vector3::Zero();
  std::vector<EnvironmentPart> environment;
  Pose nominal;
  PoseUncertainty uncertainty;
  /// Two features closer than this touch; a pose that interpenetrates deeper is impossible.
  double tolerance = 1e-6;
  /// The friction coefficient and pyramid side count given to every generated contact.
  double mu = 0.0;
  int pyramid_sides = 8;
  SceneResolution resolution;
};

/// The bound on the tolerance: kMaxToleranceFraction times the shortest edge of W and the parts.
[[nodiscard]] double LargestTolerance(const Scene& scene);

/// Reads and validates a scene file.
/// @throws cfid::Error as `PATH: FIELD: problem` for a missing or unreadable file, malformed JSON,
///   a wrong format tag, an unknown field, a value of the wrong type or shape, a non-finite number,
///   a polyhedron that is not convex with an interior (ConvexPolyhedron's checks), a duplicate or
///   reserved part name, a matrix that is not a rotation, a negative bound, a friction coefficient
///   or pyramid side count that a contact would refuse (ContactProblem),
///   a non-positive tolerance, or a resolution that is even or out of range.
[[nodiscard]] Scene LoadScene(const std::string& path);

}  // namespace cfid
