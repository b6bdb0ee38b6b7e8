// `cfid identify` as a real process (SPEC §3–§4) on the paper's example (examples/paper/): one
// JSON object per reading per line, ranked best first; --wrench and a one-line CSV agree; a seed
// reproduces the output; the LP route (--hypotheses, no library) agrees with the compiled route;
// bad input gives exit status 2 and one stderr line `cfid: error: ...`; nothing kills it.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_cfid.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using nlohmann::json;
using testing::ReadTestFile;
using testing::TestPath;
using testing::WriteTestFile;

// The LP route and the face-form route compute d_min with different solvers on the same cone;
// they agree to this relative accuracy (in error-box units, d_min is of order 1 here).
constexpr double kTolerance = 1e-6;

const std::string kExamples = std::string(CFID_SOURCE_DIR) + "/examples/paper/";
const std::string kHypotheses = kExamples + "hypotheses.json";

// The two bundled readings, each with its sensor file.
struct Example {
  std::string name;
  std::string sensor;
  std::string csv;
  std::string wrench;  // the CSV's one reading as --wrench text
};

std::vector<Example> Examples() {
  return {{"face-face", kExamples + "sensor-face-face.json", kExamples + "reading-face-face.csv",
           "-2.3763,-0.9345,-38.9998,2.3798,11.4358,8.1665"},
          {"vertex-face", kExamples + "sensor-vertex-face.json",
           kExamples + "reading-vertex-face.csv", "0.2225,0.5607,-17.1993,73.5517,20.3376,3.1301"}};
}

// A reading inside several cones at the paper's tolerance: the zero wrench is the apex of every
// cone. With force bounds large against the moment bounds a fair share of the Monte Carlo set
// lies in the face-face cone, so the output depends on the seed.
constexpr const char* kApexWrench = "0,0,0,0,0,0";
constexpr const char* kApexSensor = R"({
  "format": "cfid-sensor/1",
  "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
  "translation": [0, 0, 0],
  "bounds_C": [1, 1, 1, 0.02, 0.02, 0.02]
}
)";

using testing::Describe;
using testing::FailsWith;
using testing::Outcome;
using testing::RunCfid;

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Runs `cfid args`, expecting success with nothing on stderr; returns stdout.
std::string RunOk(const std::vector<std::string>& args) {
  const Outcome o = RunCfid(args);
  EXPECT_TRUE(o.exited && o.status == 0) << Describe(args, o);
  EXPECT_EQ(o.err, "") << Describe(args, o);
  return o.out;
}

// Compiles the paper's nine hypotheses into the test's folder and returns the library path.
std::string CompilePaper() {
  const std::string library = TestPath("paper.cfidlib");
  const std::vector<std::string> args = {"compile", kHypotheses, "-o", library};
  const Outcome o = RunCfid(args);
  EXPECT_TRUE(o.exited && o.status == 0) << Describe(args, o);
  return library;
}

// The names of the hypotheses in the hypotheses file, in file order.
std::vector<std::string> PaperNames() {
  std::ifstream file(kHypotheses);
  const json hypotheses = json::parse(file);
  std::vector<std::string> names;
  for (const json& h : hypotheses["hypotheses"]) names.push_back(h["name"].get<std::string>());
  return names;
}

// The JSON Lines of `out`: every line must be one JSON object and end with a newline.
std::vector<json> ParseLines(const std::string& out) {
  std::vector<json> records;
  EXPECT_TRUE(out.empty() || out.back() == '\n') << "output does not end with a newline";
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    json record;
    try {
      record = json::parse(line);
    } catch (const json::exception& e) {
      ADD_FAILURE() << "not JSON: " << e.what() << "\n" << line;
      continue;
    }
    EXPECT_TRUE(record.is_object()) << line;
    records.push_back(std::move(record));
  }
  return records;
}

bool IsNumberOrNull(const json& x) { return x.is_null() || x.is_number(); }

// The options that select each method; the paper's with membership as the paper defines it.
const std::vector<std::string> kPaperMethod = {"--method", "paper", "--tolerance", "1e-6"};
const std::vector<std::string> kSpecificMethod = {"--method", "specific"};

