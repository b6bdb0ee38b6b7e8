// Agreement campaigns (issue 14): cfid's fast routes against independent methods on many random
// cases, run by scripts/agreement.sh, figures in docs/results.md ("Agreement campaigns").
//
//   cfid_agreement compile    [--count N] [--seed S] [--first I] [--budget SECONDS] [--out DIR]
//   cfid_agreement membership ...
//   cfid_agreement nnls       ...
//
// compile:    the certified floating conversion (what `cfid compile` takes when its certificate
//             holds) against cddlib's exact double description alone, compared exactly in
//             rationals, on random formations of 1-12 contacts, generic and degenerate.
// membership: the batched face-form test against the LP route of uncompiled hypotheses, on
//             readings sampled along rays that cross facets and the hull's tolerance slab.
// nnls:       NonNegativeLeastSquares, WeightedCone::Distance and WeightedCone::FaceDistance
//             against an enumeration of active sets in long double with a KKT check.
//
// Case i of a run draws only from a generator seeded by (seed, i), so `--first i --count 1`
// replays one case. Each disagreement (or failure) is written to DIR as a file a test can be made
// from; the last line printed is the summary, and the exit status is 1 on any disagreement or
// failure, 3 if the time budget ran out before the count.

#include <algorithm>
#include <array>
#include <bitset>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "cfid/common/error.hpp"
#include "cfid/io/hypotheses.hpp"
#include "cfid/model/cone.hpp"
#include "cfid/model/contact.hpp"
#include "cfid/model/error_box.hpp"
#include "cfid/offline/double_description.hpp"
#include "cfid/online/distance.hpp"
#include "cfid/online/lp.hpp"
#include "cfid/online/membership.hpp"
#include "cfid/online/nnls.hpp"
#include "offline/exact_face_form.hpp"
#include "support/random_formations.hpp"

namespace cfid::agreement {
namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::string campaign;
  long long count = 0;
  std::uint64_t seed = 1;
  long long first = 0;
  double budget_seconds = 3600;
  std::string out_dir = "agreement-failures";
};

// The tally every campaign prints, and its exit status.
struct Tally {
  long long cases = 0;
  long long disagreements = 0;
  long long failures = 0;  // an exception where the case is valid input: a crash of the route
  bool out_of_time = false;
};

std::mt19937_64 CaseRng(std::uint64_t seed, long long index) {
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(index >> 32)};
  return std::mt19937_64(sequence);
}

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

std::string Number(double x) {
  std::ostringstream out;
  out << std::setprecision(17) << x;
  return out.str();
}

std::string Vector3Json(const Vector3& v) {
  return "[" + Number(v.x()) + ", " + Number(v.y()) + ", " + Number(v.z()) + "]";
}

// A cfid-hypotheses/1 file holding `formation` with every double written to round-trip.
std::string HypothesesJson(const ContactFormation& formation) {
  std::ostringstream out;
  out << "{\n  \"format\": \"cfid-hypotheses/1\",\n  \"hypotheses\": [\n    {\n      \"name\": \""
      << formation.name() << "\",\n      \"contacts\": [\n";
  const std::vector<Contact>& contacts = formation.contacts();
  for (std::size_t j = 0; j < contacts.size(); ++j) {
    const Contact& c = contacts[j];
    out << "        { \"type\": \"" << to_string(c.type) << "\", \"point\": " << Vector3Json(c.point)
        << ", \"normal\": " << Vector3Json(c.normal) << ", \"mu\": " << Number(c.mu)
        << ", \"pyramid_sides\": " << c.pyramid_sides;
    if (c.tangent.has_value()) out << ", \"tangent\": " << Vector3Json(*c.tangent);
    out << " }" << (j + 1 < contacts.size() ? "," : "") << "\n";
  }
  out << "      ]\n    }\n  ]\n}\n";
  return out.str();
}

void WriteCase(const Options& options, const std::string& name, const std::string& text) {
  std::filesystem::create_directories(options.out_dir);
  const std::string path = options.out_dir + "/" + name;
  std::ofstream(path) << text;
  std::cout << "  written to " << path << "\n";
}

// ---------------------------------------------------------------------------------------------
// Random formations, generic and degenerate.

enum class Kind {
  kGeneric,         // points in a cube, normals within 60 degrees of +z (pointed cones)
  kAnyNormals,      // normals anywhere: cones that may hold a line or be the whole hull
  kCoplanar,        // every point in one plane (a face contact), often with one normal
  kCollinear,       // every point on one line (an edge contact)
  kRepeated,        // contacts repeated exactly, or a point repeated with another normal
  kNearlyParallel,  // normals within 1e-9..1e-4 of each other
  kTinyMu,          // mu just above the smallest the pyramid's depth allows (about 1e-6)
  kLargeMu,         // mu in [10, 1000]
  kFrictionless,    // every contact a single ray
  kMixed,           // frictionless and frictional contacts with different side counts
  kGrid,            // short dyadic coordinates and axis normals: symmetric, non-generic facets
};
constexpr int kKindCount = 11;

const char* KindName(Kind kind) {
  static constexpr const char* kNames[kKindCount] = {
      "generic", "any-normals", "coplanar", "collinear", "repeated", "nearly-parallel",
      "tiny-mu", "large-mu", "frictionless", "mixed", "grid"};
  return kNames[static_cast<int>(kind)];
}

double SmallestMu(int sides) { return kMinPyramidDepth / (1 - std::cos(2 * M_PI / sides)); }

Vector3 RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> gaussian;
  Vector3 v(gaussian(rng), gaussian(rng), gaussian(rng));
  return v.normalized();
}

