// Sensor readings from the command line (--wrench) and from CSV files (SPEC §4): a header naming
// fx,fy,fz,mx,my,mz in any order (other columns ignored), one reading per non-empty line; bad
// input is refused with a one-line cfid::Error naming the file (or the option) and the line.

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/io/readings.hpp"
#include "cfid/model/wrench.hpp"
#include "support/eigen_compare.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::CompareMatrices;
using testing::TestPath;
using testing::ThrowsErrorWith;
using testing::WriteTestFile;

// The values are decimal literals parsed by strtod, so they must match exactly.
constexpr double kTolerance = 0;

Wrench W(double fx, double fy, double fz, double mx, double my, double mz) {
  return (Wrench() << fx, fy, fz, mx, my, mz).finished();
}

std::string Csv(const std::string& text) { return WriteTestFile("readings.csv", text); }

// Whether loading the CSV `text` is refused with a message holding the file path and every part.
::testing::AssertionResult Refused(const std::string& text, std::vector<std::string> parts) {
  const std::string path = Csv(text);
  parts.push_back(path);
  return ThrowsErrorWith([&] { (void)LoadReadingsCsv(path); }, parts);
}

// Whether ParseWrench(text, "--wrench") is refused with "--wrench" and every part in the message.
::testing::AssertionResult WrenchRefused(const std::string& text, std::vector<std::string> parts) {
  parts.push_back("--wrench");
  return ThrowsErrorWith([&] { (void)ParseWrench(text, "--wrench"); }, parts);
}

constexpr const char* kHeader = "fx,fy,fz,mx,my,mz\n";

TEST(ReadingsTest, LoadsThePaperReading) {
  const std::string path = Csv(std::string(kHeader) +
                               "-2.3763,-0.9345,-38.9998,2.3798,11.4358,8.1665\n");
  const std::vector<Wrench> readings = LoadReadingsCsv(path);
  ASSERT_EQ(readings.size(), 1u);
  EXPECT_TRUE(CompareMatrices(readings[0], W(-2.3763, -0.9345, -38.9998, 2.3798, 11.4358, 8.1665),
                              kTolerance));
}

TEST(ReadingsTest, LoadsTheBundledExamples) {
  for (const char* name : {"reading-face-face.csv", "reading-vertex-face.csv"}) {
    const std::vector<Wrench> readings =
        LoadReadingsCsv(std::string(CFID_SOURCE_DIR) + "/examples/paper/" + name);
    EXPECT_EQ(readings.size(), 1u) << name;
  }
}

// Columns in another order, an extra time stamp column `t` first and one in the middle, and no
// newline after the last line.
TEST(ReadingsTest, HeaderInAnyOrderWithExtraColumns) {
  const std::string path = Csv(
      "t,mz,my,mx,label,fz,fy,fx\n"
      "0.000,6,5,4,a,3,2,1\n"
      "0.001,-6.5,-5.5,-4.5,b,-3.5,-2.5,-1.5");
  const std::vector<Wrench> readings = LoadReadingsCsv(path);
  ASSERT_EQ(readings.size(), 2u);
  EXPECT_TRUE(CompareMatrices(readings[0], W(1, 2, 3, 4, 5, 6), kTolerance));
  EXPECT_TRUE(CompareMatrices(readings[1], W(-1.5, -2.5, -3.5, -4.5, -5.5, -6.5), kTolerance));
}

// Spaces and tabs around fields, Windows line endings, exponents and a UTF-8 byte order mark
// (as spreadsheet exports write) are accepted.
TEST(ReadingsTest, AcceptsSpacesCrLfExponentsAndByteOrderMark) {
  const std::string path = Csv(
      "\xEF\xBB\xBF fx , fy,\tfz,mx ,my,mz\r\n"
      " 1 ,\t2, 3e0 ,+4,5.0E+0, 6 \r\n");
  const std::vector<Wrench> readings = LoadReadingsCsv(path);
  ASSERT_EQ(readings.size(), 1u);
  EXPECT_TRUE(CompareMatrices(readings[0], W(1, 2, 3, 4, 5, 6), kTolerance));
}