// Whether `record` is a valid identify record for reading `index` (SPEC §4): the fields and their
// types, the nine hypotheses each once, best == hypotheses[0].name, and a ranking that fits the
// case: section 5.3 for method paper, posterior order for method specific.
::testing::AssertionResult ValidRecord(const json& record, std::size_t index,
                                       const std::string& method = "paper") {
  auto fail = [&] { return ::testing::AssertionFailure() << record.dump() << "\n"; };
  for (const char* key : {"index", "case", "best", "also_consistent", "best_feature_set", "feature_sets",
                          "hypotheses"}) {
    if (!record.contains(key)) return fail() << "no field " << key;
  }
  if (!record["index"].is_number_unsigned() || record["index"].get<std::size_t>() != index) {
    return fail() << "index is not " << index;
  }
  if (!record["case"].is_string()) return fail() << "case is not a string";
  const std::string identify_case = record["case"].get<std::string>();
  if (identify_case != "unique" && identify_case != "none" && identify_case != "several") {
    return fail() << "case is not unique, none or several";
  }
  if (!record["best"].is_string()) return fail() << "best is not a string";
  const json& hypotheses = record["hypotheses"];
  if (!hypotheses.is_array() || hypotheses.size() != 9) return fail() << "not 9 hypotheses";

  std::set<std::string> names;
  std::size_t inside = 0;
  for (const json& h : hypotheses) {
    for (const char* key : {"name", "dimension", "nominal_in_cone", "box_feasible", "d_min",
                            "d_noise", "fit", "confidence"}) {
      if (!h.contains(key)) return fail() << "a hypothesis has no field " << key;
    }
    if (!h["name"].is_string()) return fail() << "name is not a string";
    if (!h["nominal_in_cone"].is_boolean()) return fail() << "nominal_in_cone is not a bool";
    if (!h["box_feasible"].is_null() && !h["box_feasible"].is_boolean()) {
      return fail() << "box_feasible is neither a bool nor null";
    }
    if (!IsNumberOrNull(h["d_min"]) || !IsNumberOrNull(h["confidence"])) {
      return fail() << "d_min or confidence is neither a number nor null";
    }
    if (h["d_min"].is_number() && !(h["d_min"].get<double>() >= 0)) return fail() << "d_min < 0";
    if (h["confidence"].is_number()) {
      const double c = h["confidence"].get<double>();
      if (!(c >= 0 && c <= 1)) return fail() << "confidence outside [0, 1]";
    }
    names.insert(h["name"].get<std::string>());
    inside += h["nominal_in_cone"].get<bool>();
  }
  const std::vector<std::string> expected = PaperNames();
  if (names != std::set<std::string>(expected.begin(), expected.end())) {
    return fail() << "the names are not the nine hypotheses, each once";
  }
  if (record["best"] != hypotheses[0]["name"]) return fail() << "best is not hypotheses[0]";

  if (method == "specific") {
    double total = 0;
    bool any_fits = false, any_explained = false;
    for (std::size_t k = 0; k < hypotheses.size(); ++k) {
      const json& h = hypotheses[k];
      // Pruning leaves d_noise and fit unsolved where they cannot change the answer, never the
      // best formation's.
      if (!h["confidence"].is_number() || h["d_noise"].is_number() != h["fit"].is_number() ||
          !IsNumberOrNull(h["d_noise"]) || (k == 0 && !h["fit"].is_number())) {
        return fail() << "specific: confidence is not a number, or d_noise and fit are not both numbers or "
                         "both null, or the best formation's are null";
      }
      if (h["fit"].is_number() && !(h["fit"].get<double>() >= 0 && h["fit"].get<double>() <= 1)) {
        return fail() << "fit outside [0, 1]";
      }
      total += h["confidence"].get<double>();
      any_fits = any_fits || (h["fit"].is_number() && h["fit"].get<double>() >= 1e-6);
      if (!IsNumberOrNull(h["log_likelihood"])) return fail() << "log_likelihood is neither a number nor null";
      any_explained = any_explained || h["log_likelihood"].is_number();
      if (k > 0 && hypotheses[k - 1]["confidence"].get<double>() < h["confidence"].get<double>()) {
        return fail() << "specific: confidence is not decreasing";
      }
    }
    if (std::abs(total - 1) > 1e-9) return fail() << "specific: confidences do not sum to 1";
    if ((identify_case == "none") == (any_fits && any_explained)) {
      return fail() << "specific: case none iff nothing fits or no sample is explained";
    }
    // also_consistent: formations of the record, each once, not the best one.
    std::set<std::string> also;
    for (const json& a : record["also_consistent"]) {
      if (!a["name"].is_string() || !names.count(a["name"].get<std::string>()) || a["name"] == record["best"] ||
          !also.insert(a["name"].get<std::string>()).second) {
        return fail() << "also_consistent holds a name that is not another formation's, once";
      }
    }
    // The plate's names have no pose: its feature sets are its formations.
    if (record["best_feature_set"] != record["best"] || record["feature_sets"].size() != hypotheses.size()) {
      return fail() << "feature sets are not the formations";
    }
    if (identify_case == "unique" && hypotheses[0]["confidence"].get<double>() < 0.99) {
      return fail() << "specific: unique with a confidence below 0.99";
    }
    return ::testing::AssertionSuccess();
  }
  // The ranking fits the case.
  if (identify_case == "unique") {
    if (inside != 1 || !hypotheses[0]["nominal_in_cone"].get<bool>()) {
      return fail() << "unique, but the nominal reading is not in exactly the best cone";
    }
  } else if (identify_case == "none") {
    if (inside != 0) return fail() << "none, but a cone contains the nominal reading";
    for (std::size_t k = 0; k + 1 < hypotheses.size(); ++k) {
      const json& a = hypotheses[k];
      const json& b = hypotheses[k + 1];
      if (!a["box_feasible"].is_boolean() || !b["box_feasible"].is_boolean()) {
        return fail() << "none, but box_feasible is not computed";
      }
      if (!a["box_feasible"].get<bool>() && b["box_feasible"].get<bool>()) {
        return fail() << "none: a box-infeasible formation ranks above a feasible one";
      }
      if (a["box_feasible"] == b["box_feasible"] && a["d_min"].is_number() &&
          b["d_min"].is_number() && a["d_min"].get<double>() > b["d_min"].get<double>()) {
        return fail() << "none: d_min is not increasing within a feasibility class";
      }
    }
  } else {
    if (inside < 2) return fail() << "several, but fewer than two cones hold the reading";
    for (std::size_t k = 0; k < hypotheses.size(); ++k) {
      const bool candidate = k < inside;
      if (hypotheses[k]["nominal_in_cone"].get<bool>() != candidate) {
        return fail() << "several: the candidates are not ranked first";
      }
      if (candidate && !hypotheses[k]["confidence"].is_number()) {
        return fail() << "several: a candidate has no confidence";
      }
      if (candidate && k > 0 &&
          hypotheses[k - 1]["confidence"].get<double>() < hypotheses[k]["confidence"].get<double>()) {
        return fail() << "several: confidence is not decreasing";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// The hypothesis named `name` in a record.
json Hypothesis(const json& record, const std::string& name) {
  for (const json& h : record["hypotheses"]) {
    if (h["name"] == name) return h;
  }
  ADD_FAILURE() << "no hypothesis " << name << " in " << record.dump();
  return json();
}

TEST(IdentifyCliTest, FaceFaceReadingIsUniquelyFaceFace) {
  const std::string library = CompilePaper();
  const Example example = Examples()[0];
  for (const auto& [method, options] : {std::pair{"paper", kPaperMethod}, {"specific", kSpecificMethod}}) {
    SCOPED_TRACE(method);
    const std::vector<json> records = ParseLines(RunOk(Concat(
        {"identify", library, "--sensor", example.sensor, "--input", example.csv}, options)));
    ASSERT_EQ(records.size(), 1u);
    EXPECT_TRUE(ValidRecord(records[0], 0, method));
    // The paper's result (section 6): the face-face reading identifies face-face alone.
    EXPECT_EQ(records[0]["case"], "unique");
    EXPECT_EQ(records[0]["best"], "face-face");
  }
}

// The default method names the corner the paper's vertex-face reading came from, and says which
// larger formations explain it too: the two edge-faces and face-face that have that corner, with
// their other contacts unloaded.
TEST(IdentifyCliTest, SpecificMethodNamesTheVertexFaceReadingsCornerAndItsAlternatives) {
  const std::string library = CompilePaper();
  const Example example = Examples()[1];
  const std::vector<json> records =
      ParseLines(RunOk({"identify", library, "--sensor", example.sensor, "--input", example.csv}));
  ASSERT_EQ(records.size(), 1u);
  const json& r = records[0];
  EXPECT_TRUE(ValidRecord(r, 0, "specific"));  // the default method
  EXPECT_EQ(r["best"], "vertex-face-x+y-");
  EXPECT_EQ(r["hypotheses"][0]["dimension"], 3);
  // Not unique: the prior gives loads on one corner of the others a share (measured 0.75).
  EXPECT_EQ(r["case"], "several");
  EXPECT_GT(r["hypotheses"][0]["confidence"].get<double>(), 0.7);
  std::set<std::string> also;
  double also_confidence = 0;
  for (const json& a : r["also_consistent"]) {
    also.insert(a["name"].get<std::string>());
    also_confidence += a["confidence"].get<double>();
  }
  EXPECT_EQ(also, (std::set<std::string>{"face-face", "edge-face-x+", "edge-face-y-"}));
  // They hold the rest of the confidence.
  EXPECT_NEAR(also_confidence + r["hypotheses"][0]["confidence"].get<double>(), 1.0, 1e-6);
}

TEST(IdentifyCliTest, VertexFaceReadingIsConsistentWithItsCorner) {
  const std::string library = CompilePaper();
  const Example example = Examples()[1];
  const std::vector<json> records = ParseLines(RunOk(
      Concat({"identify", library, "--sensor", example.sensor, "--input", example.csv}, kPaperMethod)));
  ASSERT_EQ(records.size(), 1u);
  EXPECT_TRUE(ValidRecord(records[0], 0));
  // The reading is a single force through the corner (1.25, -4.11, -5), 0.005 cm from the
  // modelled corner (examples/paper/README.md): the corner's formation is consistent with it,
  // exactly or within the error box; the opposite corner is not.
  const json corner = Hypothesis(records[0], "vertex-face-x+y-");
  EXPECT_TRUE(corner["nominal_in_cone"].get<bool>() || corner["box_feasible"] == true)
      << records[0].dump();
  const json opposite = Hypothesis(records[0], "vertex-face-x-y+");
  EXPECT_FALSE(opposite["nominal_in_cone"].get<bool>());
  EXPECT_NE(opposite["box_feasible"], true);
}

// A CSV with a time stamp column and several readings gives one record per reading, in order.
TEST(IdentifyCliTest, CsvGivesOneLinePerReading) {
  const std::string library = CompilePaper();
  const std::vector<Example> examples = Examples();
  const std::string csv = WriteTestFile(
      "readings.csv", "t,fx,fy,fz,mx,my,mz\n0.000," + examples[0].wrench + "\n\n0.001," +
                          examples[1].wrench + "\n0.002,0,0,0,0,0,0\n0.003," + examples[0].wrench +
                          "\n");
  for (const auto& [method, options] : {std::pair{"paper", kPaperMethod}, {"specific", kSpecificMethod}}) {
    SCOPED_TRACE(method);
    const std::vector<json> records = ParseLines(
        RunOk(Concat({"identify", library, "--sensor", examples[0].sensor, "--input", csv}, options)));
    ASSERT_EQ(records.size(), 4u);
    for (std::size_t i = 0; i < records.size(); ++i) {
      SCOPED_TRACE("reading " + std::to_string(i));
      EXPECT_TRUE(ValidRecord(records[i], i, method));
    }
    // Readings 0 and 3 are the same unique reading: the same answer apart from the index.
    json first = records[0];
    json last = records[3];
    first.erase("index");
    last.erase("index");
    EXPECT_EQ(first, last);
  }
}

// `--input -` answers standard input line by line with exactly what the file gives; a bad line
// stops it there with exit status 2, after the answers to the lines before it.
TEST(IdentifyCliTest, StandardInputGivesTheFilesAnswers) {
  const std::string library = CompilePaper();
  const std::vector<Example> examples = Examples();
  const std::string csv = WriteTestFile(
      "stream.csv", "t,fx,fy,fz,mx,my,mz\n0.000," + examples[0].wrench + "\n0.001," +
                        examples[1].wrench + "\n\n0.002," + examples[0].wrench + "\n");
  const std::vector<std::string> from_file = {"identify", library, "--sensor", examples[0].sensor,
                                              "--input", csv};
  const std::vector<std::string> from_stdin = {"identify", library, "--sensor", examples[0].sensor,
                                               "--input", "-"};
  const Outcome piped = RunCfid(from_stdin, csv);
  ASSERT_TRUE(piped.exited && piped.status == 0) << Describe(from_stdin, piped);
  EXPECT_EQ(piped.out, RunOk(from_file));
  EXPECT_EQ(ParseLines(piped.out).size(), 3u);

  const std::string bad = WriteTestFile(
      "bad-stream.csv", "fx,fy,fz,mx,my,mz\n" + examples[0].wrench + "\n1,2,nan,4,5,6\n" +
                            examples[0].wrench + "\n");
  const Outcome stopped = RunCfid(from_stdin, bad);
  EXPECT_TRUE(stopped.exited && stopped.status == 2) << Describe(from_stdin, stopped);
  EXPECT_EQ(ParseLines(stopped.out).size(), 1u);  // the line before the bad one
  EXPECT_NE(stopped.err.find("standard input: line 3"), std::string::npos) << stopped.err;
  EXPECT_EQ(stopped.err.find('\n'), stopped.err.size() - 1) << stopped.err;

  const Outcome empty = RunCfid(from_stdin);  // /dev/null: no header
  EXPECT_TRUE(empty.exited && empty.status == 2) << Describe(from_stdin, empty);
  EXPECT_NE(empty.err.find("standard input: empty"), std::string::npos) << empty.err;
}

TEST(IdentifyCliTest, WrenchGivesTheSameResultAsOneLineCsv) {
  const std::string library = CompilePaper();
  for (const Example& example : Examples()) {
    SCOPED_TRACE(example.name);
    const std::string from_csv =
        RunOk({"identify", library, "--sensor", example.sensor, "--input", example.csv});
    const std::string from_wrench =
        RunOk({"identify", library, "--sensor", example.sensor, "--wrench", example.wrench});
    EXPECT_FALSE(from_csv.empty());
    EXPECT_EQ(from_csv, from_wrench);
  }
  // Also when the Monte Carlo set is drawn: both are reading 0 of the stream.
  const std::string sensor = WriteTestFile("apex.json", kApexSensor);
  const std::string csv = WriteTestFile("apex.csv", std::string("fx,fy,fz,mx,my,mz\n") + kApexWrench);
  const std::string from_csv =
      RunOk({"identify", library, "--sensor", sensor, "--input", csv, "--seed", "11", "--method", "paper", "--tolerance", "1e-6"});
  const std::vector<json> records = ParseLines(from_csv);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0]["case"], "several");
  EXPECT_EQ(from_csv,
            RunOk({"identify", library, "--sensor", sensor, "--wrench", kApexWrench, "--seed", "11",
                   "--method", "paper", "--tolerance", "1e-6"}));
}

TEST(IdentifyCliTest, SameSeedGivesIdenticalOutput) {
  const std::string library = CompilePaper();
  const std::string sensor = WriteTestFile("apex.json", kApexSensor);
  const std::vector<std::string> base = {"identify", library, "--sensor", sensor, "--wrench",
                                         kApexWrench, "--method", "paper", "--tolerance", "1e-6"};
  const std::string first = RunOk(Concat(base, {"--seed", "17"}));
  const std::vector<json> records = ParseLines(first);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_TRUE(ValidRecord(records[0], 0));
  // The test needs the Monte Carlo set, and a confidence strictly between 0 and 1.
  ASSERT_EQ(records[0]["case"], "several") << first;
  ASSERT_EQ(records[0]["best"], "face-face") << first;
  const double confidence = records[0]["hypotheses"][0]["confidence"].get<double>();
  ASSERT_GT(confidence, 0.0) << first;
  ASSERT_LT(confidence, 1.0) << first;

  EXPECT_EQ(RunOk(Concat(base, {"--seed", "17"})), first);
  EXPECT_EQ(RunOk(base), RunOk(base));  // the default seed
  // Another seed draws another set, and here another count of face-face samples (the streams
  // are fixed functions of the seed, so this check is deterministic too).
  EXPECT_NE(RunOk(Concat(base, {"--seed", "18"})), first);
  // The same seed through a CSV of several readings: reading i uses ReadingSeed(seed, i),
  // whatever else is in the file.
  const std::string csv = WriteTestFile(
      "apex.csv", std::string("fx,fy,fz,mx,my,mz\n") + kApexWrench + "\n" + kApexWrench + "\n");
  const std::vector<std::string> stream = {"identify", library,       "--sensor", sensor,
                                           "--input",  csv,           "--seed",   "17",
                                           "--method", "paper",       "--tolerance", "1e-6"};
  const std::string two = RunOk(stream);
  EXPECT_EQ(RunOk(stream), two);
  EXPECT_EQ(two.substr(0, first.size()), first);
  // A different N is also reproducible.
  const std::vector<std::string> small = Concat(base, {"--seed", "17", "--samples", "100"});
  EXPECT_EQ(RunOk(small), RunOk(small));
}

// The LP route (hypotheses without a face form) and the compiled face-form route agree.
TEST(IdentifyCliTest, HypothesesRouteMatchesCompiledRoute) {
  const std::string library = CompilePaper();
  for (const auto& [method, options] : {std::pair{"paper", kPaperMethod}, {"specific", kSpecificMethod}}) {
    for (const Example& example : Examples()) {
      SCOPED_TRACE(std::string(method) + " " + example.name);
      const std::vector<json> compiled = ParseLines(RunOk(
          Concat({"identify", library, "--sensor", example.sensor, "--input", example.csv}, options)));
      const std::vector<json> by_lp = ParseLines(RunOk(Concat({"identify", "--hypotheses", kHypotheses,
                                                               "--sensor", example.sensor, "--input",
                                                               example.csv},
                                                              options)));
      ASSERT_EQ(compiled.size(), 1u);
      ASSERT_EQ(by_lp.size(), 1u);
      EXPECT_TRUE(ValidRecord(by_lp[0], 0, method));
      EXPECT_EQ(by_lp[0]["case"], compiled[0]["case"]);
      EXPECT_EQ(by_lp[0]["best"], compiled[0]["best"]);
      for (const std::string& name : PaperNames()) {
        SCOPED_TRACE(name);
        const json a = Hypothesis(compiled[0], name);
        const json b = Hypothesis(by_lp[0], name);
        EXPECT_EQ(a["nominal_in_cone"], b["nominal_in_cone"]);
        EXPECT_EQ(a["box_feasible"], b["box_feasible"]);
        EXPECT_EQ(a["dimension"], b["dimension"]);
        for (const char* field : {"d_min", "d_noise", "confidence"}) {
          ASSERT_EQ(a[field].is_number(), b[field].is_number()) << field;
          if (a[field].is_number()) {
            const double d = a[field].get<double>();
            EXPECT_NEAR(b[field].get<double>(), d, kTolerance * std::max(1.0, d)) << field;
          }
        }
      }
    }
  }
}

// Each bad input: exit status 2, one stderr line naming what is wrong.
TEST(IdentifyCliTest, NonFiniteReadingIsRefused) {
  const std::string library = CompilePaper();
  const std::string sensor = Examples()[0].sensor;
  EXPECT_TRUE(FailsWith({"identify", library, "--sensor", sensor, "--wrench", "1,2,nan,4,5,6"},
                        {"--wrench", "fz"}));
  const std::string csv = WriteTestFile("inf.csv", "fx,fy,fz,mx,my,mz\n1,2,3,4,5,6\n1,inf,3,4,5,6\n");
  EXPECT_TRUE(FailsWith({"identify", library, "--sensor", sensor, "--input", csv},
                        {csv, "line 3", "fy"}));
}

TEST(IdentifyCliTest, CsvWithoutTheSixColumnsIsRefused) {
  const std::string library = CompilePaper();
  const std::string csv = WriteTestFile("five.csv", "t,fx,fy,fz,mx,my\n0,1,2,3,4,5\n");
  EXPECT_TRUE(FailsWith({"identify", library, "--sensor", Examples()[0].sensor, "--input", csv},
                        {csv, "mz"}));
}

TEST(IdentifyCliTest, NonOrthonormalRotationIsRefused) {
  const std::string library = CompilePaper();
  const std::string sensor = WriteTestFile("scaled.json", R"({
  "format": "cfid-sensor/1",
  "rotation": [[1.1, 0, 0], [0, 1.1, 0], [0, 0, 1.1]],
  "translation": [0, 0, 0],
  "bounds_C": [0.0445, 0.0445, 0.0445, 1.356, 1.356, 1.356]
})");
  EXPECT_TRUE(FailsWith({"identify", library, "--sensor", sensor, "--wrench", Examples()[0].wrench},
                        {sensor, "rotation"}));
}

TEST(IdentifyCliTest, MissingSensorFileIsRefused) {
  const std::string library = CompilePaper();
  const std::string sensor = TestPath("no-such-sensor.json");
  EXPECT_TRUE(FailsWith({"identify", library, "--sensor", sensor, "--wrench", Examples()[0].wrench},
                        {sensor}));
}

TEST(IdentifyCliTest, ExactlyOneOfWrenchAndInputIsRequired) {
  const std::string library = CompilePaper();
  const Example example = Examples()[0];
  EXPECT_TRUE(FailsWith({"identify", library, "--sensor", example.sensor, "--wrench",
                         example.wrench, "--input", example.csv},
                        {"--wrench", "--input"}));
  EXPECT_TRUE(FailsWith({"identify", library, "--sensor", example.sensor}, {"--wrench", "--input"}));
}

TEST(IdentifyCliTest, OptionsOutOfRangeAreRefused) {
  const std::string library = CompilePaper();
  const Example example = Examples()[0];
  const std::vector<std::string> base = {"identify", library, "--sensor", example.sensor,
                                         "--wrench", example.wrench};
  EXPECT_TRUE(FailsWith(Concat(base, {"--samples", "16777217"}), {"samples"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--samples", "-3"}), {"samples"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--samples", "many"}), {"samples"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--tolerance", "-0.1"}), {"tolerance"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--tolerance", "nan"}), {"tolerance"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--seed", "x"}), {"seed"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--method", "fastest"}), {"method", "fastest"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--significance", "0"}), {"significance"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--significance", "1"}), {"significance"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--significance", "nan"}), {"significance"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--single-contact-prior", "1"}), {"single-contact prior", "[0, 1)"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--single-contact-prior", "-0.2"}), {"single-contact prior"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--unloaded-probability", "1.5"}), {"unloaded probability"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--unloaded-probability", "nan"}), {"unloaded probability"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--dominant-contact-prior", "1"}), {"dominant-contact prior"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--single-contact-prior", "0.6", "--dominant-contact-prior", "0.6"}),
                        {"sum to less than 1"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--solid-angle-directions", "8"}), {"solid-angle directions"}));
  EXPECT_TRUE(FailsWith(Concat(base, {"--solid-angle-directions", "lots"}), {"solid-angle-directions"}));
}

TEST(IdentifyCliTest, MissingLibraryIsRefused) {
  const std::string library = TestPath("no-such.cfidlib");
  const Example example = Examples()[0];
  EXPECT_TRUE(FailsWith({"identify", library, "--sensor", example.sensor, "--wrench",
                         example.wrench},
                        {library}));
  // A file that is not a library (here the hypotheses JSON) is refused too.
  EXPECT_TRUE(FailsWith({"identify", kHypotheses, "--sensor", example.sensor, "--wrench",
                         example.wrench},
                        {kHypotheses}));
  // Neither a library nor --hypotheses.
  EXPECT_TRUE(FailsWith({"identify", "--sensor", example.sensor, "--wrench", example.wrench}, {}));
}

// Whether `cfid args` either worked (exit 0, one record per reading with its index) or refused
// its input cleanly (exit 2, one error line), and was not killed by a signal.
::testing::AssertionResult AnsweredOrRefused(const std::vector<std::string>& args) {
  const Outcome o = RunCfid(args);
  const std::string what = Describe(args, o);
  if (!o.exited) return ::testing::AssertionFailure() << what;
  if (o.status == 2) {
    if (o.err.rfind("cfid: error:", 0) != 0 || o.err.find('\n') != o.err.size() - 1) {
      return ::testing::AssertionFailure() << "not one \"cfid: error:\" line: " << what;
    }
    return ::testing::AssertionSuccess();
  }
  if (o.status != 0) return ::testing::AssertionFailure() << what;
  const std::vector<json> records = ParseLines(o.out);
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (!records[i].contains("index") || records[i]["index"] != i) {
      return ::testing::AssertionFailure() << "record " << i << " has another index: " << what;
    }
  }
  return ::testing::AssertionSuccess();
}