// A formation of `contacts` contacts of `kind`, `sides`-sided pyramids (some kinds vary them).
ContactFormation MakeFormation(Kind kind, int contacts, int sides, std::mt19937_64& rng,
                               const std::string& name) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gaussian;
  const double tilt = kind == Kind::kAnyNormals ? M_PI : M_PI / 3;
  const double mu = 0.1 + 0.9 * unit(rng);
  std::vector<Contact> list =
      testing::RandomFormation({contacts, sides, mu, tilt}, rng, name).contacts();
  switch (kind) {
    case Kind::kGeneric:
    case Kind::kAnyNormals:
      break;
    case Kind::kCoplanar: {
      const double z = -5 + 10 * unit(rng);
      const bool one_normal = unit(rng) < 0.7;
      for (Contact& c : list) {
        c.point.z() = z;
        if (one_normal) c.normal = Vector3::UnitZ();
      }
      break;
    }
    case Kind::kCollinear: {
      const Vector3 origin = list.front().point;
      const Vector3 direction = RandomUnit(rng);
      const bool one_normal = unit(rng) < 0.5;
      for (Contact& c : list) {
        c.point = origin + (-5 + 10 * unit(rng)) * direction;
        if (one_normal) c.normal = list.front().normal;
      }
      break;
    }
    case Kind::kRepeated: {
      const std::size_t distinct = std::max<std::size_t>(1, list.size() / 2);
      for (std::size_t j = distinct; j < list.size(); ++j) {
        const Contact& original = list[static_cast<std::size_t>(unit(rng) * distinct)];
        if (unit(rng) < 0.5) {
          list[j] = original;
        } else {
          list[j].point = original.point;
        }
      }
      break;
    }
    case Kind::kNearlyParallel: {
      const Vector3 normal = list.front().normal;
      for (Contact& c : list) {
        const double spread = std::pow(10.0, -9 + 5 * unit(rng));
        c.normal = (normal + spread * Vector3(gaussian(rng), gaussian(rng), gaussian(rng))).normalized();
      }
      break;
    }
    case Kind::kTinyMu:
      for (Contact& c : list) c.mu = SmallestMu(c.pyramid_sides) * (1 + 0.5 * unit(rng));
      break;
    case Kind::kLargeMu:
      for (Contact& c : list) c.mu = std::min(kMaxFriction, std::pow(10.0, 1 + 2 * unit(rng)));
      break;
    case Kind::kFrictionless:
      for (Contact& c : list) c.mu = 0;
      break;
    case Kind::kMixed:
      for (Contact& c : list) {
        if (unit(rng) < 0.4) c.mu = 0;
        c.pyramid_sides = 3 + static_cast<int>(unit(rng) * (sides - 2));
      }
      break;
    case Kind::kGrid:
      for (Contact& c : list) {
        for (int i = 0; i < 3; ++i) c.point[i] = std::round(c.point[i] * 2) / 2;
        const int axis = static_cast<int>(unit(rng) * 3);
        c.normal = (unit(rng) < 0.5 ? 1.0 : -1.0) * Vector3::Unit(axis);
      }
      break;
  }
  return ContactFormation(name, std::move(list));
}

// The compile campaign's distribution. The exact double description of generic cones grows
// steeply with the contacts (over a second at 8 contacts of 8 sides on this machine), so large
// formations are mostly of the cheap degenerate kinds and have few sides; see docs/results.md.
struct Draw {
  int contacts;
  int sides;
  Kind kind;
};

Draw DrawCompileCase(std::mt19937_64& rng) {
  // Weights of 1..12 contacts.
  static const std::discrete_distribution<int> kContacts{0, 1400, 1500, 1400, 1200, 1000, 900,
                                                         700, 600, 400, 350, 300, 250};
  std::discrete_distribution<int> contacts_distribution = kContacts;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Draw draw;
  draw.contacts = contacts_distribution(rng);
  // Side counts: the usual 8 and 4, odd ones, a 12-sided pyramid for small formations.
  static constexpr int kSmall[] = {3, 4, 5, 6, 8, 8, 12};
  static constexpr int kLarge[] = {3, 3, 4, 4, 5};
  draw.sides = draw.contacts <= 4   ? kSmall[static_cast<int>(unit(rng) * 7)]
               : draw.contacts <= 7 ? kSmall[static_cast<int>(unit(rng) * 5)]
                                    : kLarge[static_cast<int>(unit(rng) * 5)];
  // Half the large formations are degenerate kinds whose cones have few facets.
  if (draw.contacts >= 8 && unit(rng) < 0.6) {
    static constexpr Kind kCheap[] = {Kind::kCoplanar, Kind::kCollinear, Kind::kRepeated,
                                      Kind::kFrictionless, Kind::kGrid, Kind::kNearlyParallel};
    draw.kind = kCheap[static_cast<int>(unit(rng) * 6)];
  } else {
    draw.kind = static_cast<Kind>(static_cast<int>(unit(rng) * kKindCount));
  }
  return draw;
}

// ---------------------------------------------------------------------------------------------
// Campaign 1: the certified floating conversion against the exact double description.

using internal::RationalFaceRows;
using internal::RationalVector6;

// Whether every vector of `b` lies in the span of `a`, exactly (`a`'s null space annihilates it).
bool InSpan(const std::vector<RationalVector6>& a, const std::vector<RationalVector6>& b) {
  const std::vector<RationalVector6> complement = internal::NullSpace(a);
  for (const RationalVector6& v : b) {
    for (const RationalVector6& n : complement) {
      if (sgn(internal::Dot(v, n)) != 0) return false;
    }
  }
  return true;
}

