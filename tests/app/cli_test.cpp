// The cfid command line as a real process (SPEC §4): a bad input or usage gives exit status 2
// and exactly one stderr line `cfid: error: ...` naming the file and the field, leaves an
// existing output file untouched, and never crashes; good input compiles and inspects.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
// Header-only (from the system include path): only to check that `inspect --json` is JSON.
#include <nlohmann/json.hpp>

#include "support/run_cfid.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::ReadTestFile;
using testing::TestPath;
using testing::WriteTestFile;

constexpr double kTolerance = 1e-9;  // unit norm of the printed face-form rows

const std::string kPaperHypotheses =
    std::string(CFID_SOURCE_DIR) + "/examples/paper/hypotheses.json";

using testing::Describe;
using testing::FailsWith;
using testing::Outcome;
using testing::RunCfid;

// Whether compiling the hypotheses `text` fails cleanly naming the file and `parts`, leaving an
// existing output file byte for byte as it was.
::testing::AssertionResult CompileFailsWith(const std::string& text,
                                            std::vector<std::string> parts) {
  const std::string input = WriteTestFile("hypotheses.json", text);
  const std::string before = "an existing library file\n";
  const std::string output = WriteTestFile("existing.cfidlib", before);
  parts.push_back(input);
  ::testing::AssertionResult result = FailsWith({"compile", input, "-o", output}, parts);
  if (result && ReadTestFile(output) != before) {
    return ::testing::AssertionFailure() << "the existing output file was changed";
  }
  return result;
}

// A one-hypothesis file whose only contact has the JSON members `members`.
std::string OneContact(const std::string& members) {
  return R"({ "format": "cfid-hypotheses/1", "hypotheses": [ { "name": "h", "contacts": [ { )" +
         members + " } ] } ] }";
}

// Compiles the paper's example into the test's folder and returns the library path.
std::string CompilePaper() {
  const std::string library = TestPath("paper.cfidlib");
  const Outcome o = RunCfid({"compile", kPaperHypotheses, "-o", library});
  EXPECT_TRUE(o.exited && o.status == 0) << Describe({"compile", kPaperHypotheses}, o);
  return library;
}

TEST(CliTest, CompileOfThePaperExampleSucceeds) {
  const std::string library = CompilePaper();
  EXPECT_FALSE(ReadTestFile(library).empty());
  // Atomic save: only the library (and this harness's output files) in the folder.
  EXPECT_EQ(testing::ListDir(testing::TestDir()),
            (std::vector<std::string>{"paper.cfidlib", "stderr.txt", "stdout.txt"}));
}