// Files for the odd-input tests, in the test's folder.
struct OddFiles {
  std::string library = CompilePaper();
  std::string dir = testing::TestDir();
  std::string truncated;
  std::string empty_library = WriteTestFile("empty.cfidlib", "");
  std::string garbage = WriteTestFile("garbage.bin", std::string("\x00\xff\x01\x7f\n,,\r", 8));
  std::string tiny_bounds = WriteTestFile("tiny.json", R"({
  "rotation": [[0, -1, 0], [1, 0, 0], [0, 0, 1]], "translation": [0, 0, 10],
  "bounds": [1e-300, 1e-300, 1e-300, 1e-300, 1e-300, 1e-300]
})");
  std::string huge_bounds = WriteTestFile("huge.json", R"({
  "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "translation": [1e200, 0, 0],
  "bounds": [1e300, 1e300, 1e300, 1e300, 1e300, 1e300], "sigma": [1, 1, 1, 1, 1, 1]
})");
  std::string gaussian = WriteTestFile("gaussian.json", R"({
  "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "translation": [0, 0, 0],
  "bounds": [0.0445, 0.0445, 0.0445, 1.356, 1.356, 1.356],
  "sigma": [0.02, 0.02, 0.02, 0.6, 0.6, 0.6]
})");
  std::string tiny_csv = WriteTestFile("tiny.csv",
                                       "fx,fy,fz,mx,my,mz\n0,0,0,0,0,0\n4.9e-324,0,-1e-300,0,0,0\n");
  std::string huge_csv =
      WriteTestFile("huge.csv", "fx,fy,fz,mx,my,mz\n1e308,-1e308,1e308,-1e308,1e308,1e308\n");
  std::string header_only = WriteTestFile("header.csv", "fx,fy,fz,mx,my,mz\n");

  OddFiles() {
    const std::string bytes = ReadTestFile(library);
    truncated = WriteTestFile("truncated.cfidlib", bytes.substr(0, bytes.size() / 2));
  }
};