// Blank and whitespace-only lines are skipped, and later line numbers still count them.
TEST(ReadingsTest, SkipsBlankLines) {
  const std::string path = Csv(std::string(kHeader) +
                               "\n"
                               "1,2,3,4,5,6\n"
                               "   \n"
                               "\t\r\n"
                               "7,8,9,10,11,12\n"
                               "\n\n");
  const std::vector<Wrench> readings = LoadReadingsCsv(path);
  ASSERT_EQ(readings.size(), 2u);
  EXPECT_TRUE(CompareMatrices(readings[0], W(1, 2, 3, 4, 5, 6), kTolerance));
  EXPECT_TRUE(CompareMatrices(readings[1], W(7, 8, 9, 10, 11, 12), kTolerance));

  EXPECT_TRUE(Refused(std::string(kHeader) + "\n1,2,3,4,5,6\n\n1,2,3,4,5\n", {"line 5"}));
}

// A number below the smallest double is a finite number: it reads as the nearest double.
TEST(ReadingsTest, UnderflowReadsAsNearestDouble) {
  const std::string path = Csv(std::string(kHeader) + "1e-400,-1e-400,4.9e-324,1e-310,0,-0\n");
  const std::vector<Wrench> readings = LoadReadingsCsv(path);
  ASSERT_EQ(readings.size(), 1u);
  EXPECT_EQ(readings[0][0], 0.0);
  EXPECT_EQ(readings[0][1], 0.0);
  EXPECT_GT(readings[0][2], 0.0);
  EXPECT_GT(readings[0][3], 0.0);
}

TEST(ReadingsTest, MissingColumnIsRefused) {
  EXPECT_TRUE(Refused("fx,fy,fz,mx,my\n1,2,3,4,5\n", {"line 1", "mz"}));
  EXPECT_TRUE(Refused("t,fx,fy,fz,mx,mz\n0,1,2,3,4,5\n", {"line 1", "my"}));
  // Column names are exact: case and spelling matter.
  EXPECT_TRUE(Refused("Fx,fy,fz,mx,my,mz\n1,2,3,4,5,6\n", {"line 1", "fx"}));
  // A file without a header: the first reading is not one.
  EXPECT_TRUE(Refused("1,2,3,4,5,6\n", {"line 1", "fx"}));
}

TEST(ReadingsTest, DuplicateColumnIsRefused) {
  EXPECT_TRUE(Refused("fx,fy,fz,mx,my,mz,fy\n1,2,3,4,5,6,7\n", {"line 1", "fy", "twice"}));
}

TEST(ReadingsTest, WrongFieldCountNamesTheLine) {
  EXPECT_TRUE(Refused(std::string(kHeader) + "1,2,3,4,5,6\n1,2,3,4,5\n", {"line 3", "5 fields"}));
  EXPECT_TRUE(Refused(std::string(kHeader) + "1,2,3,4,5,6,7\n", {"line 2", "7 fields"}));
  EXPECT_TRUE(Refused(std::string(kHeader) + "1,2,3,4,5,6,\n", {"line 2", "7 fields"}));
  // With an extra column, a line must still have every column of the header.
  EXPECT_TRUE(Refused("t,fx,fy,fz,mx,my,mz\n1,2,3,4,5,6\n", {"line 2", "6 fields"}));
}

TEST(ReadingsTest, NonNumberIsRefused) {
  EXPECT_TRUE(Refused(std::string(kHeader) + "1,2,abc,4,5,6\n", {"line 2", "fz", "abc"}));
  EXPECT_TRUE(Refused(std::string(kHeader) + "1,2,3,4,5,6\n1,2,3,4,5,6x\n", {"line 3", "mz"}));
  EXPECT_TRUE(Refused(std::string(kHeader) + "1,,3,4,5,6\n", {"line 2", "fy"}));
  EXPECT_TRUE(Refused(std::string(kHeader) + "1,2,3,4 5,5,6\n", {"line 2", "mx"}));
  // A semicolon-separated line (a European spreadsheet export) is one field.
  EXPECT_TRUE(Refused(std::string(kHeader) + "1;2;3;4;5;6\n", {"line 2"}));
}

TEST(ReadingsTest, NonFiniteValuesAreRefused) {
  for (const char* value : {"nan", "NaN", "-nan", "inf", "-inf", "Infinity", "1e999", "-1e999"}) {
    SCOPED_TRACE(value);
    EXPECT_TRUE(Refused(std::string(kHeader) + "1,2,3," + value + ",5,6\n",
                        {"line 2", "mx", "finite"}));
  }
}

TEST(ReadingsTest, EmptyFileIsRefused) {
  EXPECT_TRUE(Refused("", {"empty"}));
}

TEST(ReadingsTest, MissingFileIsRefused) {
  const std::string path = TestPath("no-such-file.csv");
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)LoadReadingsCsv(path); }, {path, "cannot open"}));
}

