// The nesting relation (nesting.hpp): hand-built pairs of cones that nest, do not nest, are equal,
// share only a face, or lie lower-dimensional inside higher-dimensional ones; in exact and
// floating libraries; and the relation's own checks.

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/model/contact.hpp"
#include "cfid/offline/library.hpp"
#include "cfid/offline/nesting.hpp"
#include "support/collinear_contacts.hpp"
#include "support/evaluation_sets.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::PlateLibrary;
using testing::ThrowsErrorWith;

Contact Corner(double x, double y, double mu = 0.3, int sides = 8) {
  Contact c;
  c.type = ContactType::kB;
  c.point = Vector3(x, y, -5);
  c.normal = Vector3::UnitZ();
  c.mu = mu;
  c.pyramid_sides = sides;
  return c;
}

// Index of `name` in the library.
std::size_t IndexOf(const Library& library, const std::string& name) {
  for (std::size_t i = 0; i < library.size(); ++i) {
    if (library.formations()[i].formation.name() == name) return i;
  }
  ADD_FAILURE() << name;
  return 0;
}

// A library of hand-built pairs, each named for what it tests.
std::vector<ContactFormation> Pairs() {
  return {
      ContactFormation("face", {Corner(1, 1), Corner(1, -1), Corner(-1, -1), Corner(-1, 1)}),
      ContactFormation("edge-x+", {Corner(1, 1), Corner(1, -1)}),
      ContactFormation("edge-y-", {Corner(1, -1), Corner(-1, -1)}),
      ContactFormation("corner-x+y-", {Corner(1, -1)}),
      ContactFormation("corner-x-y+", {Corner(-1, 1)}),
      // The same cone as "face", its contacts in another order.
      ContactFormation("face-again", {Corner(-1, 1), Corner(1, 1), Corner(-1, -1), Corner(1, -1)}),
      // Frictionless at a corner: a ray (dimension 1) inside that corner's pyramid.
      ContactFormation("corner-x+y--frictionless", {Corner(1, -1, 0.0)}),
      // Less friction at the same corner: the same dimension, a smaller pyramid inside.
      ContactFormation("corner-x+y--mu0.2", {Corner(1, -1, 0.2)}),
      // More friction: a larger pyramid, not inside any of the above.
      ContactFormation("corner-x+y--mu0.4", {Corner(1, -1, 0.4)}),
      // A point in the middle of the face: inside the face cone, in no edge or corner.
      ContactFormation("centre", {Corner(0, 0)}),
  };
}

class NestingTest : public ::testing::TestWithParam<Arithmetic> {
 protected:
  static Library Compile(Arithmetic arithmetic) {
    CompileOptions options;
    options.arithmetic = arithmetic;
    return CompileLibrary(Pairs(), options);
  }
  bool Inside(const std::string& inner, const std::string& outer) const {
    return library_.nesting().Contains(IndexOf(library_, outer), IndexOf(library_, inner));
  }
  Library library_ = Compile(GetParam());
};

TEST_P(NestingTest, LowerDimensionalConesLieInTheFacesThatHaveTheirContacts) {
  EXPECT_TRUE(Inside("corner-x+y-", "face"));
  EXPECT_TRUE(Inside("corner-x+y-", "edge-x+"));
  EXPECT_TRUE(Inside("corner-x+y-", "edge-y-"));
  EXPECT_TRUE(Inside("edge-x+", "face"));
  EXPECT_TRUE(Inside("corner-x+y--frictionless", "corner-x+y-"));
  EXPECT_TRUE(Inside("corner-x+y--frictionless", "face"));
  EXPECT_TRUE(Inside("centre", "face"));
  // Never the other way.
  EXPECT_FALSE(Inside("face", "corner-x+y-"));
  EXPECT_FALSE(Inside("edge-x+", "corner-x+y-"));
  EXPECT_FALSE(Inside("corner-x+y-", "corner-x+y--frictionless"));
}

TEST_P(NestingTest, ConesAtOtherPointsOrSharingOnlyAFaceDoNotNest) {
  EXPECT_FALSE(Inside("corner-x-y+", "edge-x+"));
  EXPECT_FALSE(Inside("corner-x-y+", "corner-x+y-"));
  // edge-x+ and edge-y- share the corner x+y- and nothing else.
  EXPECT_FALSE(Inside("edge-x+", "edge-y-"));
  EXPECT_FALSE(Inside("edge-y-", "edge-x+"));
  EXPECT_FALSE(Inside("centre", "edge-x+"));
  EXPECT_FALSE(Inside("centre", "corner-x+y-"));
}

TEST_P(NestingTest, EqualConesContainEachOtherAndNeitherStrictly) {
  const std::size_t a = IndexOf(library_, "face");
  const std::size_t b = IndexOf(library_, "face-again");
  EXPECT_TRUE(library_.nesting().Contains(a, b));
  EXPECT_TRUE(library_.nesting().Contains(b, a));
  EXPECT_FALSE(library_.nesting().StrictlyContains(a, b));
  EXPECT_FALSE(library_.nesting().StrictlyContains(b, a));
  EXPECT_TRUE(library_.nesting().StrictlyContains(a, IndexOf(library_, "edge-x+")));
}

