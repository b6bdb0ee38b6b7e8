// The hypotheses file, cfid-hypotheses/1 (SPEC §4): every bad input is refused with a one-line
// cfid::Error naming the file, the field and the problem; valid input is read as written.

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/io/hypotheses.hpp"
#include "cfid/model/cone.hpp"
#include "cfid/model/contact.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::TestPath;
using testing::ThrowsErrorWith;
using testing::ReplacedOnce;
using testing::WriteTestFile;

// A valid file: the second hypothesis's second contact sets every optional field, the others
// take the defaults. Each test edits one thing in it.
constexpr const char* kValid = R"({
  "format": "cfid-hypotheses/1",
  "defaults": { "mu": 0.3, "pyramid_sides": 8 },
  "hypotheses": [
    { "name": "vertex-face",
      "contacts": [ { "type": "B", "point": [1.25, -4.12, -5.0], "normal": [0, 0, 1] } ] },
    { "name": "edge-face",
      "contacts": [
        { "type": "B", "point": [1.25, 4.12, -5.0], "normal": [0, 0, 1], "mu": 0.5 },
        { "type": "A", "point": [-1.25, 4.12, -5.0], "normal": [0.6, 0, 0.8], "mu": 0.2,
          "pyramid_sides": 4, "tangent": [0, 1, 0] } ] } ] }
)";

// The field paths the edits below touch.
constexpr const char* kFirstContact = "hypotheses[0].contacts[0]";
constexpr const char* kLastContact = "hypotheses[1].contacts[1]";

// kValid with the one occurrence of `from` replaced by `to`.
std::string Edited(const std::string& from, const std::string& to) {
  return ReplacedOnce(kValid, from, to);
}

// Writes `text` as the test's hypotheses file and returns its path.
std::string File(const std::string& text) { return WriteTestFile("hypotheses.json", text); }

// Whether loading `text` is refused with a message holding the file path and every part.
::testing::AssertionResult Refused(const std::string& text, std::vector<std::string> parts) {
  const std::string path = File(text);
  parts.push_back(path);
  return ThrowsErrorWith([&] { (void)LoadHypotheses(path); }, parts);
}

// The one contact of a file with one hypothesis whose contact has the JSON members `members`.
std::string OneContact(const std::string& members, const std::string& defaults = "") {
  return R"({ "format": "cfid-hypotheses/1", )" + defaults +
         R"( "hypotheses": [ { "name": "h", "contacts": [ { )" + members + " } ] } ] }";
}

constexpr const char* kPointNormal = R"("type": "B", "point": [0, 0, 0], "normal": [0, 0, 1])";

TEST(HypothesesTest, ReadsAValidFile) {
  const std::vector<ContactFormation> formations = LoadHypotheses(File(kValid));
  ASSERT_EQ(formations.size(), 2u);
  EXPECT_EQ(formations[0].name(), "vertex-face");
  EXPECT_EQ(formations[1].name(), "edge-face");
  ASSERT_EQ(formations[0].contacts().size(), 1u);
  ASSERT_EQ(formations[1].contacts().size(), 2u);

  const Contact& defaulted = formations[0].contacts()[0];
  EXPECT_EQ(defaulted.type, ContactType::kB);
  EXPECT_EQ(defaulted.point, Vector3(1.25, -4.12, -5.0));
  EXPECT_EQ(defaulted.normal, Vector3(0, 0, 1));
  EXPECT_EQ(defaulted.mu, 0.3);
  EXPECT_EQ(defaulted.pyramid_sides, 8);
  EXPECT_FALSE(defaulted.tangent.has_value());

  EXPECT_EQ(formations[1].contacts()[0].mu, 0.5);
  const Contact& full = formations[1].contacts()[1];
  EXPECT_EQ(full.type, ContactType::kA);
  EXPECT_EQ(full.normal, Vector3(0.6, 0, 0.8));
  EXPECT_EQ(full.mu, 0.2);
  EXPECT_EQ(full.pyramid_sides, 4);
  ASSERT_TRUE(full.tangent.has_value());
  EXPECT_EQ(*full.tangent, Vector3(0, 1, 0));
  EXPECT_EQ(formations[1].generator_count(), 8 + 4);
}