TEST(CliTest, InspectJsonPrintsNineHypothesesWithUnitRows) {
  const std::string library = CompilePaper();
  const Outcome o = RunCfid({"inspect", library, "--json"});
  ASSERT_TRUE(o.exited && o.status == 0) << Describe({"inspect", library, "--json"}, o);
  EXPECT_EQ(o.err, "");
  nlohmann::json json;
  ASSERT_NO_THROW(json = nlohmann::json::parse(o.out)) << o.out;
  ASSERT_TRUE(json.contains("hypotheses"));
  const nlohmann::json& hypotheses = json["hypotheses"];
  ASSERT_TRUE(hypotheses.is_array());
  ASSERT_EQ(hypotheses.size(), 9u);
  for (const nlohmann::json& h : hypotheses) {
    for (const char* key : {"name", "dimension", "generators", "inequalities", "equalities"}) {
      ASSERT_TRUE(h.contains(key)) << key << " missing in " << h.dump();
    }
    ASSERT_TRUE(h["name"].is_string());
    SCOPED_TRACE(h["name"].get<std::string>());
    ASSERT_TRUE(h["dimension"].is_number_integer());
    const int dimension = h["dimension"].get<int>();
    EXPECT_GE(dimension, 1);
    EXPECT_LE(dimension, 6);
    EXPECT_EQ(static_cast<int>(h["equalities"].size()), 6 - dimension);
    EXPECT_FALSE(h["generators"].empty());
    EXPECT_FALSE(h["inequalities"].empty());
    for (const char* rows : {"generators", "inequalities", "equalities"}) {
      ASSERT_TRUE(h[rows].is_array());
      for (const nlohmann::json& row : h[rows]) {
        ASSERT_TRUE(row.is_array());
        ASSERT_EQ(row.size(), 6u) << rows;
        double squared = 0;
        for (const nlohmann::json& x : row) {
          ASSERT_TRUE(x.is_number()) << rows;
          squared += x.get<double>() * x.get<double>();
        }
        if (std::string(rows) != "generators") {
          EXPECT_NEAR(std::sqrt(squared), 1.0, kTolerance) << rows;
        }
      }
    }
  }
  EXPECT_EQ(hypotheses[0]["name"], "face-face");
  // The nesting: face-face contains the eight others, each vertex-face lies in face-face and the
  // two edge-faces at its corner.
  EXPECT_EQ(hypotheses[0]["contains"].size(), 8u);
  EXPECT_TRUE(hypotheses[0]["inside"].empty());
  for (const nlohmann::json& h : hypotheses) {
    if (h["name"] != "vertex-face-x+y-") continue;
    EXPECT_EQ(h["inside"], nlohmann::json({"face-face", "edge-face-x+", "edge-face-y-"}));
    EXPECT_TRUE(h["contains"].empty());
    // Its neighbours: the formations whose contacts hold its corner.
    EXPECT_EQ(h["neighbours"], nlohmann::json({"face-face", "edge-face-x+", "edge-face-y-"}));
  }
  EXPECT_EQ(hypotheses[0]["neighbours"].size(), 8u);
}

TEST(CliTest, InspectSummaryPrintsALinePerHypothesis) {
  const std::string library = CompilePaper();
  const Outcome o = RunCfid({"inspect", library, "--format", "summary"});
  ASSERT_TRUE(o.exited && o.status == 0) << Describe({"inspect", library, "--format", "summary"}, o);
  std::vector<std::string> lines;
  for (std::size_t start = 0, end; (end = o.out.find('\n', start)) != std::string::npos; start = end + 1) {
    lines.push_back(o.out.substr(start, end - start));
  }
  ASSERT_EQ(lines.size(), 11u) << o.out;  // a title, the column names, nine hypotheses
  EXPECT_EQ(lines[1], "contacts  dimension  generators  inequalities  equalities  arithmetic  name");
  EXPECT_EQ(lines[2], "       4          6          32           132           0  exact       face-face");
  EXPECT_EQ(lines[10], "       1          3           8             8           3  exact       vertex-face-x-y-");
  const Outcome one = RunCfid({"inspect", library, "--format", "summary", "--hypothesis", "edge-face-x+"});
  EXPECT_NE(one.out.find("       2          5          16            36           1  exact       edge-face-x+\n"),
            std::string::npos)
      << one.out;
}

TEST(CliTest, InspectWritesOneConeInCddlibsFormats) {
  const std::string library = CompilePaper();
  const std::string prefix = TestPath("edge-face");
  const std::vector<std::string> args = {"inspect", library, "--hypothesis", "edge-face-x+", "--format", "cdd",
                                         "-o", prefix};
  const Outcome o = RunCfid(args);
  ASSERT_TRUE(o.exited && o.status == 0) << Describe(args, o);
  EXPECT_EQ(o.out, "");
  const std::string ine = ReadTestFile(prefix + ".ine"), ext = ReadTestFile(prefix + ".ext");
  // A 5-dimensional cone: 36 facets and one equality, the 37th row (tests/offline/cdd_format_test.cpp
  // reads such files back with cddlib).
  EXPECT_EQ(ine.rfind("* cfid: face form", 0), 0u) << ine;
  EXPECT_NE(ine.find("\nH-representation\nlinearity 1 37\nbegin\n 37 7 rational\n"), std::string::npos) << ine;
  EXPECT_NE(ext.find("\nV-representation\nbegin\n 16 7 rational\n"), std::string::npos) << ext;
  EXPECT_EQ(ine.substr(ine.size() - 4), "end\n");
  EXPECT_EQ(ext.substr(ext.size() - 4), "end\n");
}

