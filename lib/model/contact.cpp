#include "cfid/model/contact.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

#include "cfid/common/error.hpp"

namespace cfid {
namespace {

// The smallest tangential part of a user tangent accepted before projection: below it the
// tangent is (numerically) parallel to the normal and defines no direction.
constexpr double kMinTangentialPart = 1e-6;

double RoundToDirectionGrid(double x) {
  return std::ldexp(std::nearbyint(std::ldexp(x, kDirectionGridBits)), -kDirectionGridBits);
}

bool IsControl(char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }

// Whether `text` is well-formed UTF-8 (RFC 3629: shortest forms, no surrogates, at most U+10FFFF).
bool IsUtf8(const std::string& text) {
  for (std::size_t i = 0; i < text.size();) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
    const unsigned char lead = byte(i);
    const std::size_t length = lead < 0x80 ? 1 : (lead >> 5) == 0x6 ? 2 : (lead >> 4) == 0xE ? 3 : (lead >> 3) == 0x1E ? 4 : 0;
    if (length == 0 || i + length > text.size()) return false;
    std::uint32_t code = length == 1 ? lead : lead & (0x7F >> length);
    for (std::size_t k = 1; k < length; ++k) {
      if ((byte(i + k) & 0xC0) != 0x80) return false;
      code = (code << 6) | (byte(i + k) & 0x3F);
    }
    static constexpr std::uint32_t kLeast[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (code < kLeast[length] || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return false;
    i += length;
  }
  return true;
}

// What names and labels have in common: no control character, UTF-8.
std::string TextProblem(const std::string& text) {
  if (std::any_of(text.begin(), text.end(), IsControl)) return "must not contain control characters";
  if (!IsUtf8(text)) return "must be UTF-8";
  return "";
}

}  // namespace

const char* to_string(ContactType type) {
  switch (type) {
    case ContactType::kA: return "A";
    case ContactType::kB: return "B";
    case ContactType::kC: return "C";
  }
  return "?";
}

std::string ContactProblem(const Contact& c) {
  std::ostringstream out;
  out.precision(9);
  if (!c.point.allFinite()) {
    out << "point: must be 3 finite numbers";
  } else if (c.point.cwiseAbs().maxCoeff() > kMaxCoordinate) {
    out << "point: too far from the origin of C (a coordinate exceeds " << kMaxCoordinate
        << ": the moments r x d could overflow a double)";
  } else if (!c.normal.allFinite()) {
    out << "normal: must be 3 finite numbers";
  } else if (std::abs(c.normal.norm() - 1.0) > kUnitNormalTolerance) {
    out << "normal: not unit length (|n| = " << c.normal.norm() << ", tolerance "
        << kUnitNormalTolerance << ")";
  } else if (!(std::isfinite(c.mu) && c.mu >= 0)) {
    out << "mu: must be finite and >= 0 (got " << c.mu << ")";
  } else if (c.mu > kMaxFriction) {
    out << "mu: too large (at most " << kMaxFriction << ", got " << c.mu << ")";
  } else if (c.mu > 0 && !(c.pyramid_sides >= kMinPyramidSides && c.pyramid_sides <= kMaxPyramidSides)) {
    out << "pyramid_sides: must be an integer in [" << kMinPyramidSides << ", " << kMaxPyramidSides
        << "] (got " << c.pyramid_sides << ")";
  } else if (c.mu > 0 && c.mu * (1 - std::cos(2 * M_PI / c.pyramid_sides)) < kMinPyramidDepth) {
    // Below this the edges, rounded to the 2^-30 grid, may no longer form a convex pyramid.
    out << "mu: too small for a " << c.pyramid_sides << "-sided pyramid (mu (1 - cos(2 pi / m)) "
        << "must be at least " << kMinPyramidDepth << "; use 0 for a frictionless contact)";
  } else if (c.tangent.has_value()) {
    const Vector3& t = *c.tangent;
    if (!t.allFinite()) {
      out << "tangent: must be 3 finite numbers";
    } else if (t.isZero(0)) {
      out << "tangent: parallel to the normal (it is zero)";
    } else if (!(t.squaredNorm() <= std::numeric_limits<double>::max() &&
                 t.squaredNorm() >= std::numeric_limits<double>::min())) {
      out << "tangent: too large or too small to normalise in double precision";
    } else if ((t - t.dot(c.normal) * c.normal).norm() < kMinTangentialPart * t.norm()) {
      out << "tangent: parallel to the normal (it must have a part in the contact plane)";
    }
  }
  return out.str();
}

Vector3 DefaultTangent(const Vector3& n) {
  Eigen::Index axis = 0;
  n.cwiseAbs().minCoeff(&axis);
  const Vector3 e = Vector3::Unit(axis);
  return (e - e.dot(n) * n).normalized();
}

Vector3 PyramidNormal(const Contact& c) {
  return c.mu == 0 ? Vector3(FrictionPyramidEdges(c).col(0)) : c.normal;
}

Eigen::Matrix3Xd FrictionPyramidEdges(const Contact& c) {
  CFID_DEMAND(ContactProblem(c).empty());
  if (c.mu == 0) {
    return c.normal.unaryExpr(&RoundToDirectionGrid);
  }
  const Vector3 t_raw = c.tangent.value_or(DefaultTangent(c.normal));
  const Vector3 t = (t_raw - t_raw.dot(c.normal) * c.normal).normalized();
  const Vector3 o = c.normal.cross(t);
  const int m = c.pyramid_sides;
  Eigen::Matrix3Xd edges(3, m);
  for (int k = 0; k < m; ++k) {
    const double angle = 2.0 * M_PI * k / m;
    const Vector3 d = c.normal + c.mu * (std::cos(angle) * t + std::sin(angle) * o);
    edges.col(k) = d.unaryExpr(&RoundToDirectionGrid);
  }
  return edges;
}

ContactFormation::ContactFormation(std::string name, std::vector<Contact> contacts,
                                   std::optional<Vector3> orientation_offset, std::string label)
    : name_(std::move(name)),
      contacts_(std::move(contacts)),
      orientation_offset_(std::move(orientation_offset)),
      label_(std::move(label)) {
  const std::string name_problem = NameProblem(name_);
  CFID_THROW_UNLESS(name_problem.empty(), "name: " + name_problem);
  const std::string label_problem = LabelProblem(label_);
  CFID_THROW_UNLESS(label_problem.empty(), "label: " + label_problem);
  CFID_THROW_UNLESS(!orientation_offset_ || orientation_offset_->allFinite(),
                    "pose.rotation_offset: must be finite");
  CFID_THROW_UNLESS(!contacts_.empty(), "contacts: a contact formation needs at least one contact");
  for (std::size_t j = 0; j < contacts_.size(); ++j) {
    const std::string problem = ContactProblem(contacts_[j]);
    CFID_THROW_UNLESS(problem.empty(), "contacts[" + std::to_string(j) + "]." + problem);
  }
}

std::string LabelProblem(const std::string& label) {
  if (label.size() > kMaxLabelLength) return "longer than " + std::to_string(kMaxLabelLength) + " bytes";
  return TextProblem(label);
}

std::string NameProblem(const std::string& name) {
  if (name.empty()) return "must be a non-empty string";
  return TextProblem(name);
}

std::string FeatureSetName(const std::string& formation_name) {
  return formation_name.substr(0, formation_name.rfind('@'));
}

int PyramidEdgeCount(const Contact& contact) { return contact.mu == 0 ? 1 : contact.pyramid_sides; }

int ContactFormation::generator_count() const {
  int count = 0;
  for (const Contact& c : contacts_) count += PyramidEdgeCount(c);
  return count;
}

}  // namespace cfid