TEST(HypothesesTest, RejectsMissingFile) {
  const std::string path = TestPath("no-such-file.json");
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)LoadHypotheses(path); }, {path, "cannot open"}));
}

TEST(HypothesesTest, RejectsDirectory) {
  const std::string path = testing::TestDir();
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)LoadHypotheses(path); }, {path, "cannot read"}));
}

TEST(HypothesesTest, RejectsMalformedJson) {
  // The missing comma after the format is on line 3.
  EXPECT_TRUE(Refused(Edited(R"("cfid-hypotheses/1",)", R"("cfid-hypotheses/1")"),
                      {"invalid JSON", "line 3", "column"}));
}

TEST(HypothesesTest, RejectsEmptyFile) {
  EXPECT_TRUE(Refused("", {"invalid JSON", "line 1", "column 1"}));
}

TEST(HypothesesTest, RejectsTopLevelNotObject) {
  EXPECT_TRUE(Refused("[1, 2, 3]", {"top level", "must be an object", "array"}));
}

TEST(HypothesesTest, RejectsDeeplyNestedArrays) {
  EXPECT_TRUE(Refused(std::string(100000, '[') + std::string(100000, ']'),
                      {"top level", "must be an object"}));
  EXPECT_TRUE(Refused(std::string(100000, '['), {"invalid JSON", "unexpected end of input"}));
}

TEST(HypothesesTest, RejectsMissingFormat) {
  EXPECT_TRUE(Refused(Edited(R"("format": "cfid-hypotheses/1",)", ""), {"format", "missing"}));
}

TEST(HypothesesTest, RejectsWrongFormat) {
  EXPECT_TRUE(Refused(Edited("cfid-hypotheses/1", "cfid-hypotheses/2"),
                      {"format", "must be \"cfid-hypotheses/1\"", "cfid-hypotheses/2"}));
}

TEST(HypothesesTest, RejectsNonStringFormat) {
  EXPECT_TRUE(Refused(Edited(R"("cfid-hypotheses/1")", "1"), {"format", "must be a string"}));
}

TEST(HypothesesTest, RejectsUnknownTopLevelKey) {
  EXPECT_TRUE(Refused(Edited(R"("defaults")", R"("default")"),
                      {"top level", "unknown field \"default\"", "defaults"}));
}

TEST(HypothesesTest, RejectsUnknownDefaultsKey) {
  EXPECT_TRUE(Refused(Edited(R"("mu": 0.3,)", R"("friction": 0.3,)"),
                      {"defaults", "unknown field \"friction\""}));
}

TEST(HypothesesTest, RejectsUnknownContactKey) {
  EXPECT_TRUE(Refused(Edited(R"("pyramid_sides": 4)", R"("pyramid_side": 4)"),
                      {kLastContact, "unknown field \"pyramid_side\"", "pyramid_sides"}));
}

TEST(HypothesesTest, RejectsDuplicateKey) {
  // nlohmann would keep the last of the two values silently.
  EXPECT_TRUE(Refused(Edited(R"("mu": 0.5)", R"("mu": 0.5, "mu": 0.4)"),
                      {"hypotheses[1].contacts[0].mu", "duplicate field"}));
}

TEST(HypothesesTest, RejectsMissingHypotheses) {
  EXPECT_TRUE(Refused(R"({ "format": "cfid-hypotheses/1" })", {"hypotheses", "missing"}));
}

TEST(HypothesesTest, RejectsHypothesesNotArray) {
  EXPECT_TRUE(Refused(R"({ "format": "cfid-hypotheses/1", "hypotheses": {} })",
                      {"hypotheses", "must be an array", "object"}));
}

TEST(HypothesesTest, RejectsEmptyHypotheses) {
  EXPECT_TRUE(Refused(R"({ "format": "cfid-hypotheses/1", "hypotheses": [] })",
                      {"hypotheses", "must not be empty"}));
}

