// The hypothesis phase (docs/hypothesis.md): a box on a plane at its exact pose touches face to
// face and nothing else; small tilts give the edge-face and vertex-face formations; a tilted peg
// across a hole's rim gives edge-edge contacts; every contact's normal follows SPEC §2's rule for
// its type and separates W from E; no formation interpenetrates; the bundled block-on-plate scene
// gives the hypotheses of examples/paper/; duplicates across orientations are dropped.

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/io/hypotheses.hpp"
#include "cfid/io/scene.hpp"
#include "cfid/offline/hypothesize.hpp"

namespace cfid {
namespace {

const std::string kScenes = std::string(CFID_SOURCE_DIR) + "/examples/scenes/";

// The paper's peg, 2.5 x 8.24 x 10 with its centre of gravity in the middle, standing on a large
// plate whose top is z = 0.
Scene BlockOnPlate(const Vector3& rotation_bound, const Vector3& translation_bound) {
  Scene scene(ConvexPolyhedron::Box(Vector3(-1.25, -4.12, -5), Vector3(1.25, 4.12, 5)));
  scene.environment.push_back({"plate", ConvexPolyhedron::Box(Vector3(-20, -20, -1), Vector3(20, 20, 0))});
  scene.nominal.translation = Vector3(0, 0, 5);
  scene.uncertainty.rotation = rotation_bound;
  scene.uncertainty.translation = translation_bound;
  scene.mu = 0.3;
  return scene;
}

std::set<int> ObjectVertices(const GeneratedFormation& g) {
  std::set<int> vertices;
  for (const ContactFeatures& f : g.features) {
    EXPECT_EQ(f.object.kind, Feature::Kind::kVertex);
    vertices.insert(f.object.index);
  }
  return vertices;
}

TEST(Hypothesize, BoxOnPlaneAtExactPoseIsFaceFaceOnly) {
  const HypothesisSet set = Hypothesize(BlockOnPlate(Vector3::Zero(), Vector3::Zero()));
  EXPECT_EQ(set.orientations, 1);
  ASSERT_EQ(set.formations.size(), 1u);
  const GeneratedFormation& g = set.formations[0];
  EXPECT_EQ(g.formation.name(), "W.v0~plate.f5+W.v1~plate.f5+W.v2~plate.f5+W.v3~plate.f5@o0");
  ASSERT_EQ(g.formation.contacts().size(), 4u);
  for (const Contact& c : g.formation.contacts()) {
    EXPECT_EQ(c.type, ContactType::kB);
    EXPECT_EQ(c.normal, Vector3::UnitZ());
    EXPECT_EQ(c.point.z(), -5);
    EXPECT_EQ(std::abs(c.point.x()), 1.25);
    EXPECT_EQ(std::abs(c.point.y()), 4.12);
    EXPECT_EQ(c.mu, 0.3);
  }
  EXPECT_EQ(ObjectVertices(g), (std::set<int>{0, 1, 2, 3}));
  EXPECT_EQ(g.pose.pose.translation, Vector3(0, 0, 5));
}

TEST(Hypothesize, SmallTiltsGiveEdgeFaceAndVertexFace) {
  const HypothesisSet set = Hypothesize(BlockOnPlate(Vector3(0.01, 0.01, 0), Vector3(0.5, 0.5, 0.1)));
  EXPECT_EQ(set.orientations, 9);
  ASSERT_EQ(set.formations.size(), 9u);
  std::set<std::set<int>> edges, vertices;
  for (const GeneratedFormation& g : set.formations) {
    const std::set<int> touching = ObjectVertices(g);
    const int tilted_axes = static_cast<int>((g.pose.rotation_offset.array() != 0).count());
    switch (touching.size()) {
      case 4:
        EXPECT_EQ(tilted_axes, 0) << g.formation.name();
        break;
      case 2: {
        EXPECT_EQ(tilted_axes, 1) << g.formation.name();
        // The two vertices span an edge of the bottom face -z (face 4): they differ in one bit.
        const int a = *touching.begin(), b = *touching.rbegin();
        EXPECT_TRUE(b < 4 && ((a ^ b) == 1 || (a ^ b) == 2)) << g.formation.name();
        edges.insert(touching);
        break;
      }
      case 1:
        EXPECT_EQ(tilted_axes, 2) << g.formation.name();
        EXPECT_LT(*touching.begin(), 4);
        vertices.insert(touching);
        break;
      default:
        ADD_FAILURE() << g.formation.name();
    }
  }
  EXPECT_EQ(edges.size(), 4u);
  EXPECT_EQ(vertices.size(), 4u);
  // The tilt about x lowers the edge on the side the rotation turns down.
  for (const GeneratedFormation& g : set.formations) {
    for (const Contact& c : g.formation.contacts()) {
      const Vector3 body = g.pose.pose.rotation.transpose() * c.point;
      EXPECT_NEAR(body.z(), -5, 1e-12) << g.formation.name();
    }
  }
}

// The bundled scene gives examples/paper/hypotheses.json, up to the tilt's movement of the points
// (at most the tilt's size, 0.01 rad on each of two axes, times their distance from C, 6.6).
TEST(Hypothesize, BlockOnPlateSceneGivesThePaperHypotheses) {
  const HypothesisSet set = Hypothesize(LoadScene(kScenes + "block-on-plate.json"));
  const std::vector<ContactFormation> paper =
      LoadHypotheses(std::string(CFID_SOURCE_DIR) + "/examples/paper/hypotheses.json");
  ASSERT_EQ(set.formations.size(), paper.size());
  std::set<std::string> matched;
  for (const ContactFormation& p : paper) {
    int matches = 0;
    for (const GeneratedFormation& g : set.formations) {
      const std::vector<Contact>& gc = g.formation.contacts();
      if (gc.size() != p.contacts().size()) continue;
      const bool same = std::all_of(p.contacts().begin(), p.contacts().end(), [&](const Contact& c) {
        return std::any_of(gc.begin(), gc.end(), [&](const Contact& d) {
          return (c.point - d.point).norm() < 0.1 && c.normal == d.normal && c.type == d.type;
        });
      });
      if (same) {
        ++matches;
        matched.insert(g.formation.name());
      }
    }
    EXPECT_EQ(matches, 1) << p.name();
  }
  EXPECT_EQ(matched.size(), paper.size());
}

// A peg tilted across the rim of a hole (rotated 0.2 rad about x after 0.3 about y) meets it edge
// to edge.
Scene TiltedPegAcrossRim() {
  Scene scene = LoadScene(kScenes + "peg-in-hole.json");
  const Matrix3 tilt = EulerXyz(Vector3(0.2, 0.3, 0));
  scene.nominal.rotation = tilt;
  scene.nominal.translation = Vector3(2.1, 0, 7);
  scene.uncertainty.translation = Vector3(1, 1, 1);
  scene.uncertainty.rotation = Vector3::Zero();
  return scene;
}

bool AxisAligned(const Vector3& n) { return (n.cwiseAbs().array() > 1e-9).count() == 1; }

TEST(Hypothesize, TiltedPegAcrossRimTouchesEdgeToEdge) {
  const Scene scene = TiltedPegAcrossRim();
  const HypothesisSet set = Hypothesize(scene);
  int edge_edge_only = 0;
  for (const GeneratedFormation& g : set.formations) {
    const std::vector<Contact>& contacts = g.formation.contacts();
    const bool all_c = std::all_of(contacts.begin(), contacts.end(),
                                   [](const Contact& c) { return c.type == ContactType::kC; });
    if (contacts.size() == 1 && all_c) {
      ++edge_edge_only;
      // Neither a face of E (axis-aligned boxes) nor of W gives this normal.
      EXPECT_FALSE(AxisAligned(contacts[0].normal)) << g.formation.name();
      for (const PolyhedronFace& face : scene.object.faces()) {
        EXPECT_GT((contacts[0].normal + g.pose.pose.rotation * face.normal).norm(), 1e-6) << g.formation.name();
      }
    }
  }
  EXPECT_GE(edge_edge_only, 1);
}

// SPEC §2: B has the outward normal of E's face, A minus the outward normal of W's face, C is
// perpendicular to both edges; every normal points from E into W: the plane through the contact
// has W on its positive side and the touched part on its negative side.
void ExpectSpecNormals(const Scene& scene, const HypothesisSet& set) {
  const double tol = 1e-9;
  for (const GeneratedFormation& g : set.formations) {
    const Matrix3& r = g.pose.pose.rotation;
    // C's origin in the world.
    const Vector3 origin = r * scene.center_of_gravity + g.pose.pose.translation;
    ASSERT_EQ(g.features.size(), g.formation.contacts().size());
    for (std::size_t j = 0; j < g.features.size(); ++j) {
      const Contact& c = g.formation.contacts()[j];
      const ContactFeatures& f = g.features[j];
      const ConvexPolyhedron& part = scene.environment[f.part].shape;
      const std::string what = g.formation.name() + " contact " + std::to_string(j);
      EXPECT_NEAR(c.normal.norm(), 1, 1e-12) << what;
      if (f.object.kind == Feature::Kind::kVertex && f.environment.kind == Feature::Kind::kFace) {
        EXPECT_EQ(c.type, ContactType::kB) << what;
        EXPECT_LT((c.normal - part.faces()[f.environment.index].normal).norm(), tol) << what;
      }
      if (f.object.kind == Feature::Kind::kFace && f.environment.kind == Feature::Kind::kVertex) {
        EXPECT_EQ(c.type, ContactType::kA) << what;
        EXPECT_LT((c.normal + r * scene.object.faces()[f.object.index].normal).norm(), tol) << what;
      }
      if (f.object.kind == Feature::Kind::kEdge && f.environment.kind == Feature::Kind::kEdge) {
        EXPECT_EQ(c.type, ContactType::kC) << what;
        const PolyhedronEdge& we = scene.object.edges()[f.object.index];
        const PolyhedronEdge& ee = part.edges()[f.environment.index];
        const Vector3 dw = (r * (scene.object.vertices()[we.to] - scene.object.vertices()[we.from])).normalized();
        const Vector3 de = (part.vertices()[ee.to] - part.vertices()[ee.from]).normalized();
        EXPECT_LT(std::abs(c.normal.dot(dw)), tol) << what;
        EXPECT_LT(std::abs(c.normal.dot(de)), tol) << what;
      }
      for (const Vector3& v : scene.object.vertices()) {
        EXPECT_GE(c.normal.dot(r * (v - scene.center_of_gravity) - c.point), -1e-6) << what;
      }
      for (const Vector3& v : part.vertices()) {
        EXPECT_LE(c.normal.dot(v - origin - c.point), 1e-6) << what;
      }
    }
  }
}

TEST(Hypothesize, NormalsFollowTheSpecOnThePegInHole) {
  const Scene scene = LoadScene(kScenes + "peg-in-hole.json");
  ExpectSpecNormals(scene, Hypothesize(scene));
}

TEST(Hypothesize, NormalsFollowTheSpecAcrossTheRim) {
  const Scene scene = TiltedPegAcrossRim();
  const HypothesisSet set = Hypothesize(scene);
  std::set<ContactType> types;
  for (const GeneratedFormation& g : set.formations) {
    for (const Contact& c : g.formation.contacts()) types.insert(c.type);
  }
  EXPECT_EQ(types, (std::set<ContactType>{ContactType::kB, ContactType::kC}));
  ExpectSpecNormals(scene, set);
}

// The block resting its bottom face on the apex of a square pyramid: a face of W on a vertex of E.
TEST(Hypothesize, FaceOnAVertexIsTypeA) {
  Scene scene(ConvexPolyhedron::Box(Vector3(-1.25, -4.12, -5), Vector3(1.25, 4.12, 5)));
  scene.environment.push_back({"apex", ConvexPolyhedron::FromVertices({Vector3(-1, -1, 0), Vector3(1, -1, 0),
                                                                       Vector3(1, 1, 0), Vector3(-1, 1, 0),
                                                                       Vector3(0, 0, 1)})});
  scene.nominal.translation = Vector3(0, 0, 6);
  scene.uncertainty.rotation = Vector3(0.05, 0.05, 0);
  scene.uncertainty.translation = Vector3(0.1, 0.1, 0.1);
  const HypothesisSet set = Hypothesize(scene);
  ASSERT_EQ(set.formations.size(), 9u);
  for (const GeneratedFormation& g : set.formations) {
    ASSERT_EQ(g.formation.contacts().size(), 1u) << g.formation.name();
    const Contact& c = g.formation.contacts()[0];
    EXPECT_EQ(c.type, ContactType::kA) << g.formation.name();
    EXPECT_EQ(g.formation.name(), "W.f4~apex.v4@o" + std::to_string(g.pose.orientation));
    EXPECT_LT((c.normal - g.pose.pose.rotation * Vector3::UnitZ()).norm(), 1e-12);
  }
  ExpectSpecNormals(scene, set);
}

// Whether `p` lies inside the polyhedron deeper than `depth`.
bool InsideDeeper(const ConvexPolyhedron& shape, const Vector3& p, double depth) {
  return std::all_of(shape.faces().begin(), shape.faces().end(),
                     [&](const PolyhedronFace& f) { return f.normal.dot(p) < f.offset - depth; });
}

// At the pose of every formation, no vertex of W is inside a part and no vertex of a part is
// inside W, deeper than the tolerance.
TEST(Hypothesize, NoFormationInterpenetrates) {
  for (const Scene& scene : {LoadScene(kScenes + "peg-in-hole.json"), TiltedPegAcrossRim()}) {
    const HypothesisSet set = Hypothesize(scene);
    EXPECT_GT(set.poses_interpenetrating, 0);
    for (const GeneratedFormation& g : set.formations) {
      const Pose& pose = g.pose.pose;
      for (const EnvironmentPart& part : scene.environment) {
        for (const Vector3& v : scene.object.vertices()) {
          EXPECT_FALSE(InsideDeeper(part.shape, pose.rotation * v + pose.translation, scene.tolerance))
              << g.formation.name();
        }
        for (const Vector3& e : part.shape.vertices()) {
          EXPECT_FALSE(InsideDeeper(scene.object, pose.rotation.transpose() * (e - pose.translation),
                                    scene.tolerance))
              << g.formation.name();
        }
      }
    }
  }
}

TEST(Hypothesize, NamesAreUniqueAndSayTheFeatures) {
  const Scene scene = LoadScene(kScenes + "peg-in-hole.json");
  const HypothesisSet set = Hypothesize(scene);
  std::set<std::string> names;
  for (const GeneratedFormation& g : set.formations) {
    EXPECT_TRUE(names.insert(g.formation.name()).second) << g.formation.name();
    std::string expected;
    for (const ContactFeatures& f : g.features) {
      expected += (expected.empty() ? "" : "+") + FeatureLabel(scene, f);
    }
    EXPECT_EQ(g.formation.name(), expected + "@o" + std::to_string(g.pose.orientation));
  }
}

// The short label: the parts touched, with their contact counts, in the scene's order, and the
// orientation. On the peg in the hole: the first formation at the nominal orientation touches
// the floor and two walls with four contacts each (its name has 12 features).
TEST(Hypothesize, LabelsSayThePartsInContactAndThePose) {
  const Scene scene = LoadScene(kScenes + "peg-in-hole.json");
  const HypothesisSet set = Hypothesize(scene);
  EXPECT_EQ(set.formations.front().formation.label(), "floor(4) + wall_xm(4) + wall_ym(4) @o0");
  for (const GeneratedFormation& g : set.formations) {
    std::vector<int> count(scene.environment.size(), 0);
    for (const ContactFeatures& f : g.features) ++count[static_cast<std::size_t>(f.part)];
    std::string expected;
    for (std::size_t p = 0; p < count.size(); ++p) {
      if (count[p] > 0) expected += (expected.empty() ? "" : " + ") + scene.environment[p].name + "(" + std::to_string(count[p]) + ")";
    }
    EXPECT_EQ(g.formation.label(), expected + " @o" + std::to_string(g.pose.orientation)) << g.formation.name();
  }
}

// A label is cut to kMaxLabelLength: parts with long names.
TEST(Hypothesize, LongPartNamesAreCutInTheLabel) {
  Scene scene = LoadScene(kScenes + "peg-in-hole.json");
  for (std::size_t p = 0; p < scene.environment.size(); ++p) {
    scene.environment[p].name = std::string(30, 'a' + static_cast<char>(p));
  }
  const HypothesisSet set = Hypothesize(scene);
  const std::string& label = set.formations.front().formation.label();
  EXPECT_EQ(label.size(), kMaxLabelLength);
  EXPECT_EQ(label.substr(label.size() - 7), "... @o0");
}

TEST(Hypothesize, OrientationGridGrowsAsLevelsToTheUncertainAxes) {
  Scene scene = BlockOnPlate(Vector3(0.01, 0.02, 0), Vector3::Zero());
  for (int levels : {1, 3, 5, 7}) {
    scene.resolution.rotation_levels = levels;
    const std::vector<Vector3> grid = OrientationGrid(scene);
    ASSERT_EQ(grid.size(), static_cast<std::size_t>(levels * levels));
    EXPECT_EQ(grid[0], Vector3::Zero());
    for (const Vector3& o : grid) {
      EXPECT_EQ(o.z(), 0);
      EXPECT_LE(std::abs(o.x()), 0.01);
      EXPECT_LE(std::abs(o.y()), 0.02);
    }
    EXPECT_EQ(std::set<std::vector<double>>(
                  [&] {
                    std::set<std::vector<double>> s;
                    for (const Vector3& o : grid) s.insert({o.x(), o.y()});
                    return s;
                  }())
                  .size(),
              grid.size());
  }
  scene.uncertainty.rotation = Vector3(0.01, 0.02, 0.03);
  scene.resolution.rotation_levels = 3;
  EXPECT_EQ(OrientationGrid(scene).size(), 27u);
}

TEST(Hypothesize, EulerXyzTurnsAboutXThenYThenZ) {
  const Vector3 o(0.1, -0.2, 0.3);
  const Matrix3 expected = (Eigen::AngleAxisd(0.1, Vector3::UnitX()) * Eigen::AngleAxisd(-0.2, Vector3::UnitY()) *
                            Eigen::AngleAxisd(0.3, Vector3::UnitZ()))
                               .toRotationMatrix();
  EXPECT_LT((EulerXyz(o) - expected).norm(), 1e-15);
  // A small turn about y lowers the +x side: a point at +x goes down.
  EXPECT_LT((EulerXyz(Vector3(0, 0.01, 0)) * Vector3::UnitX()).z(), 0);
}

// A 16-sided prism turned by a sixteenth of a turn about the vertical touches the plate at the
// same points: those formations are duplicates of the nominal one.
TEST(Hypothesize, DropsTheSameContactsFoundAtAnotherOrientation) {
  std::vector<Vector3> vertices;
  const double step = 2 * M_PI / 16;
  for (int i = 0; i < 16; ++i) {
    for (double z : {-1.0, 1.0}) vertices.emplace_back(std::cos(i * step), std::sin(i * step), z);
  }
  Scene scene(ConvexPolyhedron::FromVertices(vertices));
  scene.environment.push_back({"plate", ConvexPolyhedron::Box(Vector3(-5, -5, -1), Vector3(5, 5, 0))});
  scene.nominal.translation = Vector3(0, 0, 1);
  scene.uncertainty.rotation = Vector3(0, 0, step);
  scene.mu = 0.5;
  const HypothesisSet set = Hypothesize(scene);
  EXPECT_EQ(set.orientations, 3);
  ASSERT_EQ(set.formations.size(), 1u);
  EXPECT_EQ(set.duplicates, 2);
  EXPECT_EQ(set.formations[0].formation.contacts().size(), 16u);
  EXPECT_EQ(set.formations[0].pose.orientation, 0);
}

// A cube that may slide along x only (the other bounds 0) toward a ramp rising 4 in 10, which its
// lower +x edge meets at x = 5.5: the contact line is found although it lies in the flat box's one free direction.
TEST(Hypothesize, FindsContactsInAFlatTranslationBox) {
  Scene scene(ConvexPolyhedron::Box(Vector3(-1, -1, -1), Vector3(1, 1, 1)));
  scene.environment.push_back({"ramp", ConvexPolyhedron::FromVertices({Vector3(1.5, -5, -3), Vector3(1.5, 5, -3),
                                                                       Vector3(11.5, -5, -3), Vector3(11.5, 5, -3),
                                                                       Vector3(11.5, -5, 1), Vector3(11.5, 5, 1)})});
  scene.nominal.translation = Vector3(5.1, 0, 0);
  scene.uncertainty.translation = Vector3(1, 0, 0);
  scene.mu = 0.3;
  for (int samples : {1, 2, 5}) {
    scene.resolution.translation_samples = samples;
    const HypothesisSet set = Hypothesize(scene);
    ASSERT_EQ(set.formations.size(), 1u) << samples;
    const GeneratedFormation& g = set.formations[0];
    ASSERT_EQ(g.formation.contacts().size(), 2u) << g.formation.name();
    for (const Contact& c : g.formation.contacts()) {
      EXPECT_EQ(c.type, ContactType::kB);
      EXPECT_NEAR(c.point.x(), 1, 1e-12);
      EXPECT_NEAR(c.point.z(), -1, 1e-12);
      EXPECT_LT((c.normal - Vector3(-4, 0, 10).normalized()).norm(), 1e-12);
    }
    EXPECT_NEAR(g.pose.pose.translation.x(), 5.5, 1e-9);
  }
}

// One translation sample per axis still finds every formation of the bundled peg-in-hole scene:
// the regions cut by the box are sampled on the box's faces.
TEST(Hypothesize, OneTranslationSampleFindsThePegInHoleFormations) {
  Scene scene = LoadScene(kScenes + "peg-in-hole.json");
  const std::size_t expected = Hypothesize(scene).formations.size();
  scene.resolution.translation_samples = 1;
  EXPECT_EQ(Hypothesize(scene).formations.size(), expected);
}

// A block tilted by less than the tolerance allows, on a small post: the facets of the post's top
// face and of the block's bottom face are nearly parallel, and each post corner is still one type
// A contact with minus the block's face normal.
TEST(Hypothesize, NearlyParallelFacetsGiveEachContactOnce) {
  Scene scene(ConvexPolyhedron::Box(Vector3(-5, -5, -5), Vector3(5, 5, 5)));
  scene.environment.push_back({"post", ConvexPolyhedron::Box(Vector3(-0.25, -0.25, -10), Vector3(0.25, 0.25, 0))});
  scene.nominal.translation = Vector3(0, 0, 5);
  scene.uncertainty.rotation = Vector3(1e-4, 0, 0);
  scene.uncertainty.translation = Vector3(0, 0, 0.01);
  scene.tolerance = 1e-3;
  scene.mu = 0.3;
  const HypothesisSet set = Hypothesize(scene);
  ASSERT_EQ(set.formations.size(), 3u);
  for (const GeneratedFormation& g : set.formations) {
    ASSERT_EQ(g.formation.contacts().size(), 4u) << g.formation.name();
    for (const Contact& c : g.formation.contacts()) {
      EXPECT_EQ(c.type, ContactType::kA) << g.formation.name();
      EXPECT_LT((c.normal - g.pose.pose.rotation * Vector3::UnitZ()).norm(), 1e-15) << g.formation.name();
    }
  }
}

TEST(Hypothesize, NoTouchingPoseIsAnError) {
  Scene scene = BlockOnPlate(Vector3::Zero(), Vector3(0.1, 0.1, 0.1));
  scene.nominal.translation = Vector3(0, 0, 7);  // 2 above the plate, beyond the 0.1 bound
  try {
    (void)Hypothesize(scene);
    ADD_FAILURE() << "did not throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no pose within the uncertainty"), std::string::npos) << e.what();
  }
}