// The rows as primitive integer vectors (each hyperplane's one representative), sorted.
std::vector<RationalVector6> Canonical(std::vector<RationalVector6> rows) {
  for (RationalVector6& row : rows) internal::MakePrimitive(row);
  std::sort(rows.begin(), rows.end());
  return rows;
}

// Why two exact face forms differ, or empty when they are the same cone: the same linear hull
// (equalities spanning the same space) and the same facets up to positive scaling.
std::string Difference(const RationalFaceRows& a, const RationalFaceRows& b) {
  std::ostringstream out;
  if (a.equalities.size() != b.equalities.size() || !InSpan(a.equalities, b.equalities)) {
    out << "equalities differ (" << a.equalities.size() << " against " << b.equalities.size() << ")";
    return out.str();
  }
  if (a.inequalities.size() != b.inequalities.size()) {
    out << a.inequalities.size() << " facets against " << b.inequalities.size();
    return out.str();
  }
  const std::vector<RationalVector6> ca = Canonical(a.inequalities);
  const std::vector<RationalVector6> cb = Canonical(b.inequalities);
  for (std::size_t i = 0; i < ca.size(); ++i) {
    if (ca[i] != cb[i]) {
      out << "facet sets differ (first at sorted row " << i << ")";
      return out.str();
    }
  }
  return {};
}

Tally RunCompile(const Options& options) {
  Tally tally;
  const Clock::time_point start = Clock::now();
  struct Bin {
    long long cases = 0, certified = 0;
    double certificate_seconds = 0;   // the certified route (its floating conversion included)
    double seconds = 0, max_seconds = 0;  // the exact double description
  };
  std::map<int, Bin> by_contacts;
  std::map<std::string, std::pair<long long, long long>> by_kind;  // cones, certified
  for (long long i = options.first; i < options.first + options.count; ++i) {
    if (Seconds(start) > options.budget_seconds) {
      tally.out_of_time = true;
      break;
    }
    std::mt19937_64 rng = CaseRng(options.seed, i);
    const Draw draw = DrawCompileCase(rng);
    const std::string name = "compile-" + std::to_string(options.seed) + "-" + std::to_string(i);
    const ContactFormation formation = MakeFormation(draw.kind, draw.contacts, draw.sides, rng, name);
    Clock::time_point case_start = Clock::now();
    double certificate_seconds = 0;
    bool certified = false;
    try {
      const std::optional<RationalFaceRows> by_certificate =
          internal::ExactFaceRows(formation, internal::ExactMethod::kCertifiedFloating);
      certificate_seconds = Seconds(case_start);
      case_start = Clock::now();
      const std::optional<RationalFaceRows> by_dd =
          internal::ExactFaceRows(formation, internal::ExactMethod::kDoubleDescription);
      // Without a certificate the default route is the exact double description itself.
      certified = by_certificate.has_value();
      const std::string difference = certified ? Difference(*by_certificate, *by_dd) : "";
      if (!difference.empty()) {
        ++tally.disagreements;
        std::cout << "DISAGREEMENT case " << i << " (" << KindName(draw.kind) << ", "
                  << draw.contacts << " contacts): " << difference << "\n";
        WriteCase(options, name + ".json", HypothesesJson(formation));
      }
    } catch (const std::exception& e) {
      ++tally.failures;
      std::cout << "FAILURE case " << i << " (" << KindName(draw.kind) << ", " << draw.contacts
                << " contacts): " << e.what() << "\n";
      WriteCase(options, name + ".json", HypothesesJson(formation));
    }
    const double seconds = Seconds(case_start);
    Bin& bin = by_contacts[draw.contacts];
    ++bin.cases;
    bin.certified += certified;
    bin.certificate_seconds += certificate_seconds;
    bin.seconds += seconds;
    bin.max_seconds = std::max(bin.max_seconds, seconds);
    ++by_kind[KindName(draw.kind)].first;
    by_kind[KindName(draw.kind)].second += certified;
    ++tally.cases;
    if (tally.cases % 500 == 0) {
      std::cout << "compile: " << tally.cases << " cones, " << tally.disagreements
                << " disagreements, " << tally.failures << " failures, " << std::fixed
                << std::setprecision(0) << Seconds(start) << " s" << std::defaultfloat << std::endl;
    }
  }
  std::cout << "contacts  cones  certified  certificate mean s  DD mean s  DD max s\n";
  for (const auto& [contacts, bin] : by_contacts) {
    std::cout << std::setw(8) << contacts << std::setw(7) << bin.cases << std::setw(11) << bin.certified
              << std::fixed << std::setprecision(4) << std::setw(20) << bin.certificate_seconds / bin.cases
              << std::setw(11) << bin.seconds / bin.cases << std::setw(10) << bin.max_seconds
              << std::defaultfloat << "\n";
  }
  std::cout << "kinds (cones/certified):";
  for (const auto& [kind, cases] : by_kind) std::cout << " " << kind << " " << cases.first << "/" << cases.second;
  std::cout << "\n";
  return tally;
}

// ---------------------------------------------------------------------------------------------
// Campaign 2: face-form membership against the LP.

// A compiled cone with the weight and tolerance its readings are tested in.
struct MembershipCone {
  ContactFormation formation;
  SpanForm span;
  FaceForm face;
  Wrench half_widths;
  double tolerance;
  WeightedHull hull;
  BatchedFaceForm batched;
};