TEST(HypothesesTest, RejectsHypothesisNotObject) {
  EXPECT_TRUE(Refused(R"({ "format": "cfid-hypotheses/1", "hypotheses": [ 7 ] })",
                      {"hypotheses[0]", "must be an object", "number"}));
}

TEST(HypothesesTest, RejectsHypothesisWithoutName) {
  EXPECT_TRUE(Refused(Edited(R"("name": "edge-face",)", ""), {"hypotheses[1].name", "missing"}));
}

TEST(HypothesesTest, RejectsEmptyName) {
  EXPECT_TRUE(Refused(Edited(R"("edge-face")", R"("")"), {"hypotheses[1].name", "empty"}));
}

TEST(HypothesesTest, RejectsNameWithControlCharacter) {
  // A newline in a name would break every one-line message that quotes it.
  EXPECT_TRUE(Refused(Edited(R"("edge-face")", R"("edge\nface")"),
                      {"hypotheses[1].name", "control characters", R"("edge\nface")"}));
}

TEST(HypothesesTest, ReadsAnOptionalLabel) {
  const std::vector<ContactFormation> h =
      LoadHypotheses(File(Edited(R"("name": "edge-face",)", R"("name": "edge-face", "label": "plate(2) @o0",)")));
  EXPECT_EQ(h[1].label(), "plate(2) @o0");
  EXPECT_EQ(h[0].label(), "");
}

TEST(HypothesesTest, RejectsABadLabel) {
  auto with_label = [](const std::string& label) {
    return Edited(R"("name": "edge-face",)", R"("name": "edge-face", "label": )" + label + ",");
  };
  EXPECT_TRUE(Refused(with_label(R"("plate\n2")"), {"hypotheses[1].label", "control characters"}));
  EXPECT_TRUE(Refused(with_label("\"" + std::string(kMaxLabelLength + 1, 'x') + "\""),
                      {"hypotheses[1].label", "longer than 80"}));
  EXPECT_TRUE(Refused(with_label("7"), {"hypotheses[1].label", "string"}));
}

TEST(HypothesesTest, RejectsDuplicateName) {
  EXPECT_TRUE(Refused(Edited(R"("edge-face")", R"("vertex-face")"),
                      {"hypotheses[1].name", "duplicate name \"vertex-face\"", "hypotheses[0]"}));
}

TEST(HypothesesTest, RejectsMissingContacts) {
  EXPECT_TRUE(Refused(R"({ "format": "cfid-hypotheses/1", "hypotheses": [ { "name": "h" } ] })",
                      {"hypotheses[0].contacts", "missing"}));
}

TEST(HypothesesTest, RejectsEmptyContacts) {
  EXPECT_TRUE(Refused(
      R"({ "format": "cfid-hypotheses/1", "hypotheses": [ { "name": "h", "contacts": [] } ] })",
      {"hypotheses[0].contacts", "must not be empty"}));
}

TEST(HypothesesTest, RejectsUnknownContactType) {
  EXPECT_TRUE(Refused(Edited(R"("type": "A")", R"("type": "D")"),
                      {std::string(kLastContact) + ".type", "\"A\", \"B\" or \"C\"", "\"D\""}));
}

TEST(HypothesesTest, RejectsNonStringContactType) {
  EXPECT_TRUE(Refused(Edited(R"("type": "A")", R"("type": 3)"),
                      {std::string(kLastContact) + ".type", "must be a string", "number"}));
}

TEST(HypothesesTest, RejectsMissingPoint) {
  EXPECT_TRUE(Refused(Edited(R"("point": [1.25, -4.12, -5.0], )", ""),
                      {std::string(kFirstContact) + ".point", "missing"}));
}

TEST(HypothesesTest, RejectsPointOfWrongLength) {
  EXPECT_TRUE(Refused(Edited("[1.25, -4.12, -5.0]", "[1.25, -4.12]"),
                      {std::string(kFirstContact) + ".point", "array of 3 numbers"}));
}