// Odd but possible inputs either work (exit 0, one record per reading) or are refused cleanly
// (exit 2, one error line); none kills the process or reports an internal error (exit 3).
TEST(IdentifyCliTest, OddInputIsAnsweredOrRefused) {
  const OddFiles f;
  const Example example = Examples()[0];
  const std::string& lib = f.library;
  const std::vector<std::vector<std::string>> cases = {
      {"identify", f.truncated, "--sensor", example.sensor, "--wrench", example.wrench},
      {"identify", f.empty_library, "--sensor", example.sensor, "--wrench", example.wrench},
      {"identify", f.garbage, "--sensor", example.sensor, "--wrench", example.wrench},
      {"identify", f.dir, "--sensor", example.sensor, "--wrench", example.wrench},
      {"identify", lib, "--sensor", f.garbage, "--wrench", example.wrench},
      {"identify", lib, "--sensor", f.dir, "--wrench", example.wrench},
      {"identify", lib, "--sensor", example.sensor, "--input", f.garbage},
      {"identify", lib, "--sensor", example.sensor, "--input", f.dir},
      {"identify", lib, "--sensor", example.sensor, "--input", f.header_only},
      {"identify", lib, "--sensor", example.sensor, "--input", f.tiny_csv},
      {"identify", lib, "--sensor", f.tiny_bounds, "--input", f.tiny_csv},
      {"identify", lib, "--sensor", f.tiny_bounds, "--wrench", example.wrench},
      {"identify", lib, "--sensor", f.huge_bounds, "--wrench", example.wrench},
      {"identify", lib, "--sensor", f.gaussian, "--input", f.tiny_csv},
      {"identify", lib, "--sensor", f.gaussian, "--wrench", example.wrench},
      {"identify", "--hypotheses", kHypotheses, "--sensor", f.gaussian, "--input", f.tiny_csv},
      {"identify", lib, "--hypotheses", kHypotheses, "--sensor", example.sensor, "--wrench",
       example.wrench},
      {"identify", lib, "--sensor", example.sensor, "--wrench", "1e9,0,0,0,0,0"},
      {"identify", lib, "--sensor", example.sensor, "--wrench", example.wrench, "--samples", "1",
       "--tolerance", "1e308", "--seed", "18446744073709551615"},
      {"identify", lib, "--sensor", example.sensor, "--wrench", ",,,,,"},
      {"identify", lib, "--sensor", example.sensor, "--wrench", ""},
      {"identify", lib, "--sensor", example.sensor, "--wrench"},
      {"identify", lib, "--sensor"},
      {"identify"},
  };
  for (const std::vector<std::string>& args : cases) EXPECT_TRUE(AnsweredOrRefused(args));
}