TEST_P(NestingTest, ASmallerPyramidOfTheSameDimensionLiesInsideALargerOne) {
  EXPECT_TRUE(Inside("corner-x+y--mu0.2", "corner-x+y-"));
  EXPECT_TRUE(Inside("corner-x+y--mu0.2", "corner-x+y--mu0.4"));
  EXPECT_TRUE(Inside("corner-x+y-", "corner-x+y--mu0.4"));
  EXPECT_FALSE(Inside("corner-x+y--mu0.4", "corner-x+y-"));
  EXPECT_FALSE(Inside("corner-x+y--mu0.4", "face"));
  EXPECT_TRUE(Inside("corner-x+y--mu0.2", "face"));
}

TEST_P(NestingTest, ListsAreSortedAndNestedIsTheTranspose) {
  const Nesting& n = library_.nesting();
  for (std::size_t i = 0; i < n.size(); ++i) {
    for (std::uint32_t j : n.containers(i)) {
      const std::vector<std::uint32_t>& nested = n.nested(j);
      EXPECT_NE(std::find(nested.begin(), nested.end(), i), nested.end()) << i << " in " << j;
    }
    for (std::size_t j = 0; j < n.size(); ++j) {
      // Transitive: inside an outer cone's container is inside the container.
      if (!n.Contains(j, i)) continue;
      for (std::uint32_t k : n.containers(j)) EXPECT_TRUE(n.Contains(k, i)) << i << " " << j << " " << k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(BothArithmetics, NestingTest,
                         ::testing::Values(Arithmetic::kExact, Arithmetic::kFloating),
                         [](const auto& info) { return std::string(to_string(info.param)); });

// The paper's plate: every vertex-face cone lies in face-face and in the two edge-faces at its
// corner; each edge-face in face-face; nothing else.
TEST(NestingTest, PlateFormationsNestAsTheirCornersDo) {
  const Library& library = PlateLibrary();
  const Nesting& n = library.nesting();
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < n.size(); ++i) pairs += n.containers(i).size();
  EXPECT_EQ(pairs, 4u * 3 + 4u * 1);
  EXPECT_TRUE(n.Contains(IndexOf(library, "face-face"), IndexOf(library, "vertex-face-x+y-")));
  EXPECT_TRUE(n.Contains(IndexOf(library, "edge-face-x+"), IndexOf(library, "vertex-face-x+y-")));
  EXPECT_TRUE(n.Contains(IndexOf(library, "edge-face-y-"), IndexOf(library, "vertex-face-x+y-")));
  EXPECT_FALSE(n.Contains(IndexOf(library, "edge-face-x-"), IndexOf(library, "vertex-face-x+y-")));
  EXPECT_TRUE(n.containers(IndexOf(library, "face-face")).empty());
}

// The relation computed from a library's formations alone (exact rows recomputed) is the one the
// compile stored (exact rows kept from the conversion).
TEST(NestingTest, ComputeNestingAgreesWithTheCompile) {
  EXPECT_EQ(ComputeNesting(PlateLibrary().formations()), PlateLibrary().nesting());
  const Library pairs = CompileLibrary(Pairs());
  EXPECT_EQ(ComputeNesting(pairs.formations()), pairs.nesting());
}

// A cone thin by rounding (three contacts collinear in the user's geometry, not in its doubles)
// has an online face form of one dimension less than its exact rows (OnlineFaceForm), with more
// equalities: the nesting must read its exact rows beside their own rounding, not beside the
// online form's rows. Its own contacts' cones lie on its facets, where only the exact rows decide.
TEST(NestingTest, AConeThinByRoundingContainsItsContactsByItsExactRows) {
  const std::array<Contact, 3> c = testing::CollinearToRoundingContacts();
  Contact reversed = c[0];
  reversed.normal = -reversed.normal;
  const Library library = CompileLibrary({
      ContactFormation("collinear", {c[0], c[1], c[2]}),
      ContactFormation("p0", {c[0]}),
      ContactFormation("p2", {c[2]}),
      ContactFormation("p0-p1", {c[0], c[1]}),
      ContactFormation("p0-reversed", {reversed}),
  });
  ASSERT_EQ(library.formations()[IndexOf(library, "collinear")].face.dimension(), 5);
  const Nesting& n = library.nesting();
  const std::size_t collinear = IndexOf(library, "collinear");
  EXPECT_TRUE(n.Contains(collinear, IndexOf(library, "p0")));
  EXPECT_TRUE(n.Contains(collinear, IndexOf(library, "p2")));
  EXPECT_TRUE(n.Contains(collinear, IndexOf(library, "p0-p1")));
  EXPECT_FALSE(n.Contains(collinear, IndexOf(library, "p0-reversed")));
  EXPECT_EQ(ComputeNesting(library.formations()), n);
}

TEST(NestingTest, RefusesAMalformedRelation) {
  using Lists = std::vector<std::vector<std::uint32_t>>;
  EXPECT_TRUE(ThrowsErrorWith([] { Nesting(Lists{{1}, {0, 2}}); }, {"beyond"}));
  EXPECT_TRUE(ThrowsErrorWith([] { Nesting(Lists{{0}}); }, {"itself"}));
  EXPECT_TRUE(ThrowsErrorWith([] { Nesting(Lists{{2, 1}, {}, {}}); }, {"strictly increasing"}));
  EXPECT_TRUE(ThrowsErrorWith([] { Nesting(Lists{{1, 1}, {}}); }, {"strictly increasing"}));
  const Nesting ok(Lists{{1, 2}, {}, {1}});
  EXPECT_TRUE(ok.Contains(1, 0));
  EXPECT_TRUE(ok.Contains(0, 0));
  EXPECT_FALSE(ok.Contains(0, 1));
  EXPECT_EQ(ok.nested(1), (std::vector<std::uint32_t>{0, 2}));
}

}  // namespace
}  // namespace cfid