TEST(HypothesesTest, RejectsPointContainingString) {
  EXPECT_TRUE(Refused(Edited("[1.25, -4.12, -5.0]", R"([1.25, "-4.12", -5.0])"),
                      {std::string(kFirstContact) + ".point[1]", "must be a number", "string"}));
}

TEST(HypothesesTest, RejectsNonUnitNormal) {
  EXPECT_TRUE(Refused(Edited("[0.6, 0, 0.8]", "[0, 0, 2]"),
                      {std::string(kLastContact) + ".normal", "not unit length", "2"}));
}

TEST(HypothesesTest, AcceptsNormalWithinToleranceUnchanged) {
  const std::vector<ContactFormation> formations =
      LoadHypotheses(File(Edited("[0.6, 0, 0.8]", "[0, 0, 1.0000005]")));
  // Within 1e-6 of unit length: accepted, and kept as written (never silently normalised).
  EXPECT_EQ(formations[1].contacts()[1].normal, Vector3(0, 0, 1.0000005));
}

TEST(HypothesesTest, RejectsNormalJustBeyondTolerance) {
  EXPECT_TRUE(Refused(Edited("[0.6, 0, 0.8]", "[0, 0, 1.000002]"),
                      {std::string(kLastContact) + ".normal", "not unit length"}));
}

TEST(HypothesesTest, RejectsNonFiniteNumber) {
  // 1e999 overflows a double: reported at its field, not as a bare parse error.
  EXPECT_TRUE(Refused(Edited("[1.25, -4.12, -5.0]", "[1.25, 1e999, -5.0]"),
                      {std::string(kFirstContact) + ".point[1]", "finite", "1e999"}));
  EXPECT_TRUE(Refused(Edited(R"("mu": 0.5)", R"("mu": -1e999)"),
                      {"hypotheses[1].contacts[0].mu", "finite"}));
}

TEST(HypothesesTest, RejectsNegativeMu) {
  EXPECT_TRUE(Refused(Edited(R"("mu": 0.5)", R"("mu": -0.5)"),
                      {"hypotheses[1].contacts[0].mu", ">= 0", "-0.5"}));
}

TEST(HypothesesTest, RejectsNegativeDefaultMu) {
  EXPECT_TRUE(Refused(Edited(R"("mu": 0.3)", R"("mu": -1e-9)"), {"defaults.mu", ">= 0", "-1e-09"}));
}

TEST(HypothesesTest, RejectsMissingMuWithoutDefaults) {
  EXPECT_TRUE(Refused(Edited(R"("defaults": { "mu": 0.3, "pyramid_sides": 8 },)", ""),
                      {std::string(kFirstContact) + ".mu", "missing", "defaults.mu"}));
}

TEST(HypothesesTest, RejectsHugeMu) {
  // Finite, but the pyramid edges overflow a double (the exact conversion used to abort).
  EXPECT_TRUE(Refused(Edited(R"("mu": 0.5)", R"("mu": 1e300)"),
                      {"hypotheses[1].contacts[0].mu", "too large"}));
}

TEST(HypothesesTest, RejectsPointWhoseMomentOverflows) {
  EXPECT_TRUE(Refused(OneContact(R"("type": "B", "point": [1.7e308, -1.7e308, 1.7e308],
                                    "normal": [0, 0, -1], "mu": 0.3)"),
                      {"hypotheses[0].contacts[0].point", "too far", "overflow"}));
}

TEST(HypothesesTest, RejectsTwoPyramidSides) {
  EXPECT_TRUE(Refused(Edited(R"("pyramid_sides": 4)", R"("pyramid_sides": 2)"),
                      {std::string(kLastContact) + ".pyramid_sides", "[3, 256]", "got 2"}));
}

TEST(HypothesesTest, RejectsFractionalPyramidSides) {
  EXPECT_TRUE(Refused(Edited(R"("pyramid_sides": 4)", R"("pyramid_sides": 3.5)"),
                      {std::string(kLastContact) + ".pyramid_sides", "integer", "3.5"}));
}