TEST(Hypothesize, SavedFileLoadsAsHypotheses) {
  const Scene scene = LoadScene(kScenes + "peg-in-hole.json");
  const HypothesisSet set = Hypothesize(scene);
  const std::string path = std::string(CFID_TEST_TMPDIR) + "/hypothesize_saved.json";
  SaveHypotheses(path, scene, set);
  const std::vector<ContactFormation> loaded = LoadHypotheses(path);
  ASSERT_EQ(loaded.size(), set.formations.size());
  for (std::size_t i = 0; i < loaded.size(); ++i) {
    const ContactFormation& g = set.formations[i].formation;
    EXPECT_EQ(loaded[i].name(), g.name());
    EXPECT_EQ(loaded[i].label(), g.label());
    ASSERT_EQ(loaded[i].contacts().size(), g.contacts().size());
    for (std::size_t j = 0; j < g.contacts().size(); ++j) {
      EXPECT_EQ(loaded[i].contacts()[j].point, g.contacts()[j].point);  // 17 digits round-trip
      EXPECT_EQ(loaded[i].contacts()[j].normal, g.contacts()[j].normal);
      EXPECT_EQ(loaded[i].contacts()[j].type, g.contacts()[j].type);
      EXPECT_EQ(loaded[i].contacts()[j].mu, scene.mu);
      EXPECT_EQ(loaded[i].contacts()[j].pyramid_sides, scene.pyramid_sides);
    }
  }
}

}  // namespace
}  // namespace cfid