MembershipCone Prepare(ContactFormation formation, const Wrench& half_widths, double tolerance) {
  SpanForm span = MakeSpanForm(formation);
  FaceForm face = ComputeFaceForm(formation);
  const Weight Q = half_widths.cwiseInverse().cwiseAbs2().asDiagonal();
  WeightedHull hull(span.generators, Q, face.dimension());
  BatchedFaceForm batched(face, hull, half_widths, tolerance);
  return MembershipCone{std::move(formation), std::move(span), std::move(face), half_widths,
                        tolerance, std::move(hull), std::move(batched)};
}

// The bundled examples' formations, then random ones (a fixed set, so that every run of the
// campaign tests the same cones): each with half widths and a tolerance of its own. A tolerance
// of 0 is given to full-dimensional cones only: in a lower-dimensional one, exact membership
// leaves every reading on the hull within rounding of the slab's edge.
std::vector<MembershipCone> MembershipCones(std::uint64_t seed) {
  std::vector<MembershipCone> cones;
  auto add = [&cones](const ContactFormation& formation, const Wrench& half_widths, double tolerance) {
    MembershipCone cone = Prepare(formation, half_widths, tolerance);
    if (tolerance > 0 || cone.face.dimension() == 6) cones.push_back(std::move(cone));
  };
  const Wrench paper_box = (Wrench() << 0.0445, 0.0445, 0.0445, 1.356, 1.356, 1.356).finished();
  for (const char* file : {"/examples/paper/hypotheses.json", "/examples/evaluation/peg-in-hole/hypotheses.json"}) {
    for (const ContactFormation& formation : LoadHypotheses(std::string(CFID_SOURCE_DIR) + file)) {
      for (double tolerance : {0.0, 1.0}) add(formation, paper_box, tolerance);
    }
  }
  std::mt19937_64 rng = CaseRng(seed, -1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 80; ++i) {
    const int contacts = 1 + i % 6;
    const Kind kind = static_cast<Kind>(i % kKindCount);
    const ContactFormation formation =
        MakeFormation(kind, contacts, contacts <= 3 ? 8 : 4, rng, "membership-" + std::to_string(i));
    Wrench half_widths;
    for (int k = 0; k < 6; ++k) half_widths[k] = std::pow(10.0, -2 + 2 * unit(rng));
    add(formation, half_widths, std::array{0.0, 0.5, 1.0, 3.0}[i % 4]);
  }
  return cones;
}

// A reading g (the cone is tested on -g) from one of three families: along a ray from inside the
// cone across its nearest facet, landing within a relative 1e-12..1e-1 of the crossing on either
// side; the same ray's point offset from the hull by a weighted distance near the tolerance; and
// a Gaussian wrench at the scale of the box.
Wrench SampleReading(const MembershipCone& cone, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gaussian;
  const int family = static_cast<int>(unit(rng) * 10);
  if (family == 9) {
    Wrench g;
    for (int k = 0; k < 6; ++k) g[k] = 10 * cone.half_widths[k] * gaussian(rng);
    return g;
  }
  const GeneratorMatrix& H = cone.span.generators;
  const double scale = 10 * cone.half_widths.maxCoeff();
  Eigen::VectorXd c(H.cols());
  for (Eigen::Index k = 0; k < H.cols(); ++k) c[k] = unit(rng) < 0.5 ? unit(rng) : 0.0;
  Wrench inside = H * c;
  if (inside.norm() == 0) inside = H.col(0);
  inside *= scale / inside.norm();
  const auto& basis = cone.hull.basis();
  Eigen::VectorXd xi(basis.cols());
  for (Eigen::Index k = 0; k < xi.size(); ++k) xi[k] = gaussian(rng);
  const Wrench direction = basis * xi;
  // The first facet the ray inside + t direction crosses.
  const RowMatrix& A = cone.face.inequalities();
  double crossing = std::numeric_limits<double>::infinity();
  for (Eigen::Index r = 0; r < A.rows(); ++r) {
    const double rate = A.row(r).dot(direction);
    if (rate > 0) crossing = std::min(crossing, -A.row(r).dot(inside) / rate);
  }
  Wrench w = inside;
  if (std::isfinite(crossing)) {
    const double offset = std::pow(10.0, -12 + 11 * unit(rng)) * (unit(rng) < 0.5 ? -1 : 1);
    w = inside + crossing * (1 + offset) * direction;
  }
  if (family >= 6 && cone.hull.complement().rows() > 0) {
    // Away from the hull, Q-orthogonally, by about the tolerance (or one box when it is 0).
    const RowMatrix& B = cone.hull.complement();
    Eigen::VectorXd eta(B.rows());
    for (Eigen::Index k = 0; k < eta.size(); ++k) eta[k] = gaussian(rng);
    // Rows of B are orthonormal in the whitened space: a change e with B e = eta, P e = 0.
    const Eigen::Matrix<double, 6, 6> complement_projector =
        Eigen::Matrix<double, 6, 6>::Identity() - cone.hull.projector();
    const Eigen::MatrixXd BQ = B * complement_projector;
    const Wrench e = complement_projector * BQ.completeOrthogonalDecomposition().solve(eta);
    const double target = (cone.tolerance > 0 ? cone.tolerance : 1.0) *
                          (1 + std::pow(10.0, -12 + 11 * unit(rng)) * (unit(rng) < 0.5 ? -1 : 1));
    const double length = (B * e).norm();
    if (length > 0) w += e * (target / length);
  }
  return -w;
}