TEST(CliTest, InspectRefusesABadHypothesisOrFormat) {
  const std::string library = CompilePaper();
  const std::string prefix = TestPath("cone");
  EXPECT_TRUE(FailsWith({"inspect", library, "--hypothesis", "nope"}, {library, "--hypothesis", "nope"}));
  EXPECT_TRUE(FailsWith({"inspect", library, "--hypothesis", "nope", "--format", "cdd", "-o", prefix},
                        {"--hypothesis", "nope"}));
  EXPECT_TRUE(FailsWith({"inspect", library, "--format", "cdd", "-o", prefix}, {"--format cdd", "--hypothesis"}));
  EXPECT_TRUE(FailsWith({"inspect", library, "--format", "cdd", "--hypothesis", "face-face"}, {"--format cdd", "-o"}));
  EXPECT_TRUE(FailsWith({"inspect", library, "--format", "xml"}, {"--format", "xml"}));
  EXPECT_TRUE(FailsWith({"inspect", library, "--json", "--format", "cdd"}, {"--json", "--format"}));
  EXPECT_TRUE(FailsWith({"inspect", library, "-o", prefix}, {"-o", "--format cdd"}));
  EXPECT_TRUE(FailsWith({"inspect", library, "--hypothesis", "face-face", "--format", "cdd", "-o",
                         TestPath("missing-folder/cone")},
                        {"missing-folder/cone.ine"}));
  EXPECT_EQ(testing::ListDir(testing::TestDir()),
            (std::vector<std::string>{"paper.cfidlib", "stderr.txt", "stdout.txt"}));
}

