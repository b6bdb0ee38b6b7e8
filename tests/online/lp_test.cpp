// Cone membership by LP (the Farkas form of eqs. 51–53), checked on cones with known answers.

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/model/cone.hpp"
#include "cfid/model/error_box.hpp"
#include "cfid/offline/double_description.hpp"
#include "cfid/online/lp.hpp"
#include "cfid/online/membership.hpp"

namespace cfid {
namespace {

constexpr double kTolerance = 1e-9;

ContactFormation PaperVertexFace(double mu) {
  Contact c;
  c.point = Vector3(1.25, -4.12, -5);
  c.normal = Vector3::UnitZ();
  c.mu = mu;
  c.pyramid_sides = 8;
  return ContactFormation("vertex-face", {c});
}

Wrench ForceAt(const Vector3& r, const Vector3& f) {
  Wrench w;
  w << f, r.cross(f);
  return w;
}

TEST(LpTest, ForceInsideThePyramidIsContained) {
  const SpanForm span = MakeSpanForm(PaperVertexFace(0.3));
  const Vector3 r(1.25, -4.12, -5);
  EXPECT_LE(LpSeparation(span, ForceAt(r, Vector3(0.1, -0.2, 1.0))), kTolerance);
  EXPECT_TRUE(LpContains(span, ForceAt(r, Vector3(0, 0, 17.2)), kTolerance));
}

TEST(LpTest, ForceOutsideTheFrictionPyramidIsSeparated) {
  const SpanForm span = MakeSpanForm(PaperVertexFace(0.3));
  const Vector3 r(1.25, -4.12, -5);
  // Tangential 0.5 > mu = 0.3 at unit normal force.
  const Wrench w = ForceAt(r, Vector3(0.5, 0, 1.0));
  EXPECT_GT(LpSeparation(span, w), 0.1);
  EXPECT_FALSE(LpContains(span, w, kTolerance));
}

TEST(LpTest, WrenchOutsideTheLinearHullIsSeparated) {
  // A force through another point: not a single contact force at r.
  const SpanForm span = MakeSpanForm(PaperVertexFace(0.3));
  EXPECT_FALSE(LpContains(span, ForceAt(Vector3(0, 0, -5), Vector3(0, 0, 1)), kTolerance));
  // A pull.
  EXPECT_FALSE(LpContains(span, ForceAt(Vector3(1.25, -4.12, -5), Vector3(0, 0, -1)), kTolerance));
}

TEST(LpTest, SeparationBoundsTheFaceFormViolationFromAbove) {
  const ContactFormation formation = PaperVertexFace(0.3);
  const SpanForm span = MakeSpanForm(formation);
  const FaceForm face = ComputeFaceForm(formation);
  for (const Wrench& w : {ForceAt(Vector3(1.25, -4.12, -5), Vector3(0.5, 0.1, 1.0)),
                          ForceAt(Vector3(0, 0, -5), Vector3(0, 0, 1)),
                          (Wrench() << 0, 0, 0, 1, 0, 0).finished()}) {
    EXPECT_GE(LpSeparation(span, w), face.Violation(w) - kTolerance);
  }
}

TEST(LpTest, FrictionlessRayContainsOnlyItsDirection) {
  const SpanForm span = MakeSpanForm(PaperVertexFace(0.0));
  const Wrench h = span.generators.col(0);
  EXPECT_TRUE(LpContains(span, 3.0 * h, kTolerance));
  EXPECT_FALSE(LpContains(span, -h, kTolerance));
  EXPECT_FALSE(LpContains(span, h + 0.01 * Wrench::Unit(0), kTolerance));
}

// The separation is positively homogeneous in w, whatever its units: cddlib's absolute zero of
// 1e-7 once swallowed the objective of a small wrench, and the LP took a wrench of norm 1e-8 that
// is 7.7e-8 outside a frictionless ray for inside (found by the membership agreement campaign).
TEST(LpTest, SeparationScalesWithTheWrenchDownToTinyUnits) {
  const SpanForm ray = MakeSpanForm(PaperVertexFace(0.0));
  const SpanForm pyramid = MakeSpanForm(PaperVertexFace(0.3));
  const Vector3 r(1.25, -4.12, -5);
  for (const auto& [span, w] : {std::pair{&ray, ForceAt(r, Vector3(0.1, 0, 1))},
                                std::pair{&pyramid, ForceAt(r, Vector3(0.5, 0, 1))},
                                std::pair{&pyramid, ForceAt(Vector3(0, 0, -5), Vector3(0, 0, 1))}}) {
    const double unit = LpSeparation(*span, w);
    ASSERT_GT(unit, 0.01);
    for (double scale : {1e-3, 1e-8, 1e-12, 1e6}) {
      EXPECT_NEAR(LpSeparation(*span, scale * w), scale * unit, 1e-9 * scale * unit) << scale;
    }
  }
  EXPECT_EQ(LpSeparation(pyramid, Wrench::Zero()), 0.0);
}

// The same for the box test, homogeneous in the reading and the box together.
TEST(LpTest, BoxSeparationScalesWithTheReadingAndTheBox) {
  const SpanForm span = MakeSpanForm(PaperVertexFace(0.3));
  const Wrench g = -ForceAt(Vector3(0, 0, -5), Vector3(0.2, 0, 1));
  const Wrench half_widths = Wrench::Constant(0.01);
  const double unit = LpBoxSeparation(span, ErrorBox::FromCBounds(half_widths), g);
  ASSERT_GT(unit, 0.01);
  for (double scale : {1e-8, 1e-12, 1e6}) {
    EXPECT_NEAR(LpBoxSeparation(span, ErrorBox::FromCBounds(scale * half_widths), scale * g),
                scale * unit, 1e-9 * scale * unit)
        << scale;
  }
}

// Two contacts with mu about 4e-6: each pyramid's edges are nearly parallel, and cddlib's double
// precision simplex broke down on this wrench (status 3, "dual inconsistent", though the problem
// is bounded and feasible), 1.1e-6 outside the cone (found by the membership agreement
// campaign). The same LP in rationals answers.
TEST(LpTest, NearlyParallelGeneratorsAreSolvedWhenTheFloatingSimplexBreaksDown) {
  Contact a;
  a.point = Vector3(1.1143348067738812, 4.7160124923221547, -2.6199489127002811);
  a.normal = Vector3(-0.082612387511290269, -0.79373333514641609, 0.60262972554217042);
  a.mu = 3.5929840591020048e-06;
  Contact b;
  b.point = Vector3(-1.2602884814424875, -3.4354414365130728, 3.7356995744443888);
  b.normal = Vector3(0.2210537640299346, 0.69334644616186247, 0.6858614575866715);
  b.mu = 4.1359821891644179e-06;
  const ContactFormation formation("tiny-mu", {a, b});
  const SpanForm span = MakeSpanForm(formation);
  const FaceForm face = ComputeFaceForm(formation);
  const Wrench g = (Wrench() << -0.14981144767221771, 0.57055015762090566, -2.1365583452962871,
                    5.4662683789635631, -1.4891794833520224, 1.1238724347901072).finished();
  const Wrench half_widths = (Wrench() << 0.2173404602236387, 0.16341869846360088, 0.22748677570283687,
                              0.61865595923365646, 0.07171027438114945, 0.034907317056429681).finished();
  const Weight Q = half_widths.cwiseInverse().cwiseAbs2().asDiagonal();
  const Wrench w = -WeightedHull(span.generators, Q, face.dimension()).Project(g);
  ASSERT_GT(face.Violation(w), 1e-6);
  EXPECT_GE(LpSeparation(span, w), face.Violation(w) - kTolerance);
}

// The membership campaign's reading 2,341,637 (bench/agreement.cpp, seed 1): on two pyramids of
// mu ~ 5e-6 cddlib's double simplex ended "optimal" at a y that misses a generator's row by
// 1.6e-9, with a separation of 6e-9 that is only that miss; the reading is 7.5e-7 inside the
// exact face form's facet. Such a solution is solved again in rationals.
TEST(LpTest, ASolutionThatMissesARowIsSolvedAgainExactly) {
  Contact a;
  a.point = Vector3(-4.4997206460573, 2.8323533694217451, 3.4598492758140456);
  a.normal = Vector3(-0.39925011325804877, -0.2689397852831501, 0.87651054697321718);
  a.mu = 4.7022944369444515e-06;
  Contact b;
  b.point = Vector3(3.183765042274028, -1.3634581563621195, -2.2291016053254262);
  b.normal = Vector3(0.36513003226658253, 0.70564014097436567, 0.60724957882462272);
  b.mu = 4.479221377329845e-06;
  const ContactFormation formation("tiny-mu-inside", {a, b});
  const SpanForm span = MakeSpanForm(formation);
  const FaceForm face = ComputeFaceForm(formation);
  const Wrench g = (Wrench() << -0.099678035476977039, -0.60375380682042601, -1.3644077471938159,
                    -3.5148543165086528, 1.4559396526729074, -4.944909042575703).finished();
  const Wrench half_widths = (Wrench() << 0.19738500750205165, 0.04316518238576416, 0.18444371643007945,
                              0.051395425936031511, 0.63865148792314752, 0.19326043093084727).finished();
  const Weight Q = half_widths.cwiseInverse().cwiseAbs2().asDiagonal();
  const Wrench w = -WeightedHull(span.generators, Q, face.dimension()).Project(g);
  const double scale = g.cwiseAbs().maxCoeff() + half_widths.maxCoeff();
  ASSERT_LT((face.inequalities() * w).maxCoeff(), -1e-7 * scale);
  EXPECT_LE(LpSeparation(span, w), 1e-9 * scale);
}

TEST(LpTest, RejectsNonFiniteWrench) {
  const SpanForm span = MakeSpanForm(PaperVertexFace(0.3));
  Wrench w = Wrench::Zero();
  w[2] = std::nan("");
  EXPECT_THROW((void)LpSeparation(span, w), Error);
}

}  // namespace
}  // namespace cfid