Tally RunMembership(const Options& options) {
  // Identify's LP tolerance (lib/online/identify.cpp): 1e-9 of the reading's and the box's scale.
  constexpr double kLpRelativeTolerance = 1e-9;
  // Readings this close to the boundary (relative to the same scale) or to the tolerance slab's
  // edge are counted apart: the face form's 1e-9-box slack and the LP's tolerance may decide
  // them either way.
  constexpr double kMargin = 1e-7;
  Tally tally;
  const Clock::time_point start = Clock::now();
  const std::vector<MembershipCone> cones = MembershipCones(options.seed);
  std::cout << "membership: " << cones.size() << " cones compiled in " << std::fixed
            << std::setprecision(1) << Seconds(start) << " s" << std::defaultfloat << std::endl;
  long long band = 0, inside = 0;
  for (long long i = options.first; tally.cases < options.count; ++i) {
    if (Seconds(start) > options.budget_seconds) {
      tally.out_of_time = true;
      break;
    }
    std::mt19937_64 rng = CaseRng(options.seed, i);
    const MembershipCone& cone = cones[static_cast<std::size_t>(i) % cones.size()];
    const Wrench g = SampleReading(cone, rng);
    const Wrench projection = -cone.hull.Project(g);
    const double scale = g.cwiseAbs().maxCoeff() + cone.half_widths.maxCoeff();
    const double hull_distance = cone.hull.Distance(g);
    const double facet_violation =
        cone.face.inequalities().rows() > 0 ? (cone.face.inequalities() * projection).maxCoeff() : -scale;
    if (std::abs(facet_violation) <= kMargin * scale ||
        std::abs(hull_distance - cone.tolerance) <= kMargin * std::max(cone.tolerance, 1.0)) {
      ++band;
      continue;
    }
    // The reading, the cone's box and tolerance, and `verdict`, beside the cone's hypotheses file.
    auto record = [&](const std::string& verdict) {
      std::ostringstream text;
      text << "cone " << cone.formation.name() << " (hypotheses file beside this one)\nreading g";
      for (int k = 0; k < 6; ++k) text << " " << Number(g[k]);
      text << "\nhalf_widths";
      for (int k = 0; k < 6; ++k) text << " " << Number(cone.half_widths[k]);
      text << "\ntolerance " << Number(cone.tolerance) << "\n" << verdict << "\nfacet_violation "
           << Number(facet_violation) << " hull_distance " << Number(hull_distance) << "\n";
      std::cout << "wrench " << i << ": " << text.str();
      const std::string name = "membership-" + std::to_string(options.seed) + "-" + std::to_string(i);
      WriteCase(options, name + ".txt", text.str());
      WriteCase(options, name + ".json", HypothesesJson(cone.formation));
    };
    try {
      const bool by_face = cone.batched.Contains(g);
      const bool by_lp = hull_distance <= cone.tolerance &&
                         LpContains(cone.span, projection, kLpRelativeTolerance * scale);
      inside += by_face;
      if (by_face != by_lp) {
        ++tally.disagreements;
        record("DISAGREEMENT face " + std::to_string(by_face) + " lp " + std::to_string(by_lp));
      }
    } catch (const std::exception& e) {
      ++tally.failures;
      record(std::string("FAILURE ") + e.what());
    }
    ++tally.cases;
    if (tally.cases % 100000 == 0) {
      std::cout << "membership: " << tally.cases << " compared, " << band << " in the band, "
                << tally.disagreements << " disagreements, " << std::fixed << std::setprecision(0)
                << Seconds(start) << " s" << std::defaultfloat << std::endl;
    }
  }
  std::cout << "compared " << tally.cases << " (" << inside << " inside), " << band
            << " within the margin " << kMargin << " of the boundary, not compared\n";
  return tally;
}

// ---------------------------------------------------------------------------------------------
// Campaign 3: NNLS and the least distance against an enumeration of active sets.

using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
using LongVector = Eigen::Matrix<long double, Eigen::Dynamic, 1>;

// min ‖M c - b‖ over c >= 0, independently of NonNegativeLeastSquares: at the optimum the
// residual is b's projection onto the span of an independent set S of columns with positive
// coefficients, so the least residual over every S of at most rank(M) columns whose
// least-squares coefficients are non-negative is the optimum. Sets are tried by size, in long
// double; the first one whose residual satisfies the KKT conditions (every column's gradient
// `m . (b - M c) <= 0` to 1e-15 of |m| |b|) is optimal and ends the search.
struct EnumeratedSolution {
  long double residual = 0;          // ‖M c - b‖ at the optimum found
  long double coefficient_norm = 0;  // ‖c‖ there
};

EnumeratedSolution EnumeratedNnls(const LongMatrix& M, const LongVector& b) {
  const int n = static_cast<int>(M.cols());
  const int max_size = std::min<int>(n, static_cast<int>(M.rows()));
  Eigen::Matrix<long double, 1, Eigen::Dynamic> norms = M.colwise().norm();
  const long double b_norm = b.norm();
  EnumeratedSolution best{b_norm, 0};
  auto kkt = [&](const LongVector& r) {
    const LongVector gradient = M.transpose() * r;
    for (int j = 0; j < n; ++j) {
      if (gradient[j] > 1e-15L * norms[j] * b_norm) return false;
    }
    return true;
  };
  if (kkt(b)) return best;
  for (int size = 1; size <= max_size; ++size) {
    // Subsets of `size` columns in increasing bit order (Gosper's hack).
    for (unsigned mask = (1u << size) - 1; mask < (1u << n);) {
      LongMatrix Ms(M.rows(), size);
      for (int j = 0, k = 0; j < n; ++j) {
        if (mask & (1u << j)) Ms.col(k++) = M.col(j);
      }
      const Eigen::ColPivHouseholderQR<LongMatrix> qr(Ms);
      if (qr.rank() == size) {
        const LongVector c = qr.solve(b);
        if (c.minCoeff() >= 0) {
          const LongVector r = b - Ms * c;
          if (r.norm() < best.residual) best = {r.norm(), c.norm()};
          if (kkt(r)) return {r.norm(), c.norm()};
        }
      }
      const unsigned lowest = mask & -mask;
      const unsigned ripple = mask + lowest;
      mask = (((ripple ^ mask) >> 2) / lowest) | ripple;
    }
  }
  return best;
}

