// The neighbour graph (neighbours.hpp): subsets of contacts within the tolerance, the same
// features at neighbouring orientations of the pose grid, and the graph's invariants.

#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/io/scene.hpp"
#include "cfid/offline/hypothesize.hpp"
#include "cfid/offline/neighbours.hpp"
#include "support/evaluation_sets.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::ThrowsErrorWith;
using List = std::vector<std::uint32_t>;

Contact Corner(double x, double y) {
  Contact c;
  c.point = Vector3(x, y, -5);
  c.normal = Vector3(0, 0, 1);
  c.mu = 0.3;
  return c;
}

ContactFormation Formation(const std::string& name, std::vector<Contact> contacts,
                           std::optional<Vector3> offset = std::nullopt) {
  return ContactFormation(name, std::move(contacts), offset);
}

TEST(NeighboursTest, SubsetsOfContactsAreNeighbours) {
  const Contact a = Corner(1, 1), b = Corner(1, -1), c = Corner(-1, -1), d = Corner(-1, 1);
  const NeighbourGraph graph = ComputeNeighbours({
      Formation("face", {a, b, c, d}),  // 0
      Formation("edge", {b, a}),        // 1: a subset in another order
      Formation("vertex", {a}),         // 2: inside both
      Formation("other-edge", {c, d}),  // 3: inside face only
      Formation("far", {Corner(5, 5)}), // 4: shares nothing
  });
  EXPECT_EQ(graph.neighbours(0), (List{1, 2, 3}));
  EXPECT_EQ(graph.neighbours(1), (List{0, 2}));
  EXPECT_EQ(graph.neighbours(2), (List{0, 1}));
  EXPECT_EQ(graph.neighbours(3), (List{0}));
  EXPECT_TRUE(graph.neighbours(4).empty());
  EXPECT_EQ(graph.edge_count(), 4u);
}

TEST(NeighboursTest, ContactsAreTheSameWithinTheTolerance) {
  const Contact a = Corner(1, 1);
  Contact near = a, moved = a, turned = a;
  near.point.x() += 0.5 * kSameContactTolerance * 5;  // the set's largest coordinate is 5
  moved.point.x() += 1e-4;
  turned.normal = Vector3(1e-4, 0, 1).normalized();
  const NeighbourGraph graph = ComputeNeighbours({Formation("pair", {a, Corner(1, -1)}), Formation("near", {near}),
                                                  Formation("moved", {moved}), Formation("turned", {turned})});
  EXPECT_EQ(graph.neighbours(0), (List{1}));
  EXPECT_TRUE(graph.neighbours(2).empty());
  EXPECT_TRUE(graph.neighbours(3).empty());
}

TEST(NeighboursTest, EqualContactSetsAreNeighboursOnce) {
  const Contact a = Corner(1, 1), b = Corner(1, -1);
  const NeighbourGraph graph = ComputeNeighbours({Formation("one", {a, b}), Formation("two", {b, a})});
  EXPECT_EQ(graph.neighbours(0), (List{1}));
  EXPECT_EQ(graph.neighbours(1), (List{0}));
}

// The same features on a 3 x 3 grid of tilts about x and y (the grid read from the offsets):
// neighbours when each angle is equal or one level apart; other features never.
TEST(NeighboursTest, TheSameFeaturesAtNeighbouringOrientationsAreNeighbours) {
  std::vector<ContactFormation> formations;
  const double levels[3] = {-0.02, 0.0, 0.02};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      // Each orientation's contact moves with it, so no two share a contact.
      formations.push_back(Formation("W.v0~floor.f5@o" + std::to_string(3 * i + j),
                                     {Corner(1 + i, 1 + 0.1 * j)}, Vector3(levels[i], levels[j], 0)));
    }
  }
  formations.push_back(Formation("W.v1~floor.f5@o4", {Corner(-3, -3)}, Vector3(0, 0, 0)));
  const NeighbourGraph graph = ComputeNeighbours(formations);
  EXPECT_EQ(graph.neighbours(4), (List{0, 1, 2, 3, 5, 6, 7, 8}));  // the centre: all eight
  EXPECT_EQ(graph.neighbours(0), (List{1, 3, 4}));                 // a corner: three
  EXPECT_EQ(graph.neighbours(1), (List{0, 2, 3, 4, 5}));           // an edge: five
  EXPECT_TRUE(graph.neighbours(9).empty());                        // other features
}

TEST(NeighboursTest, FormationsWithoutAPoseHaveNoPoseNeighbours) {
  const NeighbourGraph graph = ComputeNeighbours({Formation("W.v0~floor@o0", {Corner(1, 1)}),
                                                  Formation("W.v0~floor@o1", {Corner(2, 1)}, Vector3::Zero())});
  EXPECT_TRUE(graph.neighbours(0).empty());
}

// The bundled plate set: every formation is a subset of face-face, each vertex of two edges.
TEST(NeighboursTest, ThePlateSetsGraph) {
  const NeighbourGraph& graph = testing::PlateLibrary().neighbours();
  ASSERT_EQ(graph.size(), 9u);
  EXPECT_EQ(graph.neighbours(0), (List{1, 2, 3, 4, 5, 6, 7, 8}));
  for (std::size_t v = 5; v < 9; ++v) EXPECT_EQ(graph.neighbours(v).size(), 3u) << v;
}

// A generated set: every formation has a neighbour, and some are neighbours by pose alone.
TEST(NeighboursTest, AGeneratedSetIsConnectedAcrossOrientations) {
  const Scene scene = LoadScene(std::string(CFID_SOURCE_DIR) + "/examples/scenes/peg-in-hole.json");
  std::vector<ContactFormation> formations;
  for (const GeneratedFormation& g : Hypothesize(scene).formations) formations.push_back(g.formation);
  const NeighbourGraph graph = ComputeNeighbours(formations);
  std::size_t across = 0;
  for (std::size_t i = 0; i < graph.size(); ++i) {
    EXPECT_FALSE(graph.neighbours(i).empty()) << formations[i].name();
    for (std::uint32_t j : graph.neighbours(i)) {
      across += FeatureSetName(formations[i].name()) == FeatureSetName(formations[j].name());
    }
  }
  EXPECT_GT(across, 0u);
}

TEST(NeighboursTest, TheGraphRefusesBrokenLists) {
  EXPECT_TRUE(ThrowsErrorWith([] { (void)NeighbourGraph({{1}, {}}); }, {"neighbour list 0", "undirected"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)NeighbourGraph(std::vector<List>{List{0}}); }, {"own index"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)NeighbourGraph({{2}, {}}); }, {"out of range"}));
  EXPECT_TRUE(ThrowsErrorWith([] { (void)NeighbourGraph({{2, 1}, {0}, {0}}); }, {"strictly increasing"}));
  EXPECT_NO_THROW((void)NeighbourGraph({{1, 2}, {0}, {0}}));
}

}  // namespace
}  // namespace cfid