TEST(CliTest, InspectTextSucceeds) {
  const std::string library = CompilePaper();
  const Outcome o = RunCfid({"inspect", library});
  ASSERT_TRUE(o.exited && o.status == 0) << Describe({"inspect", library}, o);
  EXPECT_NE(o.out.find("9 hypotheses"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("face-face"), std::string::npos);
  EXPECT_NE(o.out.find("contains (cones inside this one) (8):"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("inside (cones that contain this one) (3):"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("neighbours (formations it changes to) (8):"), std::string::npos) << o.out;
}

TEST(CliTest, HelpExitsZero) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--help"}, {"compile", "--help"}, {"inspect", "--help"}}) {
    const Outcome o = RunCfid(args);
    EXPECT_TRUE(o.exited && o.status == 0) << Describe(args, o);
    EXPECT_NE(o.out.find("Usage"), std::string::npos) << o.out;
  }
}

TEST(CliTest, UnknownOptionIsAUsageError) {
  EXPECT_TRUE(
      FailsWith({"compile", kPaperHypotheses, "-o", TestPath("x"), "--bogus"}, {"--bogus"}));
  EXPECT_TRUE(FailsWith({"inspect", TestPath("x"), "--bogus"}, {"--bogus"}));
}

TEST(CliTest, MissingArgumentIsAUsageError) {
  EXPECT_TRUE(FailsWith({"compile", kPaperHypotheses}, {"--output", "required"}));
  EXPECT_TRUE(FailsWith({"compile"}, {"hypotheses", "required"}));
  EXPECT_TRUE(FailsWith({"compile", kPaperHypotheses, "-o"}, {"--output"}));
  EXPECT_TRUE(FailsWith({"inspect"}, {"library", "required"}));
}

TEST(CliTest, MissingSubcommandIsAUsageError) {
  EXPECT_TRUE(FailsWith({}, {"subcommand"}));
  EXPECT_TRUE(FailsWith({"frobnicate"}, {}));
}

TEST(CliTest, BadArithmeticIsAUsageError) {
  EXPECT_TRUE(FailsWith({"compile", kPaperHypotheses, "-o", TestPath("x"), "--arithmetic", "fuzzy"},
                        {"--arithmetic", "fuzzy"}));
}

TEST(CliTest, CompileRejectsMissingFile) {
  const std::string missing = TestPath("missing.json");
  const std::string output = WriteTestFile("existing.cfidlib", "old");
  EXPECT_TRUE(FailsWith({"compile", missing, "-o", output}, {missing, "cannot open"}));
  EXPECT_EQ(ReadTestFile(output), "old");
}

TEST(CliTest, CompileRejectsDirectory) {
  const std::string output = WriteTestFile("existing.cfidlib", "old");
  EXPECT_TRUE(FailsWith({"compile", testing::TestDir(), "-o", output}, {"cannot read"}));
  EXPECT_EQ(ReadTestFile(output), "old");
}

TEST(CliTest, CompileRejectsMalformedJson) {
  EXPECT_TRUE(CompileFailsWith("{\n  \"format\": \"cfid-hypotheses/1\"\n  \"hypotheses\": []\n}",
                               {"invalid JSON", "line 3", "column"}));
}

TEST(CliTest, CompileRejectsWrongFormat) {
  EXPECT_TRUE(CompileFailsWith(R"({ "format": "cfid-sensor/1", "hypotheses": [] })",
                               {"format", "cfid-hypotheses/1"}));
}

TEST(CliTest, CompileRejectsUnknownField) {
  EXPECT_TRUE(CompileFailsWith(
      OneContact(R"("type": "B", "point": [0, 0, 0], "normal": [0, 0, 1], "mu": 0.3,
                    "pyramid_side": 4)"),
      {"hypotheses[0].contacts[0]", "unknown field \"pyramid_side\""}));
}

TEST(CliTest, CompileRejectsNonUnitNormal) {
  EXPECT_TRUE(CompileFailsWith(
      OneContact(R"("type": "B", "point": [0, 0, 0], "normal": [0, 0, 2], "mu": 0.3)"),
      {"hypotheses[0].contacts[0].normal", "not unit length"}));
}

TEST(CliTest, CompileRejectsNonFiniteNumber) {
  EXPECT_TRUE(CompileFailsWith(
      OneContact(R"("type": "B", "point": [0, 0, 1e999], "normal": [0, 0, 1], "mu": 0.3)"),
      {"hypotheses[0].contacts[0].point[2]", "finite"}));
}

TEST(CliTest, CompileRejectsHugeMu) {
  // Used to die of SIGFPE in the exact conversion.
  EXPECT_TRUE(CompileFailsWith(
      OneContact(R"("type": "B", "point": [0, 0, 0], "normal": [0, 0, 1], "mu": 1e300)"),
      {"hypotheses[0].contacts[0].mu", "too large"}));
}

TEST(CliTest, CompileRejectsDuplicateName) {
  const std::string h =
      R"({ "name": "twin", "contacts": [ { "type": "B", "point": [0, 0, 0], "normal": [0, 0, 1],
                                           "mu": 0.3 } ] })";
  EXPECT_TRUE(CompileFailsWith(
      R"({ "format": "cfid-hypotheses/1", "hypotheses": [ )" + h + ", " + h + " ] }",
      {"hypotheses[1].name", "duplicate", "twin"}));
}

TEST(CliTest, CompileRejectsNameWithNewline) {
  EXPECT_TRUE(CompileFailsWith(
      R"({ "format": "cfid-hypotheses/1", "hypotheses": [ { "name": "a\nb", "contacts": [
           { "type": "B", "point": [0, 0, 0], "normal": [0, 0, 1], "mu": 0.3 } ] } ] })",
      {"hypotheses[0].name", "control characters"}));
}

TEST(CliTest, CompileToMissingDirectoryFails) {
  const std::string output = TestPath("no-such-dir") + "/library.cfidlib";
  EXPECT_TRUE(FailsWith({"compile", kPaperHypotheses, "-o", output}, {output, "cannot"}));
}