// The normwise backward error of c as a solution of min ‖M c - b‖ over c >= 0 (in long double,
// relative to ‖M‖_F or to ‖b‖): how far the nearest problem of which c is the exact optimum lies
// from this one, by the smaller of two perturbations that each make c optimal. With
// r = b - M c and v the KKT violations of M^T r (every entry on c's support, the positive ones
// off it), M' = M - r v^T / ‖r‖² has M'^T r = M^T r - v, zero on the support and non-positive
// off it, and b - M' c = (1 + v^T c / ‖r‖²) r is parallel to r: so c meets the KKT conditions of
// (M', b) exactly, at ‖M' - M‖_F = ‖v‖ / ‖r‖. Or b' = M c, at ‖b' - b‖ = ‖r‖, whose residual is
// zero. So cfid's residual exceeds the optimum, at c*, by at most
// ε ‖M‖_F (‖c‖ + ‖c*‖) with ε the backward error (the M' branch; the b' branch bounds it by
// ε ‖b‖): a difference far beyond ε needs coefficients far larger than ‖b‖ / ‖M‖_F, the mark
// of columns dependent up to rounding, where both solutions are right to the data's precision.
long double NnlsBackwardError(const LongMatrix& M, const LongVector& b, const LongVector& c) {
  if (c.size() > 0 && c.minCoeff() < 0) return std::numeric_limits<long double>::infinity();
  const LongVector r = b - M * c;
  const long double r_norm = r.norm();
  const long double b_norm = b.norm();
  long double error = b_norm > 0 ? r_norm / b_norm : (r_norm > 0 ? 1.0L : 0.0L);
  const long double m_norm = M.norm();
  if (r_norm > 0 && m_norm > 0) {
    LongVector v = M.transpose() * r;
    for (Eigen::Index j = 0; j < v.size(); ++j) {
      if (c[j] == 0) v[j] = std::max(v[j], 0.0L);
    }
    if (1 + v.dot(c) / (r_norm * r_norm) > 0) error = std::min(error, v.norm() / (r_norm * m_norm));
  }
  return error;
}

// A random NNLS problem of at most kMaxRows rows and 12 columns, of one of several kinds.
struct NnlsProblem {
  Eigen::MatrixXd M;
  Eigen::VectorXd b;
  const char* kind;
};

NnlsProblem DrawNnls(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gaussian;
  const int rows = 1 + static_cast<int>(unit(rng) * NonNegativeLeastSquares::kMaxRows);
  const int columns = 1 + static_cast<int>(unit(rng) * 12);
  NnlsProblem p{Eigen::MatrixXd(rows, columns), Eigen::VectorXd(rows), ""};
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < columns; ++j) p.M(i, j) = gaussian(rng);
    p.b[i] = gaussian(rng);
  }
  switch (static_cast<int>(unit(rng) * 6)) {
    case 0:
      p.kind = "gaussian";
      break;
    case 1: {  // b in the cone (optimum 0) or on its boundary
      p.kind = "inside";
      Eigen::VectorXd c(columns);
      for (int j = 0; j < columns; ++j) c[j] = unit(rng) < 0.5 ? unit(rng) : 0.0;
      p.b = p.M * c;
      break;
    }
    case 2: {  // columns spanning fewer dimensions than the rows
      p.kind = "rank-deficient";
      const int rank = 1 + static_cast<int>(unit(rng) * rows);
      Eigen::MatrixXd U(rows, rank), V(rank, columns);
      for (int i = 0; i < rows; ++i) for (int k = 0; k < rank; ++k) U(i, k) = gaussian(rng);
      for (int k = 0; k < rank; ++k) for (int j = 0; j < columns; ++j) V(k, j) = gaussian(rng);
      p.M = U * V;
      break;
    }
    case 3:  // repeated columns, positively scaled
      p.kind = "repeated-columns";
      for (int j = 1; j < columns; ++j) {
        if (unit(rng) < 0.5) p.M.col(j) = (0.1 + 10 * unit(rng)) * p.M.col(static_cast<int>(unit(rng) * j));
      }
      break;
    case 4:  // column norms over eight orders of magnitude
      p.kind = "scaled-columns";
      for (int j = 0; j < columns; ++j) p.M.col(j) *= std::pow(10.0, -4 + 8 * unit(rng));
      break;
    default:  // nearly parallel columns
      p.kind = "nearly-parallel";
      for (int j = 1; j < columns; ++j) {
        p.M.col(j) = p.M.col(0) + std::pow(10.0, -8 + 6 * unit(rng)) * p.M.col(j);
      }
      break;
  }
  return p;
}

// A random symmetric positive definite weight: diag(1/δ²) for random half widths, sometimes
// rotated by a random orthogonal matrix.
Weight RandomWeight(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gaussian;
  Wrench inverse_squares;
  for (int k = 0; k < 6; ++k) inverse_squares[k] = std::pow(10.0, -2 + 4 * unit(rng));
  Weight Q = inverse_squares.asDiagonal();
  if (unit(rng) < 0.5) {
    Weight G;
    for (int i = 0; i < 6; ++i) for (int j = 0; j < 6; ++j) G(i, j) = gaussian(rng);
    const Weight R = Eigen::HouseholderQR<Weight>(G).householderQ();
    Q = R * Q * R.transpose();
    Q = (Q + Q.transpose()).eval() / 2;
  }
  return Q;
}

