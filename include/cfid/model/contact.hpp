#pragma once
/// @file
/// Elementary contacts, their inscribed friction pyramids, and contact formations (paper
/// sections 2 and 4; SPEC §2).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cfid/model/wrench.hpp"

namespace cfid {

/// The three elementary contacts between polyhedra W (held) and E (environment), paper section 2.
enum class ContactType {
  kA,  ///< face of W on a vertex of E; `n` = minus the outward normal of W's face
  kB,  ///< vertex of W on a face of E; `n` = outward normal of E's face
  kC,  ///< edge of W on an edge of E; `n` perpendicular to both edges, from E into W
};

/// "A", "B" or "C".
[[nodiscard]] const char* to_string(ContactType type);

/// One point contact, everything expressed in frame C.
struct Contact {
  ContactType type = ContactType::kB;
  /// `r_j`: the contact point.
  Vector3 point = Vector3::Zero();
  /// `n_j`: unit normal pointing INTO W (the direction of the normal force E exerts on W).
  Vector3 normal = Vector3::UnitZ();
  /// `mu_j >= 0`: Coulomb friction coefficient; 0 means frictionless.
  double mu = 0.0;
  /// `m_j >= 3`: number of sides of the inscribed friction pyramid (ignored when mu = 0).
  int pyramid_sides = 8;
  /// `t_j`: the first pyramid edge's tangential direction. Projected onto the plane normal to
  /// `n_j` and normalised; when absent, DefaultTangent(normal) is used.
  std::optional<Vector3> tangent;
};

/// The range of pyramid side counts `m_j` accepted. Beyond 256 sides the inscribed pyramid's error
/// (below 1e-4 relative) is far under any friction coefficient's uncertainty: more is a mistake.
inline constexpr int kMinPyramidSides = 3;
inline constexpr int kMaxPyramidSides = 256;

/// The largest friction coefficient accepted (real ones are below 2).
inline constexpr double kMaxFriction = 1e3;
/// The smallest inward depth `mu (1 - cos(2π/m))` of a pyramid's edge midpoints: 2^-20, a
/// thousand times the rounding of its edges, so that the rounded pyramid stays convex with the
/// edges in cyclic order.
inline constexpr double kMinPyramidDepth = 0x1.0p-20;
/// The largest coordinate of a contact point accepted: moments r x d then stay finite.
inline constexpr double kMaxCoordinate = 1e100;

/// Tolerance on `|n| = 1` (SPEC §4: a normal off by more is an error, never silently normalised).
inline constexpr double kUnitNormalTolerance = 1e-6;

/// Why `contact` is invalid, as `field: problem` (for example `normal: not unit length ...`), or
/// an empty string when it is valid. This is the one place the rules of a contact are written.
[[nodiscard]] std::string ContactProblem(const Contact& contact);

/// The deterministic default tangent for a normal `n`: the world axis least aligned with `n`
/// (the first such axis on a tie), projected onto the plane normal to `n` and normalised.
[[nodiscard]] Vector3 DefaultTangent(const Vector3& n);

/// Pyramid edge directions are rounded to multiples of 2^-kDirectionGridBits before use, so that
/// their exact rationals stay small (cos and sin make the edges approximations anyway; the
/// rounding moves an edge by at most 2^-31 per component). See docs/design.md.
inline constexpr int kDirectionGridBits = 30;

/// The edges of the friction pyramid inscribed in the Coulomb cone (SPEC §2, eq. 28), as
/// columns: `d_k = n + mu (cos(2πk/m) t + sin(2πk/m) o)`, `o = n x t`, k = 0..m-1, rounded to the
/// dyadic grid of kDirectionGridBits. A frictionless contact has the single edge `n`.
/// @pre ContactProblem(contact) is empty.
[[nodiscard]] Eigen::Matrix3Xd FrictionPyramidEdges(const Contact& contact);

/// The normal of `contact` as its friction pyramid has it: the normal itself for a contact
/// with friction (the axis of its pyramid, inside it), the pyramid's single edge (the normal
/// rounded to the grid) for a frictionless one; so a force along it is always one the contact
/// can exert.
/// @pre ContactProblem(contact) is empty.
[[nodiscard]] Vector3 PyramidNormal(const Contact& contact);

/// The number of columns of FrictionPyramidEdges(contact): 1 when frictionless, else the side
/// count.
[[nodiscard]] int PyramidEdgeCount(const Contact& contact);

/// The longest label a formation may have: a label is for tables and plots.
inline constexpr std::size_t kMaxLabelLength = 80;

/// Why `label` cannot be a formation's label (longer than kMaxLabelLength bytes, a control
/// character, which would break the one-line outputs, or not UTF-8), or an empty string when it
/// can.
[[nodiscard]] std::string LabelProblem(const std::string& label);

/// Why `name` cannot be a formation's name (empty, a control character, or not UTF-8), or an
/// empty string when it can.
[[nodiscard]] std::string NameProblem(const std::string& name);

/// A hypothesised contact formation: a named set of point contacts that act together.
///
/// Invariant: NameProblem and LabelProblem are empty for the name and the label, every contact
/// is valid (ContactProblem is empty), and the orientation offset, when present, is finite.
class ContactFormation {
 public:
  /// @param orientation_offset where the hypothesis phase found the formation: the XYZ Euler
  ///   angles (radians) of its orientation relative to the nominal one (docs/hypothesis.md), or
  ///   empty for a formation not from a pose grid. Only the neighbour graph uses it.
  /// @param label a short name for people, not necessarily unique (`hypothesize` writes the
  ///   parts in contact and the pose: `floor(4) + wall_xm(4) @o0`), or empty
  /// @throws cfid::Error naming `contacts[j].field` if a contact is invalid, if the name or the
  ///   label has a NameProblem or LabelProblem, if `contacts` is empty, or if the offset is not
  ///   finite.
  ContactFormation(std::string name, std::vector<Contact> contacts,
                   std::optional<Vector3> orientation_offset = std::nullopt, std::string label = {});

  const std::string& name() const { return name_; }
  /// The short label; empty when the formation has none.
  const std::string& label() const { return label_; }
  const std::vector<Contact>& contacts() const { return contacts_; }
  const std::optional<Vector3>& orientation_offset() const { return orientation_offset_; }
  /// The number of wrench generators, the sum over contacts of m_j (1 for a frictionless one).
  [[nodiscard]] int generator_count() const;

 private:
  std::string name_;
  std::vector<Contact> contacts_;
  std::optional<Vector3> orientation_offset_;
  std::string label_;
};

/// The name of a formation without its pose: the part of `formation_name` before its last '@'
/// (`hypothesize` names a formation by the features in contact, then `@` and its pose in D_s), or
/// the whole name when it has no '@'. Formations with the same feature set are one contact
/// formation at different poses.
[[nodiscard]] std::string FeatureSetName(const std::string& formation_name);

}  // namespace cfid