// The output is checked before the compile: a formation over --max-contacts would fail it, and
// the error is the output's. A folder as the output is refused too (the rename would fail).
TEST(CliTest, CompileRefusesAnOutputItCannotWriteBeforeCompiling) {
  const std::string output = TestPath("no-such-dir") + "/library.cfidlib";
  EXPECT_TRUE(FailsWith({"compile", kPaperHypotheses, "-o", output, "--max-contacts", "1"},
                        {output, "cannot create a file beside it"}));
  const std::string folder = TestPath("a-folder");
  std::filesystem::create_directories(folder);
  EXPECT_TRUE(FailsWith({"compile", kPaperHypotheses, "-o", folder, "--max-contacts", "1"},
                        {folder, "Is a directory"}));
  EXPECT_TRUE(std::filesystem::is_empty(folder));
}

TEST(CliTest, InspectRejectsMissingFile) {
  const std::string missing = TestPath("missing.cfidlib");
  EXPECT_TRUE(FailsWith({"inspect", missing}, {missing, "cannot open"}));
}

TEST(CliTest, InspectRejectsForeignFile) {
  EXPECT_TRUE(FailsWith({"inspect", kPaperHypotheses}, {kPaperHypotheses, "not a cfid library"}));
}

TEST(CliTest, InspectRejectsCorruptLibrary) {
  std::string bytes = ReadTestFile(CompilePaper());
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x40);
  const std::string corrupt = WriteTestFile("corrupt.cfidlib", bytes);
  EXPECT_TRUE(FailsWith({"inspect", corrupt, "--json"}, {corrupt, "checksum"}));
}

TEST(CliTest, InspectRejectsTruncatedLibrary) {
  const std::string bytes = ReadTestFile(CompilePaper());
  const std::string truncated =
      WriteTestFile("truncated.cfidlib", bytes.substr(0, bytes.size() - 9));
  EXPECT_TRUE(FailsWith({"inspect", truncated}, {truncated, "truncated"}));
}

// Every 97th single-byte change and truncation of a small library (two formations: a pyramid; a
// tangent, a frictionless contact and their dominant-contact cones), through the real commands:
// cfid inspect and cfid identify each refuse it with exit status 2 and one error line naming the
// file (library_test checks every one through Library::Load).
TEST(CliTest, DamagedLibrariesAreRefusedByInspectAndIdentify) {
  const std::string hypotheses = WriteTestFile("two.json", R"({ "format": "cfid-hypotheses/1", "hypotheses": [
      { "name": "vertex-face", "contacts": [
          { "type": "B", "point": [1.25, -4.12, -5], "normal": [0, 0, 1], "mu": 0.3, "pyramid_sides": 4 } ] },
      { "name": "mixed", "contacts": [
          { "type": "A", "point": [-1.25, 4.12, -5], "normal": [0.6, 0, 0.8], "mu": 0.2, "pyramid_sides": 4,
            "tangent": [0, 1, 0] },
          { "type": "C", "point": [0.5, 0.5, 1], "normal": [0, -1, 0], "mu": 0 } ] } ] })");
  const std::string library = TestPath("two.cfidlib");
  ASSERT_TRUE(RunCfid({"compile", hypotheses, "-o", library}).status == 0);
  const std::string bytes = ReadTestFile(library);
  const std::string sensor = std::string(CFID_SOURCE_DIR) + "/examples/paper/sensor-face-face.json";
  const auto refused = [&](const std::string& damaged) {
    const std::string path = WriteTestFile("damaged.cfidlib", damaged);
    EXPECT_TRUE(FailsWith({"inspect", path}, {path}));
    EXPECT_TRUE(FailsWith({"identify", path, "--sensor", sensor, "--wrench", "0,0,-10,0,0,0"}, {path}));
  };
  for (std::size_t at = 0; at < bytes.size(); at += 97) {
    SCOPED_TRACE(at);
    std::string changed = bytes;
    changed[at] = static_cast<char>(changed[at] ^ 0x80);
    refused(changed);
    refused(bytes.substr(0, at));
  }
}