Tally RunNnls(const Options& options) {
  // Both solutions are residual norms of least-squares problems on at most 8 independent columns,
  // computed backward stably (Householder QR; in long double for the enumeration). The distance
  // to a closed convex cone is 1-Lipschitz in b, and a backward error of u |M| moves it by about
  // u |b| times the condition of the active columns. 1e-9 of |b| admits conditions up to ~1e6,
  // which the random problems reach only in their nearly parallel kind (reported separately by
  // the largest error seen).
  constexpr double kRelativeTolerance = 1e-9;
  // Where the two optima differ by more, cfid's NNLS solution is judged by its backward error:
  // within a few hundred units of double's rounding of the data, it is the exact optimum of a
  // problem the data cannot tell from this one; the case is reported apart as "ill-conditioned"
  // only if the difference is also within what that backward error allows (NnlsBackwardError's
  // bound, from both solutions' coefficients) and cfid's residual is not below the enumeration's,
  // else it is a disagreement.
  constexpr long double kBackwardTolerance = 1e-13L;
  Tally tally;
  const Clock::time_point start = Clock::now();
  NonNegativeLeastSquares nnls(64);
  DistanceWorkspace workspace(64, 512);
  std::map<std::string, double> worst;  // the largest relative difference, per kind
  double worst_gradient = 0, worst_complementarity = 0;
  std::map<std::string, double> worst_backward;  // NonNegativeLeastSquares's, per kind
  long long not_converged = 0, ill_conditioned = 0;
  for (long long i = options.first; i < options.first + options.count; ++i) {
    if (Seconds(start) > options.budget_seconds) {
      tally.out_of_time = true;
      break;
    }
    std::mt19937_64 rng = CaseRng(options.seed, i);
    std::string kind;
    std::ostringstream failure;  // what disagrees, or empty
    std::ostringstream data;     // the problem, to make a test of
    data << std::setprecision(17);
    try {
      if (i % 4 != 3) {
        const NnlsProblem p = DrawNnls(rng);
        kind = p.kind;
        data << "M\n" << p.M << "\nb\n" << p.b.transpose() << "\n";
        nnls.compute(p.M, p.b);
        const EnumeratedSolution enumerated = EnumeratedNnls(p.M.cast<long double>(), p.b.cast<long double>());
        const long double exact = enumerated.residual;
        const double b_norm = std::max(p.b.norm(), 1e-300);
        const double difference = std::abs(nnls.residual_norm() - static_cast<double>(exact)) / b_norm;
        worst[kind] = std::max(worst[kind], difference);
        not_converged += nnls.info() != SolverInfo::kSuccess;
        // KKT residuals of cfid's solution: the gradient M^T (b - M c) <= 0 per unit column, and
        // c_j times it zero.
        const Eigen::VectorXd gradient = -(p.M.transpose() * nnls.residual());
        for (Eigen::Index j = 0; j < p.M.cols(); ++j) {
          const double column = p.M.col(j).norm();
          if (column == 0) continue;
          worst_gradient = std::max(worst_gradient, gradient[j] / (column * b_norm));
          worst_complementarity =
              std::max(worst_complementarity, std::abs(nnls.solution()[j] * gradient[j]) / (b_norm * b_norm));
        }
        const long double backward =
            NnlsBackwardError(p.M.cast<long double>(), p.b.cast<long double>(), nnls.solution().cast<long double>());
        worst_backward[kind] = std::max(worst_backward[kind], static_cast<double>(backward));
        // The forward difference that backward error allows (NnlsBackwardError), relative to |b|.
        const long double allowed =
            backward * std::max<long double>(p.M.norm() * (nnls.solution().norm() + enumerated.coefficient_norm),
                                             p.b.norm()) / b_norm;
        if (difference > kRelativeTolerance) {
          if (backward <= kBackwardTolerance && nnls.residual_norm() >= exact && difference <= allowed + kRelativeTolerance) {
            ++ill_conditioned;
            std::cout << "ILL-CONDITIONED problem " << i << " (" << kind << "): residual "
                      << Number(nnls.residual_norm()) << " against " << Number(static_cast<double>(exact))
                      << ", cfid's backward error " << Number(static_cast<double>(backward))
                      << " allows a difference of " << Number(static_cast<double>(allowed))
                      << " (the enumeration's |c| " << Number(static_cast<double>(enumerated.coefficient_norm))
                      << ")\n";
            WriteCase(options, "nnls-" + std::to_string(options.seed) + "-" + std::to_string(i) + "-ill.txt",
                      data.str());
          } else {
            failure << "residual " << Number(nnls.residual_norm()) << " against "
                    << Number(static_cast<double>(exact)) << ", backward error "
                    << Number(static_cast<double>(backward));
          }
        }
      } else {
        // The least distance to a small formation's cone in a random weight, by the generator
        // form (NNLS) and by the face form (LDP), against the enumeration on L^T H.
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        const Kind cone_kind = static_cast<Kind>(static_cast<int>(unit(rng) * kKindCount));
        const int contacts = 1 + static_cast<int>(unit(rng) * 3);
        const int sides = contacts == 1 ? 3 + static_cast<int>(unit(rng) * 6) : contacts == 2 ? 3 + static_cast<int>(unit(rng) * 4) : 3 + static_cast<int>(unit(rng) * 2);
        const ContactFormation formation = MakeFormation(cone_kind, contacts, sides, rng, "distance-" + std::to_string(i));
        kind = std::string("distance-") + KindName(cone_kind);
        const SpanForm span = MakeSpanForm(formation);
        const FaceForm face = ComputeFaceForm(formation);
        const Weight Q = RandomWeight(rng);
        const WeightedCone cone(span, &face, Q);
        std::normal_distribution<double> gaussian;
        Wrench g;
        for (int k = 0; k < 6; ++k) g[k] = gaussian(rng) / std::sqrt(Q(k, k));
        data << "formation\n" << HypothesesJson(formation) << "Q\n" << Q << "\ng " << g.transpose() << "\n";
        const double by_generators = cone.Distance(g, workspace);
        const std::optional<double> by_face = cone.FaceDistance(g, nullptr, workspace);
        // d = min ‖L^T (g + H c)‖: b = -L^T g, M = L^T H, in long double from Q itself.
        const Eigen::Matrix<long double, 6, 6> Ql = Q.cast<long double>();
        const Eigen::Matrix<long double, 6, 6> Lt = Eigen::LLT<Eigen::Matrix<long double, 6, 6>>(Ql).matrixU();
        const LongMatrix M = Lt * span.generators.cast<long double>();
        const LongVector b = -(Lt * g.cast<long double>());
        const double exact = static_cast<double>(EnumeratedNnls(M, b).residual);
        const double scale = std::max(static_cast<double>(b.norm()), 1e-300);
        const double difference =
            std::max(std::abs(by_generators - exact), by_face ? std::abs(*by_face - exact) : 0.0) / scale;
        worst[kind] = std::max(worst[kind], difference);
        if (!by_face.has_value()) failure << "FaceDistance found no solution ";
        if (difference > kRelativeTolerance) {
          failure << "Distance " << Number(by_generators) << ", FaceDistance "
                  << Number(by_face.value_or(-1)) << " against " << Number(exact);
        }
      }
    } catch (const std::exception& e) {
      ++tally.failures;
      std::cout << "FAILURE problem " << i << " (" << kind << "): " << e.what() << "\n";
      WriteCase(options, "nnls-" + std::to_string(options.seed) + "-" + std::to_string(i) + ".txt", data.str());
    }
    if (!failure.str().empty()) {
      ++tally.disagreements;
      std::cout << "DISAGREEMENT problem " << i << " (" << kind << "): " << failure.str() << "\n";
      WriteCase(options, "nnls-" + std::to_string(options.seed) + "-" + std::to_string(i) + ".txt",
                data.str() + failure.str() + "\n");
    }
    ++tally.cases;
    if (tally.cases % 10000 == 0) {
      std::cout << "nnls: " << tally.cases << " problems, " << tally.disagreements << " disagreements, "
                << std::fixed << std::setprecision(0) << Seconds(start) << " s" << std::defaultfloat
                << std::endl;
    }
  }
  std::cout << "largest relative difference per kind:";
  for (const auto& [kind, difference] : worst) std::cout << " " << kind << " " << difference;
  std::cout << "\nlargest KKT residuals of NonNegativeLeastSquares (relative): gradient "
            << worst_gradient << ", complementarity " << worst_complementarity << "; " << not_converged
            << " not converged; "
            << ill_conditioned << " ill-conditioned (optima apart by no more than cfid's backward error, within "
            << static_cast<double>(kBackwardTolerance) << ")\nlargest backward error of NonNegativeLeastSquares per kind:";
  for (const auto& [kind, error] : worst_backward) std::cout << " " << kind << " " << error;
  std::cout << "\n";
  return tally;
}