// Readings far beyond any sensor's range: whatever the answer, the process is not killed by a
// signal (SPEC §4).
TEST(IdentifyCliTest, HugeReadingDoesNotKillIt) {
  const OddFiles f;
  const Example example = Examples()[0];
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"identify", f.library, "--sensor", example.sensor, "--input", f.huge_csv},
           {"identify", f.library, "--sensor", f.gaussian, "--input", f.huge_csv},
           {"identify", "--hypotheses", kHypotheses, "--sensor", f.gaussian, "--input", f.huge_csv},
           {"identify", f.library, "--sensor", example.sensor, "--wrench", "1e20,0,0,0,0,0"},
           {"identify", f.library, "--sensor", example.sensor, "--wrench", "1e200,0,0,0,0,0"}}) {
    const Outcome o = RunCfid(args);
    EXPECT_TRUE(o.exited) << Describe(args, o);
  }
}

// The same readings must also be answered or refused with exit status 2 on both routes.
TEST(IdentifyCliTest, HugeReadingIsAnsweredOrRefused) {
  const OddFiles f;
  const Example example = Examples()[0];
  EXPECT_TRUE(AnsweredOrRefused(
      {"identify", f.library, "--sensor", example.sensor, "--input", f.huge_csv}));
  EXPECT_TRUE(AnsweredOrRefused(
      {"identify", "--hypotheses", kHypotheses, "--sensor", f.gaussian, "--input", f.huge_csv}));
  EXPECT_TRUE(AnsweredOrRefused(
      {"identify", f.library, "--sensor", example.sensor, "--wrench", "1e20,0,0,0,0,0"}));
}