// Exit status exactly 2, never a signal or another status, whatever the bytes.
void ExpectCleanFailure(const std::vector<std::string>& args) {
  const Outcome o = RunCfid(args);
  EXPECT_TRUE(o.exited && o.status == 2) << Describe(args, o);
  EXPECT_EQ(o.err.rfind("cfid: error:", 0), 0u) << o.err;
  EXPECT_EQ(o.err.find('\n'), o.err.size() - 1) << o.err;
}

TEST(CliTest, CompileNeverCrashesOnGarbage) {
  std::mt19937 random(20240601);
  std::vector<std::string> garbage = {
      "",
      std::string(100000, '['),
      std::string(100000, '[') + std::string(100000, ']'),
      std::string(1000, '{'),
      std::string("{\"format\":\"cfid-hypotheses/1\",\"hypotheses\":") + std::string(50000, '[') +
          std::string(50000, ']') + "}",
      std::string("\0\0\0\0", 4),
      "\xff\xfe\"\x80\"",
      OneContact(R"("type": "B", "point": [0, 0, 0], "normal": [0, 0, 1], "mu": 0.3,
                    "pyramid_sides": 99999999999999999999999999999)"),
      OneContact(R"("type": "B", "point": [0, 0, 0], "normal": [0, 0, 1], "mu": 0.3,
                    "pyramid_sides": 2147483648)"),
      OneContact(R"("type": "B", "point": [1.7e308, -1.7e308, 1.7e308], "normal": [0, 0, -1],
                    "mu": 0.3)"),
      OneContact(R"("type": "B", "point": [0, 0, 0], "normal": [0, 0, 1], "mu": 1.7e308)"),
      OneContact(R"("type": "B", "point": [0, 0, 0], "normal": [0, 0, 1], "mu": 0.3,
                    "tangent": [1e308, 1e308, 0])"),
  };
  for (int i = 0; i < 8; ++i) {
    std::string bytes(1 + random() % 4096, '\0');
    for (char& c : bytes) c = static_cast<char>(random());
    garbage.push_back(bytes);
  }
  const std::string output = WriteTestFile("existing.cfidlib", "old");
  for (std::size_t i = 0; i < garbage.size(); ++i) {
    SCOPED_TRACE("garbage input " + std::to_string(i));
    const std::string input = WriteTestFile("garbage.json", garbage[i]);
    ExpectCleanFailure({"compile", input, "-o", output});
    for (const char* arithmetic : {"exact", "floating"}) {
      ExpectCleanFailure({"compile", input, "-o", output, "--arithmetic", arithmetic});
    }
  }
  EXPECT_EQ(ReadTestFile(output), "old");
}

TEST(CliTest, InspectNeverCrashesOnGarbage) {
  const std::string library = ReadTestFile(CompilePaper());
  std::mt19937 random(20240602);
  std::vector<std::string> garbage = {"", std::string("CFIDLIB\0", 8), library + "x"};
  for (std::size_t size = 0; size < library.size(); size += 1 + library.size() / 40) {
    garbage.push_back(library.substr(0, size));  // truncated
  }
  for (int i = 0; i < 8; ++i) {
    std::string bytes(1 + random() % 4096, '\0');
    for (char& c : bytes) c = static_cast<char>(random());
    garbage.push_back(bytes);
    std::string flipped = library;  // one damaged byte
    flipped[random() % flipped.size()] ^= static_cast<char>(1 + random() % 255);
    garbage.push_back(flipped);
  }
  for (std::size_t i = 0; i < garbage.size(); ++i) {
    SCOPED_TRACE("garbage library " + std::to_string(i));
    const std::string path = WriteTestFile("garbage.cfidlib", garbage[i]);
    ExpectCleanFailure({"inspect", path});
    ExpectCleanFailure({"inspect", path, "--json"});
  }
}

}  // namespace
}  // namespace cfid