// ---------------------------------------------------------------------------------------------

int Usage() {
  std::cerr << "usage: cfid_agreement compile|membership|nnls [--count N] [--seed S] [--first I]"
               " [--budget SECONDS] [--out DIR]\n";
  return 2;
}

int Main(int argc, char** argv) {
  if (argc < 2) return Usage();
  Options options;
  options.campaign = argv[1];
  const std::map<std::string, long long> default_counts = {
      {"compile", 10000}, {"membership", 1000000}, {"nnls", 100000}};
  if (default_counts.count(options.campaign) == 0) return Usage();
  options.count = default_counts.at(options.campaign);
  for (int a = 2; a < argc; a += 2) {
    const std::string flag = argv[a];
    if (a + 1 >= argc) return Usage();
    const std::string value = argv[a + 1];
    if (flag == "--count") {
      options.count = std::stoll(value);
    } else if (flag == "--seed") {
      options.seed = std::stoull(value);
    } else if (flag == "--first") {
      options.first = std::stoll(value);
    } else if (flag == "--budget") {
      options.budget_seconds = std::stod(value);
    } else if (flag == "--out") {
      options.out_dir = value;
    } else {
      return Usage();
    }
  }
  const Clock::time_point start = Clock::now();
  const Tally tally = options.campaign == "compile"      ? RunCompile(options)
                      : options.campaign == "membership" ? RunMembership(options)
                                                         : RunNnls(options);
  std::cout << options.campaign << ": " << tally.cases << " cases, " << tally.disagreements
            << " disagreements, " << tally.failures << " failures, " << std::fixed
            << std::setprecision(1) << Seconds(start) << " s"
            << (tally.out_of_time ? " (time budget reached before the count)" : "") << std::endl;
  if (tally.disagreements > 0 || tally.failures > 0) return 1;
  return tally.out_of_time ? 3 : 0;
}

}  // namespace
}  // namespace cfid::agreement

int main(int argc, char** argv) {
  try {
    return cfid::agreement::Main(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "cfid_agreement: error: " << e.what() << "\n";
    return 2;
  }
}