// --no-prune computes every field and changes no answer; --top K lists the K best hypotheses and
// feature sets, the same as the first K of the whole record.
TEST(IdentifyCliTest, NoPruneAndTopKeepTheAnswer) {
  const std::string library = CompilePaper();
  for (const Example& example : Examples()) {
    SCOPED_TRACE(example.name);
    const std::vector<std::string> base = {"identify", library, "--sensor", example.sensor, "--input", example.csv};
    const json pruned = ParseLines(RunOk(base)).at(0);
    const json full = ParseLines(RunOk(Concat(base, {"--no-prune"}))).at(0);
    const json top = ParseLines(RunOk(Concat(base, {"--top", "2"}))).at(0);
    EXPECT_TRUE(ValidRecord(full, 0, "specific"));
    for (const char* field : {"case", "best", "also_consistent", "best_feature_set", "feature_sets"}) {
      EXPECT_EQ(pruned[field], full[field]) << field;
    }
    ASSERT_EQ(pruned["hypotheses"].size(), full["hypotheses"].size());
    for (std::size_t k = 0; k < full["hypotheses"].size(); ++k) {
      const json& a = pruned["hypotheses"][k];
      const json& b = full["hypotheses"][k];
      EXPECT_TRUE(b["d_noise"].is_number() && b["fit"].is_number());
      for (const char* field : {"name", "dimension", "nominal_in_cone", "log_likelihood", "confidence"}) {
        EXPECT_EQ(a[field], b[field]) << field;
      }
      if (a["d_noise"].is_number()) {
        EXPECT_EQ(a["d_noise"], b["d_noise"]);
      }
    }
    ASSERT_EQ(top["hypotheses"].size(), 2u);
    ASSERT_EQ(top["feature_sets"].size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_EQ(top["hypotheses"][k], pruned["hypotheses"][k]);
      EXPECT_EQ(top["feature_sets"][k], pruned["feature_sets"][k]);
    }
    EXPECT_EQ(top["best"], pruned["best"]);
    EXPECT_EQ(top["also_consistent"], pruned["also_consistent"]);
  }
}

TEST(IdentifyCliTest, RefusesBadTop) {
  const std::string library = CompilePaper();
  const Example example = Examples()[0];
  for (const char* bad : {"-1", "x", "1e3", "2.5", ""}) {
    EXPECT_TRUE(FailsWith({"identify", library, "--sensor", example.sensor, "--wrench", example.wrench, "--top", bad},
                          {"--top"}))
        << bad;
  }
}

}  // namespace
}  // namespace cfid