TEST(HypothesesTest, RejectsTooManyPyramidSides) {
  EXPECT_TRUE(Refused(Edited(R"("pyramid_sides": 4)", R"("pyramid_sides": 1000)"),
                      {std::string(kLastContact) + ".pyramid_sides", "[3, 256]", "got 1000"}));
  EXPECT_TRUE(Refused(Edited(R"("pyramid_sides": 4)", R"("pyramid_sides": 18446744073709551615)"),
                      {std::string(kLastContact) + ".pyramid_sides", "out of range"}));
}

TEST(HypothesesTest, RejectsPyramidSidesString) {
  EXPECT_TRUE(Refused(Edited(R"("pyramid_sides": 4)", R"("pyramid_sides": "8")"),
                      {std::string(kLastContact) + ".pyramid_sides", "integer", "string"}));
}

TEST(HypothesesTest, RejectsBadDefaultPyramidSides) {
  EXPECT_TRUE(Refused(Edited(R"("pyramid_sides": 8)", R"("pyramid_sides": 2)"),
                      {"defaults.pyramid_sides", "[3, 256]"}));
}

TEST(HypothesesTest, RejectsTangentParallelToNormal) {
  EXPECT_TRUE(Refused(Edited("[0, 1, 0]", "[1.2, 0, 1.6]"),  // 2 n
                      {std::string(kLastContact) + ".tangent", "parallel"}));
  EXPECT_TRUE(Refused(Edited("[0, 1, 0]", "[0, 0, 0]"),
                      {std::string(kLastContact) + ".tangent", "parallel"}));
}

TEST(HypothesesTest, RejectsTangentOfWrongLength) {
  EXPECT_TRUE(Refused(Edited("[0, 1, 0]", "[0, 1, 0, 0]"),
                      {std::string(kLastContact) + ".tangent", "array of 3 numbers"}));
}

TEST(HypothesesTest, RejectsTangentThatCannotBeNormalised) {
  // |t| overflows (or underflows) a double: normalising it would give a zero direction.
  EXPECT_TRUE(Refused(Edited("[0, 1, 0]", "[0, 1e300, 1e300]"),
                      {std::string(kLastContact) + ".tangent", "normalise"}));
  EXPECT_TRUE(Refused(Edited("[0, 1, 0]", "[0, 1e-300, 0]"),
                      {std::string(kLastContact) + ".tangent", "normalise"}));
}

TEST(HypothesesTest, AcceptsFrictionlessContactWithOneGenerator) {
  const std::vector<ContactFormation> formations =
      LoadHypotheses(File(OneContact(std::string(kPointNormal) + R"(, "mu": 0)")));
  ASSERT_EQ(formations.size(), 1u);
  EXPECT_EQ(formations[0].contacts()[0].mu, 0.0);
  EXPECT_EQ(formations[0].generator_count(), 1);
  EXPECT_EQ(MakeSpanForm(formations[0]).generators.cols(), 1);
}

TEST(HypothesesTest, FrictionlessDefaultsApply) {
  const std::vector<ContactFormation> formations = LoadHypotheses(
      File(OneContact(kPointNormal, R"("defaults": { "mu": 0, "pyramid_sides": 3 },)")));
  EXPECT_EQ(formations[0].contacts()[0].mu, 0.0);
  EXPECT_EQ(formations[0].contacts()[0].pyramid_sides, 3);
  EXPECT_EQ(formations[0].generator_count(), 1);
}

TEST(HypothesesTest, RejectsFieldsOfWrongType) {
  EXPECT_TRUE(
      Refused(Edited(R"("defaults": { "mu": 0.3, "pyramid_sides": 8 })", R"("defaults": [0.3, 8])"),
              {"defaults", "must be an object", "array"}));
  EXPECT_TRUE(Refused(Edited(R"("mu": 0.5)", R"("mu": true)"),
                      {"hypotheses[1].contacts[0].mu", "must be a number", "boolean"}));
  EXPECT_TRUE(Refused(Edited(R"("mu": 0.5)", R"("mu": null)"),
                      {"hypotheses[1].contacts[0].mu", "must be a number", "null"}));
}

}  // namespace
}  // namespace cfid