// A read error is reported as one, not as an empty file.
TEST(ReadingsTest, DirectoryIsRefused) {
  const std::string path = testing::TestDir();
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)LoadReadingsCsv(path); }, {path, "cannot read"}));
}

TEST(ReadingsTest, HeaderOnlyGivesNoReadings) {
  EXPECT_TRUE(LoadReadingsCsv(Csv(kHeader)).empty());
  EXPECT_TRUE(LoadReadingsCsv(Csv("fx,fy,fz,mx,my,mz")).empty());
}

TEST(ReadingsTest, ParseWrenchReadsSixNumbers) {
  EXPECT_TRUE(CompareMatrices(ParseWrench("1,2,3,4,5,6", "--wrench"), W(1, 2, 3, 4, 5, 6),
                              kTolerance));
  EXPECT_TRUE(CompareMatrices(ParseWrench(" -2.3763, -0.9345,-38.9998 ,2.3798,1.14358e1,8.1665",
                                          "--wrench"),
                              W(-2.3763, -0.9345, -38.9998, 2.3798, 11.4358, 8.1665), kTolerance));
}

TEST(ReadingsTest, ParseWrenchRefusesWrongFieldCount) {
  EXPECT_TRUE(WrenchRefused("1,2,3,4,5", {"6", "5 fields"}));
  EXPECT_TRUE(WrenchRefused("1,2,3,4,5,6,7", {"6", "7 fields"}));
  EXPECT_TRUE(WrenchRefused("1,2,3,4,5,6,", {"7 fields"}));
  EXPECT_TRUE(WrenchRefused("", {"1 fields"}));
  EXPECT_TRUE(WrenchRefused("1 2 3 4 5 6", {"1 fields"}));
}

TEST(ReadingsTest, ParseWrenchRefusesNonNumbers) {
  EXPECT_TRUE(WrenchRefused("1,2,x,4,5,6", {"fz", "\"x\""}));
  EXPECT_TRUE(WrenchRefused("1,2,3,4,5,", {"mz"}));
  EXPECT_TRUE(WrenchRefused("1,2,3,4,5,6N", {"mz"}));
  for (const char* value : {"nan", "inf", "-inf", "1e999"}) {
    SCOPED_TRACE(value);
    EXPECT_TRUE(WrenchRefused(std::string("1,") + value + ",3,4,5,6", {"fy", "finite"}));
  }
}

// The option name is the caller's: it appears as given.
TEST(ReadingsTest, ParseWrenchNamesTheCallersContext) {
  EXPECT_TRUE(ThrowsErrorWith([] { (void)ParseWrench("1,2", "reading 3"); }, {"reading 3"}));
}

}  // namespace
}  // namespace cfid

namespace cfid {
namespace {

// The stream reader is what LoadReadingsCsv reads files with: the same readings, one at a time,
// with the line number of each (blank lines skipped), and the same refusals.
TEST(ReadingsCsvStreamTest, ReadsOneReadingAtATimeWithItsLine) {
  std::istringstream in("t,fx,fy,fz,mx,my,mz\n0,1,2,3,4,5,6\n\n1,-1,-2,-3,-4,-5,-6\n");
  ReadingsCsvStream stream(in, "sensor pipe");
  const std::optional<Wrench> first = stream.Next();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(*first, (Wrench() << 1, 2, 3, 4, 5, 6).finished());
  EXPECT_EQ(stream.line(), 2u);
  const std::optional<Wrench> second = stream.Next();
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(*second, -(Wrench() << 1, 2, 3, 4, 5, 6).finished());
  EXPECT_EQ(stream.line(), 4u);
  EXPECT_FALSE(stream.Next().has_value());
}

TEST(ReadingsCsvStreamTest, RefusesABadLineNamingTheStream) {
  std::istringstream in("fx,fy,fz,mx,my,mz\n1,2,3,4,5,6\n1,2,3\n");
  ReadingsCsvStream stream(in, "sensor pipe");
  ASSERT_TRUE(stream.Next().has_value());
  EXPECT_TRUE(testing::ThrowsErrorWith([&] { (void)stream.Next(); }, {"sensor pipe: line 3", "3 fields"}));
  std::istringstream no_columns("a,b\n1,2\n");
  EXPECT_TRUE(testing::ThrowsErrorWith([&] { ReadingsCsvStream s(no_columns, "sensor pipe"); },
                                       {"sensor pipe: line 1", "fx"}));
}

}  // namespace
}  // namespace cfid
