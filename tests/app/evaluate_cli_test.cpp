// `cfid simulate` and `cfid evaluate` as real processes (docs/evaluation.md, SPEC §4): simulate
// writes readings.csv and truth.csv, reproducibly by seed, as independent readings or as a
// trajectory; evaluate on each bundled evaluation set
// (the plate of the paper and a square peg in a hole, each with uniform and Gaussian noise)
// reaches accuracy floors the methods really reach; its text and JSON reports are consistent; it
// draws the confusion matrix with gnuplot; bad input gives exit status 2 and one stderr line
// `cfid: error: ...`.

#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cfid/evaluation/evaluate.hpp"
#include "cfid/evaluation/simulate.hpp"
#include "cfid/io/hypotheses.hpp"
#include "cfid/io/readings.hpp"
#include "cfid/offline/neighbours.hpp"
#include "support/run_cfid.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using nlohmann::json;
using testing::Describe;
using testing::FailsWith;
using testing::Outcome;
using testing::ReadTestFile;
using testing::RunCfid;
using testing::RunOk;
using testing::TestPath;
using testing::WriteTestFile;

const std::string kExamples = std::string(CFID_SOURCE_DIR) + "/examples/";
const std::string kPlateHypotheses = kExamples + "paper/hypotheses.json";
const std::string kPlateUniform = kExamples + "evaluation/plate/sensor-uniform.json";
const std::string kPlateGaussian = kExamples + "evaluation/plate/sensor-gaussian.json";
const std::string kPegHypotheses = kExamples + "evaluation/peg-in-hole/hypotheses.json";
const std::string kPegUniform = kExamples + "evaluation/peg-in-hole/sensor-uniform.json";
const std::string kPegGaussian = kExamples + "evaluation/peg-in-hole/sensor-gaussian.json";

constexpr const char* kReadingsHeader = "fx,fy,fz,mx,my,mz";
constexpr const char* kTruthHeader = "index,name,fx,fy,fz,mx,my,mz";

// The lines of `text`, which must end with a newline.
std::vector<std::string> Lines(const std::string& text) {
  EXPECT_TRUE(!text.empty() && text.back() == '\n') << "text does not end with a newline";
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// The comma-separated fields of `line` (no quoting: cfid's CSV files have none).
std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

std::string JoinLines(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

// The names of the hypotheses in `hypotheses_path`, in file order.
std::vector<std::string> HypothesisNames(const std::string& hypotheses_path) {
  std::ifstream file(hypotheses_path);
  const json hypotheses = json::parse(file);
  std::vector<std::string> names;
  for (const json& h : hypotheses["hypotheses"]) names.push_back(h["name"].get<std::string>());
  return names;
}

// The library compiled from `hypotheses_path`, compiled once per test binary: into the folder of
// the first test that needs it (a later test of the same process does not empty that folder;
// ctest runs each test in a process of its own, so processes never share the file). Compiled
// again when that folder was emptied since (--gtest_repeat).
std::string CompiledLibrary(const std::string& hypotheses_path) {
  static std::map<std::string, std::string> cache;
  testing::TestDir();  // empties this test's folder first, which may hold the cached file
  const auto found = cache.find(hypotheses_path);
  if (found != cache.end() && std::filesystem::exists(found->second)) return found->second;
  const std::string library =
      TestPath(std::filesystem::path(hypotheses_path).parent_path().filename().string() + ".cfidlib");
  RunOk({"compile", hypotheses_path, "-o", library});
  cache[hypotheses_path] = library;
  return library;
}

// Simulates `trials` readings into TestPath(folder) and returns the folder.
std::string SimulateInto(const std::string& folder, const std::string& hypotheses,
                         const std::string& sensor, int trials, int seed) {
  const std::string dir = TestPath(folder);
  RunOk({"simulate", hypotheses, "--sensor", sensor, "--trials", std::to_string(trials), "--seed",
         std::to_string(seed), "-o", dir});
  return dir;
}

// Runs `cfid evaluate ... --json` (plus `extra`) and parses its one JSON object.
json EvaluateJson(const std::string& library, const std::string& sensor, const std::string& dir,
                  const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"evaluate", library, "--sensor", sensor, "--input",
                                   dir + "/readings.csv", "--truth", dir + "/truth.csv", "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  const std::string out = RunOk(args);
  try {
    return json::parse(out);
  } catch (const json::exception& e) {
    ADD_FAILURE() << "not JSON: " << e.what() << "\n" << out;
    return json::object();
  }
}

std::size_t ConfusionSum(const json& confusion) {
  std::size_t sum = 0;
  for (const json& row : confusion) {
    for (const json& count : row) sum += count.get<std::size_t>();
  }
  return sum;
}

std::size_t ConfusionTrace(const json& confusion) {
  std::size_t trace = 0;
  for (std::size_t t = 0; t < confusion.size(); ++t) trace += confusion[t][t].get<std::size_t>();
  return trace;
}

// ---------------------------------------------------------------------------------------------
// cfid simulate

TEST(SimulateCli, WritesReadingsAndTruthWithHeadersAndOneLinePerTrial) {
  const std::string dir = TestPath("sim");
  const std::string out = RunOk({"simulate", kPlateHypotheses, "--sensor", kPlateUniform,
                                 "--trials", "37", "--seed", "5", "-o", dir});
  EXPECT_NE(out.find("37 readings"), std::string::npos) << out;
  ASSERT_TRUE(std::filesystem::is_regular_file(dir + "/readings.csv"));
  ASSERT_TRUE(std::filesystem::is_regular_file(dir + "/truth.csv"));

  const std::vector<std::string> readings = Lines(ReadTestFile(dir + "/readings.csv"));
  ASSERT_EQ(readings.size(), 38u);
  EXPECT_EQ(readings[0], kReadingsHeader);
  for (std::size_t k = 1; k < readings.size(); ++k) {
    EXPECT_EQ(Fields(readings[k]).size(), 6u) << "readings.csv line " << k + 1 << ": " << readings[k];
  }

  const std::vector<std::string> names = HypothesisNames(kPlateHypotheses);
  const std::set<std::string> known(names.begin(), names.end());
  const std::vector<std::string> truth = Lines(ReadTestFile(dir + "/truth.csv"));
  ASSERT_EQ(truth.size(), 38u);
  EXPECT_EQ(truth[0], kTruthHeader);
  for (std::size_t k = 1; k < truth.size(); ++k) {
    const std::vector<std::string> fields = Fields(truth[k]);
    ASSERT_EQ(fields.size(), 8u) << "truth.csv line " << k + 1 << ": " << truth[k];
    EXPECT_EQ(fields[0], std::to_string(k - 1)) << truth[k];
    EXPECT_EQ(known.count(fields[1]), 1u) << "not a hypothesis name: " << truth[k];
  }
}

TEST(SimulateCli, TruthNamesAreThePegInHoleHypotheses) {
  const std::string dir = SimulateInto("sim", kPegHypotheses, kPegGaussian, 200, 11);
  const std::vector<std::string> names = HypothesisNames(kPegHypotheses);
  const std::set<std::string> known(names.begin(), names.end());
  std::set<std::string> seen;
  const std::vector<std::string> truth = Lines(ReadTestFile(dir + "/truth.csv"));
  ASSERT_EQ(truth.size(), 201u);
  for (std::size_t k = 1; k < truth.size(); ++k) {
    const std::vector<std::string> fields = Fields(truth[k]);
    ASSERT_GE(fields.size(), 2u) << truth[k];
    EXPECT_EQ(known.count(fields[1]), 1u) << "not a hypothesis name: " << truth[k];
    seen.insert(fields[1]);
  }
  // Formations are drawn uniformly: 200 draws of 10 miss one with probability < 1e-8.
  EXPECT_EQ(seen, known);
}

TEST(SimulateCli, SameSeedGivesTheSameBytesAnotherSeedOtherBytes) {
  const std::string a = SimulateInto("a", kPlateHypotheses, kPlateGaussian, 50, 42);
  const std::string b = SimulateInto("b", kPlateHypotheses, kPlateGaussian, 50, 42);
  const std::string c = SimulateInto("c", kPlateHypotheses, kPlateGaussian, 50, 43);
  for (const char* file : {"/readings.csv", "/truth.csv"}) {
    SCOPED_TRACE(file);
    EXPECT_EQ(ReadTestFile(a + file), ReadTestFile(b + file));
    EXPECT_NE(ReadTestFile(a + file), ReadTestFile(c + file));
  }
}

// Trial k draws from its own stream (SimulationOptions::seed): fewer trials are a prefix.
TEST(SimulateCli, FewerTrialsArePrefixOfMore) {
  const std::string few = SimulateInto("few", kPegHypotheses, kPegUniform, 10, 9);
  const std::string many = SimulateInto("many", kPegHypotheses, kPegUniform, 30, 9);
  for (const char* file : {"/readings.csv", "/truth.csv"}) {
    SCOPED_TRACE(file);
    const std::vector<std::string> a = Lines(ReadTestFile(few + file));
    const std::vector<std::string> b = Lines(ReadTestFile(many + file));
    ASSERT_EQ(a.size(), 11u);
    ASSERT_EQ(b.size(), 31u);
    EXPECT_EQ(a, std::vector<std::string>(b.begin(), b.begin() + 11));
  }
}

// ---------------------------------------------------------------------------------------------
// Accuracy floors: 400 trials of each set, seed 2026; each method at its defaults (method paper:
// tolerance 2.5). The floors sit below what was measured (numbers beside each floor): for method
// specific, 0.98 on the readings that are not inherently ambiguous and about 0.05 under the
// measured overall accuracy; for method paper, the measured accuracy on the unambiguous readings
// less 0.03, rounded down. Measured with
//   cfid compile HYPOTHESES -o LIB
//   cfid simulate HYPOTHESES --sensor SENSOR --trials 400 --seed 2026 -o DIR
//   cfid evaluate LIB --sensor SENSOR --input DIR/readings.csv --truth DIR/truth.csv --json
//        [--method paper]

constexpr int kTrials = 400;
constexpr int kSeed = 2026;

struct Floors {
  double specific_accuracy;
  double specific_unambiguous_accuracy;
  double paper_unambiguous_accuracy;
};

void ExpectFloors(const std::string& hypotheses, const std::string& sensor, const Floors& floors) {
  const std::string library = CompiledLibrary(hypotheses);
  const std::string dir = SimulateInto("sim", hypotheses, sensor, kTrials, kSeed);
  const std::vector<std::string> names = HypothesisNames(hypotheses);

  const json specific = EvaluateJson(library, sensor, dir);
  const json paper = EvaluateJson(library, sensor, dir, {"--method", "paper"});
  for (const json* result : {&specific, &paper}) {
    SCOPED_TRACE(result->dump(2));
    ASSERT_TRUE(result->contains("unambiguous_accuracy"));
    EXPECT_EQ((*result)["readings"].get<std::size_t>(), static_cast<std::size_t>(kTrials));
    EXPECT_EQ(ConfusionSum((*result)["confusion"]), static_cast<std::size_t>(kTrials));
    EXPECT_EQ((*result)["names"].get<std::vector<std::string>>(), names);
  }
  EXPECT_EQ(specific["method"], "specific");
  EXPECT_EQ(paper["method"], "paper");
  EXPECT_GE(specific["accuracy"].get<double>(), floors.specific_accuracy);
  EXPECT_GE(specific["unambiguous_accuracy"].get<double>(), floors.specific_unambiguous_accuracy);
  EXPECT_GE(paper["unambiguous_accuracy"].get<double>(), floors.paper_unambiguous_accuracy);
}

TEST(EvaluateAccuracy, PlateUniform) {
  ExpectFloors(kPlateHypotheses, kPlateUniform,
               {0.80,   // method specific, accuracy: measured 0.8575
                0.98,   // method specific, unambiguous accuracy: measured 1.0000
                0.95});  // method paper, unambiguous accuracy: measured 0.9850 (overall 0.8425)
}

TEST(EvaluateAccuracy, PlateGaussian) {
  ExpectFloors(kPlateHypotheses, kPlateGaussian,
               {0.83,   // method specific, accuracy: measured 0.8850
                0.98,   // method specific, unambiguous accuracy: measured 1.0000
                0.96});  // method paper, unambiguous accuracy: measured 0.9970 (overall 0.8575)
}

TEST(EvaluateAccuracy, PegInHoleUniform) {
  ExpectFloors(kPegHypotheses, kPegUniform,
               {0.84,   // method specific, accuracy: measured 0.8950
                0.98,   // method specific, unambiguous accuracy: measured 1.0000
                0.92});  // method paper, unambiguous accuracy: measured 0.9502 (overall 0.8450)
}

TEST(EvaluateAccuracy, PegInHoleGaussian) {
  ExpectFloors(kPegHypotheses, kPegGaussian,
               {0.86,   // method specific, accuracy: measured 0.9100
                0.98,   // method specific, unambiguous accuracy: measured 1.0000
                0.95});  // method paper, unambiguous accuracy: measured 0.9822 (overall 0.8825)
}

// ---------------------------------------------------------------------------------------------
// Reports

TEST(EvaluateCli, TextReportHasAccuracyAndConfusionMatrix) {
  const std::string library = CompiledLibrary(kPlateHypotheses);
  const std::string dir = SimulateInto("sim", kPlateHypotheses, kPlateUniform, 100, 3);
  const std::string out = RunOk({"evaluate", library, "--sensor", kPlateUniform, "--input",
                                 dir + "/readings.csv", "--truth", dir + "/truth.csv"});
  EXPECT_NE(out.find("method specific"), std::string::npos) << out;
  EXPECT_NE(out.find("top-1 accuracy"), std::string::npos) << out;
  EXPECT_NE(out.find("confusion matrix"), std::string::npos) << out;
  for (const std::string& name : HypothesisNames(kPlateHypotheses)) {
    EXPECT_NE(out.find(name), std::string::npos) << name << "\n" << out;
  }
}

// Labels are any one line of UTF-8: the tables count their characters, not their bytes.
TEST(EvaluateCli, LabelsWithNonAsciiCharactersLineUp) {
  json hypotheses = json::parse(ReadTestFile(kPlateHypotheses));
  hypotheses["hypotheses"][0]["label"] = "Fl\u00e4che \u2013 Fl\u00e4che";  // 15 characters, 19 bytes
  hypotheses["hypotheses"][1]["label"] = "Kante x+";
  const std::string labelled = WriteTestFile("labelled.json", hypotheses.dump());
  const std::string library = TestPath("labelled.cfidlib");
  RunOk({"compile", labelled, "-o", library});
  const auto characters = [](const std::string& text) {
    std::size_t count = 0;
    for (const unsigned char c : text) count += (c & 0xC0) != 0x80;
    return count;
  };
  // inspect's summary: every name starts in the same column.
  const std::vector<std::string> summary = Lines(RunOk({"inspect", library, "--format", "summary"}));
  ASSERT_EQ(summary.size(), 11u);
  const std::size_t name_column = characters(summary[1].substr(0, summary[1].find("name")));
  for (std::size_t k = 2; k < summary.size(); ++k) {
    const std::string name = hypotheses["hypotheses"][k - 2]["name"];
    const std::size_t at = summary[k].rfind(name);
    ASSERT_NE(at, std::string::npos) << summary[k];
    EXPECT_EQ(characters(summary[k].substr(0, at)), name_column) << summary[k];
  }
  EXPECT_NE(summary[2].find("Fl\u00e4che \u2013 Fl\u00e4che  face-face"), std::string::npos) << summary[2];
  // evaluate's table of formations: its rows are as long as one another.
  const std::string dir = SimulateInto("sim", labelled, kPlateUniform, 10, 3);
  const std::vector<std::string> report = Lines(
      RunOk({"evaluate", library, "--sensor", kPlateUniform, "--input", dir + "/readings.csv", "--truth", dir + "/truth.csv"}));
  std::size_t header = 0;
  while (header < report.size() && report[header].rfind("true formation", 0) != 0) ++header;
  ASSERT_LT(header + 9, report.size()) << JoinLines(report);
  const std::vector<std::string> rows(report.begin() + static_cast<std::ptrdiff_t>(header),
                                      report.begin() + static_cast<std::ptrdiff_t>(header + 10));
  EXPECT_NE(rows[1].find("Fl\u00e4che \u2013 Fl\u00e4che"), std::string::npos) << JoinLines(rows);
  for (const std::string& row : rows) EXPECT_EQ(characters(row), characters(rows[0])) << JoinLines(rows);
}

TEST(EvaluateCli, JsonIsConsistent) {
  const std::string library = CompiledLibrary(kPlateHypotheses);
  const std::string dir = SimulateInto("sim", kPlateHypotheses, kPlateGaussian, 200, 4);
  for (const std::vector<std::string>& method :
       {std::vector<std::string>{}, std::vector<std::string>{"--method", "paper"}}) {
    const json e = EvaluateJson(library, kPlateGaussian, dir, method);
    SCOPED_TRACE(e.dump(2));
    for (const char* key : {"method", "readings", "correct", "accuracy", "ambiguity_radius",
                            "ambiguous", "ambiguous_share", "unambiguous_correct",
                            "unambiguous_accuracy", "seconds", "readings_per_second", "names",
                            "confusion", "formations", "feature_sets", "scores"}) {
      ASSERT_TRUE(e.contains(key)) << key;
    }
    const std::size_t readings = e["readings"].get<std::size_t>();
    const std::size_t correct = e["correct"].get<std::size_t>();
    const std::size_t ambiguous = e["ambiguous"].get<std::size_t>();
    const std::size_t unambiguous_correct = e["unambiguous_correct"].get<std::size_t>();
    const std::vector<std::string> names = e["names"].get<std::vector<std::string>>();
    EXPECT_EQ(readings, 200u);
    EXPECT_EQ(names, HypothesisNames(kPlateHypotheses));
    EXPECT_EQ(e["ambiguity_radius"].get<double>(), 3.0);

    const json& confusion = e["confusion"];
    ASSERT_EQ(confusion.size(), names.size());
    for (const json& row : confusion) ASSERT_EQ(row.size(), names.size());
    EXPECT_EQ(ConfusionSum(confusion), readings);
    EXPECT_EQ(ConfusionTrace(confusion), correct);
    EXPECT_DOUBLE_EQ(e["accuracy"].get<double>(),
                     static_cast<double>(correct) / static_cast<double>(readings));
    EXPECT_DOUBLE_EQ(e["ambiguous_share"].get<double>(),
                     static_cast<double>(ambiguous) / static_cast<double>(readings));
    EXPECT_LE(unambiguous_correct, correct);
    ASSERT_LT(ambiguous, readings);
    EXPECT_DOUBLE_EQ(e["unambiguous_accuracy"].get<double>(),
                     static_cast<double>(unambiguous_correct) /
                         static_cast<double>(readings - ambiguous));

    // Per formation: its row of the confusion matrix.
    const json& formations = e["formations"];
    ASSERT_EQ(formations.size(), names.size());
    std::size_t formation_ambiguous = 0;
    for (std::size_t t = 0; t < names.size(); ++t) {
      const json& f = formations[t];
      EXPECT_EQ(f["name"], names[t]);
      std::size_t row_sum = 0;
      for (const json& count : confusion[t]) row_sum += count.get<std::size_t>();
      EXPECT_EQ(f["readings"].get<std::size_t>(), row_sum) << names[t];
      EXPECT_EQ(f["correct"].get<std::size_t>(), confusion[t][t].get<std::size_t>()) << names[t];
      formation_ambiguous += f["ambiguous"].get<std::size_t>();
    }
    EXPECT_EQ(formation_ambiguous, ambiguous);

    // The scores: at both levels, over all readings and the unambiguous ones, each reading in
    // at most one bin; the pose level's all-readings top-1 is the confusion matrix's.
    for (const char* level : {"pose", "formation"}) {
      for (const char* set : {"all", "unambiguous"}) {
        SCOPED_TRACE(std::string(level) + " " + set);
        const json& scores = e["scores"][level][set];
        for (const char* key : {"readings", "correct", "accuracy", "expected_calibration_error",
                                "calibrated_readings", "log_loss", "log_loss_readings", "unique",
                                "unique_correct", "unique_precision", "calibration"}) {
          ASSERT_TRUE(scores.contains(key)) << key;
        }
        const std::size_t scored = scores["readings"].get<std::size_t>();
        EXPECT_EQ(scored, std::string(set) == "all" ? readings : readings - ambiguous);
        std::size_t binned = 0;
        for (const json& bin : scores["calibration"]) binned += bin["readings"].get<std::size_t>();
        EXPECT_EQ(binned, scores["calibrated_readings"].get<std::size_t>());
        EXPECT_LE(binned, scored);
        const double ece = scores["expected_calibration_error"].get<double>();
        EXPECT_GE(ece, 0.0);
        EXPECT_LE(ece, 1.0);
        EXPECT_LE(scores["unique_correct"].get<std::size_t>(), scores["unique"].get<std::size_t>());
      }
    }
    EXPECT_EQ(e["scores"]["pose"]["all"]["correct"].get<std::size_t>(), correct);
    EXPECT_EQ(e["scores"]["pose"]["unambiguous"]["correct"].get<std::size_t>(), unambiguous_correct);
    // The plate's names have no pose: every formation is its own feature set.
    EXPECT_EQ(e["feature_sets"].get<std::vector<std::string>>(), names);
    EXPECT_EQ(e["scores"]["formation"]["all"]["correct"], e["scores"]["pose"]["all"]["correct"]);
  }
}


// scripts/calibration.py scores identify's records on its own: the same top-1, ECE, log loss
// and unique precision as cfid evaluate, for both methods.
TEST(EvaluateCli, CalibrationScriptAgreesWithEvaluate) {
  const std::string library = CompiledLibrary(kPlateHypotheses);
  const std::string dir = SimulateInto("sim", kPlateHypotheses, kPlateUniform, 300, 9);
  for (const std::vector<std::string>& method :
       {std::vector<std::string>{}, std::vector<std::string>{"--method", "paper"}}) {
    std::vector<std::string> identify = {"identify", library, "--sensor", kPlateUniform, "--input",
                                         dir + "/readings.csv"};
    identify.insert(identify.end(), method.begin(), method.end());
    const std::string records = WriteTestFile("records.jsonl", RunOk(identify));
    const std::string scores_path = TestPath("scores.json");
    const std::string command = std::string("python3 ") + CFID_SOURCE_DIR + "/scripts/calibration.py '" +
                                records + "' '" + dir + "/truth.csv' --json > '" + scores_path + "'";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    const json script = json::parse(ReadTestFile(scores_path));
    const json e = EvaluateJson(library, kPlateUniform, dir, method)["scores"]["pose"]["all"];
    for (const char* key : {"accuracy", "expected_calibration_error", "log_loss", "unique_precision"}) {
      EXPECT_NEAR(script[key].get<double>(), e[key].get<double>(), 1e-12) << key;
    }
    EXPECT_EQ(script["unique"], e["unique"]);
    EXPECT_EQ(script["calibrated_readings"], e["calibrated_readings"]);
  }
}

// ---------------------------------------------------------------------------------------------
// --plot (gnuplot draws it; the machine has gnuplot-nox)

std::vector<std::string> PlotArgs(const std::string& library, const std::string& dir,
                                  const std::string& plot) {
  return {"evaluate", library, "--sensor", kPlateUniform, "--input", dir + "/readings.csv",
          "--truth", dir + "/truth.csv", "--plot", plot};
}

TEST(EvaluateCli, PlotSvg) {
  const std::string library = CompiledLibrary(kPlateHypotheses);
  const std::string dir = SimulateInto("sim", kPlateHypotheses, kPlateUniform, 60, 5);
  const std::string plot = TestPath("out.svg");
  const std::string out = RunOk(PlotArgs(library, dir, plot));
  EXPECT_NE(out.find("top-1 accuracy"), std::string::npos) << out;
  ASSERT_TRUE(std::filesystem::is_regular_file(plot));
  const std::string svg = ReadTestFile(plot);
  EXPECT_NE(svg.find("<svg"), std::string::npos) << svg.substr(0, 200);
  EXPECT_NE(svg.find("face-face"), std::string::npos);
  // The reliability diagram beside it.
  const std::string reliability = TestPath("out-reliability.svg");
  ASSERT_TRUE(std::filesystem::is_regular_file(reliability));
  const std::string diagram = ReadTestFile(reliability);
  EXPECT_NE(diagram.find("<svg"), std::string::npos) << diagram.substr(0, 200);
  EXPECT_NE(diagram.find("ECE"), std::string::npos);
  EXPECT_NE(diagram.find("calibrated"), std::string::npos);
}

TEST(EvaluateCli, PlotPng) {
  const std::string library = CompiledLibrary(kPlateHypotheses);
  const std::string dir = SimulateInto("sim", kPlateHypotheses, kPlateUniform, 60, 5);
  const std::string plot = TestPath("out.png");
  RunOk(PlotArgs(library, dir, plot));
  ASSERT_TRUE(std::filesystem::is_regular_file(plot));
  EXPECT_EQ(ReadTestFile(plot).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(ReadTestFile(TestPath("out-reliability.png")).substr(0, 8),
            std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST(EvaluateCli, PlotWithAnotherExtensionIsRefused) {
  const std::string library = CompiledLibrary(kPlateHypotheses);
  const std::string dir = SimulateInto("sim", kPlateHypotheses, kPlateUniform, 20, 5);
  const std::string plot = TestPath("out.txt");
  EXPECT_TRUE(FailsWith(PlotArgs(library, dir, plot), {plot, "--plot", ".svg", ".png"}));
  EXPECT_FALSE(std::filesystem::exists(plot));
}

// gnuplot reads tic labels as format strings; a name with '%' must still be drawn as written.
TEST(EvaluateCli, PlotOfANameWithAPercentSign) {
  std::ifstream file(kPlateHypotheses);
  json hypotheses = json::parse(file);
  hypotheses["hypotheses"][0]["name"] = "face-face-100%";
  const std::string path = WriteTestFile("percent.json", hypotheses.dump(2));
  const std::string library = CompiledLibrary(path);
  const std::string dir = SimulateInto("percent-sim", path, kPlateUniform, 20, 5);
  const std::string plot = TestPath("percent.svg");
  RunOk(PlotArgs(library, dir, plot));
  EXPECT_NE(ReadTestFile(plot).find("face-face-100%"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Bad input to cfid evaluate: exit status 2, one line `cfid: error: ...`, nothing on stdout.

// A library and a small simulation of the plate in the test's folder.
class EvaluateBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    library_ = CompiledLibrary(kPlateHypotheses);
    dir_ = SimulateInto("sim", kPlateHypotheses, kPlateUniform, kReadings, 8);
    readings_ = dir_ + "/readings.csv";
    truth_ = dir_ + "/truth.csv";
  }

  std::vector<std::string> Args(const std::string& library, const std::string& readings,
                                const std::string& truth,
                                const std::vector<std::string>& extra = {}) const {
    std::vector<std::string> args = {"evaluate", library, "--sensor", kPlateUniform,
                                     "--input", readings, "--truth", truth};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  std::vector<std::string> Args(const std::vector<std::string>& extra) const {
    return Args(library_, readings_, truth_, extra);
  }

  // truth.csv with line `line` (1: the header) replaced by `text`, written as `name`.
  std::string TruthWithLine(const std::string& name, std::size_t line, const std::string& text) const {
    std::vector<std::string> lines = Lines(ReadTestFile(truth_));
    EXPECT_LT(line - 1, lines.size());
    lines.at(line - 1) = text;
    return WriteTestFile(name, JoinLines(lines));
  }
  // The fields of line `line` of truth.csv.
  std::vector<std::string> TruthFields(std::size_t line) const {
    return Fields(Lines(ReadTestFile(truth_)).at(line - 1));
  }

  static constexpr int kReadings = 20;
  std::string library_, dir_, readings_, truth_;
};

std::string JoinFields(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t j = 0; j < fields.size(); ++j) line += (j ? "," : "") + fields[j];
  return line;
}

TEST_F(EvaluateBadInput, TheGoodInputIsAccepted) {
  const json e = EvaluateJson(library_, kPlateUniform, dir_);
  EXPECT_EQ(e["readings"].get<std::size_t>(), static_cast<std::size_t>(kReadings));
}

TEST_F(EvaluateBadInput, HeaderOnlyFiles) {
  const std::string readings = WriteTestFile("empty-readings.csv", std::string(kReadingsHeader) + "\n");
  const std::string truth = WriteTestFile("empty-truth.csv", std::string(kTruthHeader) + "\n");
  EXPECT_TRUE(FailsWith(Args(library_, readings, truth), {readings, truth, "no readings"}));
}

TEST_F(EvaluateBadInput, SeedOutOfRange) {
  for (const char* seed : {"-1", "18446744073709551616", "1e3"}) {
    EXPECT_TRUE(FailsWith(Args({"--method", "paper", "--seed", seed}), {"--seed", seed}));
  }
}

TEST_F(EvaluateBadInput, MissingLibrary) {
  const std::string missing = TestPath("missing.cfidlib");
  EXPECT_TRUE(FailsWith(Args(missing, readings_, truth_, {}), {missing, "cannot open"}));
}

TEST_F(EvaluateBadInput, CorruptLibrary) {
  const std::string garbage = WriteTestFile("garbage.cfidlib", "garbage!\x01\x02");
  EXPECT_TRUE(FailsWith(Args(garbage, readings_, truth_, {}), {garbage, "not a cfid library"}));

  std::string bytes = ReadTestFile(library_);
  ASSERT_GT(bytes.size(), 100u);
  bytes[bytes.size() - 10] = static_cast<char>(bytes[bytes.size() - 10] ^ 0xff);
  const std::string flipped = WriteTestFile("flipped.cfidlib", bytes);
  EXPECT_TRUE(FailsWith(Args(flipped, readings_, truth_, {}), {flipped, "checksum"}));

  const std::string truncated = WriteTestFile("truncated.cfidlib", ReadTestFile(library_).substr(0, 40));
  EXPECT_TRUE(FailsWith(Args(truncated, readings_, truth_, {}), {truncated, "truncated"}));
}

TEST_F(EvaluateBadInput, MissingTruthFile) {
  const std::string missing = TestPath("missing-truth.csv");
  EXPECT_TRUE(FailsWith(Args(library_, readings_, missing), {missing, "cannot open"}));
}

// The message names the record and the name, not the truth file (reported: SPEC §4 asks for it).
TEST_F(EvaluateBadInput, TruthNameNotInLibrary) {
  std::vector<std::string> fields = TruthFields(5);  // record 3
  fields[1] = "no-such-formation";
  const std::string truth = TruthWithLine("bad-name.csv", 5, JoinFields(fields));
  EXPECT_TRUE(FailsWith(Args(library_, readings_, truth),
                        {"truth record 3", "'no-such-formation'", "not in the library"}));
}

// The message gives both counts, not the files (reported: SPEC §4 asks for them).
TEST_F(EvaluateBadInput, ReadingsAndTruthDifferInNumber) {
  std::vector<std::string> lines = Lines(ReadTestFile(truth_));
  lines.resize(6);  // header and 5 records
  const std::string truth = WriteTestFile("short-truth.csv", JoinLines(lines));
  EXPECT_TRUE(FailsWith(Args(library_, readings_, truth),
                        {"readings (20)", "truth records (5)", "differ in number"}));

  std::vector<std::string> readings_lines = Lines(ReadTestFile(readings_));
  readings_lines.pop_back();
  const std::string readings = WriteTestFile("short-readings.csv", JoinLines(readings_lines));
  EXPECT_TRUE(FailsWith(Args(library_, readings, truth_),
                        {"readings (19)", "truth records (20)", "differ in number"}));
}

TEST_F(EvaluateBadInput, TruthIndexOutOfOrder) {
  std::vector<std::string> fields = TruthFields(4);  // record 2
  ASSERT_EQ(fields[0], "2");
  fields[0] = "7";
  const std::string truth = TruthWithLine("order.csv", 4, JoinFields(fields));
  EXPECT_TRUE(FailsWith(Args(library_, readings_, truth),
                        {truth, "line 4", "index must be 2", "\"7\""}));
}

TEST_F(EvaluateBadInput, TruthHeaderWithoutName) {
  const std::string truth = TruthWithLine("no-name.csv", 1, "index,label,fx,fy,fz,mx,my,mz");
  EXPECT_TRUE(FailsWith(Args(library_, readings_, truth), {truth, "line 1", "no column name"}));
}

TEST_F(EvaluateBadInput, TruthWithEmptyName) {
  std::vector<std::string> fields = TruthFields(2);
  fields[1] = "";
  const std::string truth = TruthWithLine("empty-name.csv", 2, JoinFields(fields));
  EXPECT_TRUE(FailsWith(Args(library_, readings_, truth), {truth, "line 2", "name is empty"}));
}

TEST_F(EvaluateBadInput, ReadingsWithNaN) {
  std::vector<std::string> lines = Lines(ReadTestFile(readings_));
  lines.at(2) = "nan,1,2,3,4,5";
  const std::string readings = WriteTestFile("nan.csv", JoinLines(lines));
  EXPECT_TRUE(FailsWith(Args(library_, readings, truth_),
                        {readings, "line 3", "fx", "not a finite number"}));
}

TEST_F(EvaluateBadInput, UnknownMethod) {
  EXPECT_TRUE(FailsWith(Args({"--method", "bogus"}), {"method", "'bogus'", "paper or specific"}));
}

TEST_F(EvaluateBadInput, AmbiguityRadiusNotPositiveAndFinite) {
  for (const char* radius : {"0", "nan", "-1", "inf"}) {
    SCOPED_TRACE(radius);
    EXPECT_TRUE(FailsWith(Args({"--ambiguity-radius", radius}), {"ambiguity radius", "> 0"}));
  }
  EXPECT_TRUE(FailsWith(Args({"--ambiguity-radius", "abc"}), {"--ambiguity-radius", "abc"}));
}

// ---------------------------------------------------------------------------------------------
// cfid evaluate --track: one sequence, the Tracker's answers beside the single-reading ones.

constexpr std::size_t kSegment = 300;

// One sequence: kSegment light-load readings (0.5 to 5 N, where single readings err more often)
// of face-face, then kSegment of edge-face-x+, as readings.csv and truth.csv in
// TestPath("sequence") (the second part's truth renumbered to follow the first).
std::string PlateSequence() {
  const std::string dir = TestPath("sequence");
  std::string readings = std::string(kReadingsHeader) + "\n";
  std::string truth = std::string(kTruthHeader) + "\n";
  std::size_t index = 0;
  int seed = 21;
  for (const char* formation : {"face-face", "edge-face-x+"}) {
    const std::string part = TestPath(std::string("part-") + formation);
    RunOk({"simulate", kPlateHypotheses, "--sensor", kPlateUniform, "--trials",
           std::to_string(kSegment), "--seed", std::to_string(seed++), "--formation", formation,
           "--min-normal-force", "0.5", "--max-normal-force", "5", "-o", part});
    const std::vector<std::string> reading_lines = Lines(ReadTestFile(part + "/readings.csv"));
    const std::vector<std::string> truth_lines = Lines(ReadTestFile(part + "/truth.csv"));
    for (std::size_t k = 1; k < reading_lines.size(); ++k) readings += reading_lines[k] + "\n";
    for (std::size_t k = 1; k < truth_lines.size(); ++k) {
      std::vector<std::string> fields = Fields(truth_lines[k]);
      fields[0] = std::to_string(index++);
      for (std::size_t j = 0; j < fields.size(); ++j) truth += (j ? "," : "") + fields[j];
      truth += "\n";
    }
  }
  std::filesystem::create_directories(dir);
  WriteTestFile("sequence/readings.csv", readings);
  WriteTestFile("sequence/truth.csv", truth);
  return dir;
}

std::vector<std::string> TrackArgs(const std::string& library, const std::string& dir,
                                   const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"evaluate", library, "--sensor", kPlateUniform, "--input",
                                   dir + "/readings.csv", "--truth", dir + "/truth.csv", "--track"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// The answers' sequence scores as evaluate --track --json writes them.
json SequenceScoresJson(const SequenceScores& s) {
  return {{"readings", s.readings},
          {"correct", s.correct},
          {"settled_readings", s.settled_readings},
          {"settled_correct", s.settled_correct},
          {"switches", s.switches},
          {"detected", s.delays.size()},
          {"missed", s.missed()},
          {"delays", s.delays},
          {"false_switches", s.false_switches}};
}

// The counts of `scores` (the fields SequenceScoresJson writes).
json Counts(const json& scores) {
  json counts;
  for (const char* key : {"readings", "correct", "settled_readings", "settled_correct", "switches",
                          "detected", "missed", "delays", "false_switches"}) {
    counts[key] = scores[key];
  }
  return counts;
}

// The report's counts are ScoreSequence's on the answers `cfid identify --track` gives the same
// readings (its `best` and `single_best`), and the single-reading ones those of plain
// `cfid evaluate`; the rates follow from the counts.
TEST(EvaluateTrackCli, JsonScoresTheTrackedAndTheSingleAnswersSideBySide) {
  const std::string library = CompiledLibrary(kPlateHypotheses);
  const std::string dir = PlateSequence();
  const json e = json::parse(RunOk(TrackArgs(library, dir, {"--json"})));
  SCOPED_TRACE(e.dump(2));
  for (const char* key : {"method", "readings", "settle", "track", "seconds", "readings_per_second",
                          "names", "feature_sets", "tracked", "single"}) {
    ASSERT_TRUE(e.contains(key)) << key;
  }
  EXPECT_EQ(e["method"], "specific");
  EXPECT_EQ(e["readings"], 2 * kSegment);
  EXPECT_EQ(e["settle"], 50);
  EXPECT_EQ(e["track"], json({{"switch_rate", 1e-3}, {"jump_share", 0.01},
                              {"outlier_probability", 1e-3}, {"lag", 0}, {"window", 1}}));
  EXPECT_EQ(e["names"].get<std::vector<std::string>>(), HypothesisNames(kPlateHypotheses));

  std::map<std::string, std::size_t> index_of;
  for (std::size_t i = 0; i < e["names"].size(); ++i) index_of[e["names"][i].get<std::string>()] = i;
  std::vector<std::size_t> truth, tracked, single;
  for (const TruthRecord& r : LoadTruthCsv(dir + "/truth.csv")) truth.push_back(index_of.at(r.name));
  const std::vector<std::string> records =
      Lines(RunOk({"identify", library, "--sensor", kPlateUniform, "--input", dir + "/readings.csv",
                   "--track", "--top", "1"}));
  for (const std::string& line : records) {
    const json r = json::parse(line);
    tracked.push_back(index_of.at(r["best"].get<std::string>()));
    single.push_back(index_of.at(r["single_best"].get<std::string>()));
  }
  ASSERT_EQ(tracked.size(), 2 * kSegment);
  EXPECT_EQ(Counts(e["tracked"]["pose"]), SequenceScoresJson(ScoreSequence(tracked, truth, 50)));
  EXPECT_EQ(Counts(e["single"]["pose"]), SequenceScoresJson(ScoreSequence(single, truth, 50)));
  // The plate's formations are their own feature sets.
  EXPECT_EQ(e["tracked"]["formation"], e["tracked"]["pose"]);
  EXPECT_EQ(e["single"]["formation"], e["single"]["pose"]);
  const json plain = EvaluateJson(library, kPlateUniform, dir);
  EXPECT_EQ(e["single"]["pose"]["correct"], plain["correct"]);

  for (const char* answers : {"tracked", "single"}) {
    SCOPED_TRACE(answers);
    const json& s = e[answers]["pose"];
    const double n = s["readings"].get<double>();
    EXPECT_EQ(s["switches"], 1);
    EXPECT_EQ(s["settled_readings"], 2 * kSegment - 2 * 50);
    EXPECT_DOUBLE_EQ(s["accuracy"].get<double>(), s["correct"].get<double>() / n);
    EXPECT_DOUBLE_EQ(s["settled_accuracy"].get<double>() + s["settled_error_rate"].get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(s["false_switches_per_10k"].get<double>(), 1e4 * s["false_switches"].get<double>() / n);
  }
  // What the filter is for: it follows the switch, is more often right once settled, and
  // hardly ever changes its answer when nothing changed.
  const json& t = e["tracked"]["pose"];
  const json& o = e["single"]["pose"];
  EXPECT_EQ(t["missed"], 0);
  EXPECT_GT(t["settled_accuracy"].get<double>(), o["settled_accuracy"].get<double>());
  EXPECT_LT(t["false_switches"].get<std::size_t>(), o["false_switches"].get<std::size_t>());
}

TEST(EvaluateTrackCli, TextReportHasBothColumnsAndEveryRow) {
  const std::string library = CompiledLibrary(kPlateHypotheses);
  const std::string dir = PlateSequence();
  const std::string out = RunOk(TrackArgs(library, dir, {"--settle", "20"}));
  for (const char* part : {"600 readings", "true switches: 1", "at least 20", "tracked", "single reading",
                           "accuracy, settled", "error rate, settled", "median detection delay",
                           "p95 detection delay", "missed switches", "false switches per 10,000",
                           "formation (its feature set)"}) {
    EXPECT_NE(out.find(part), std::string::npos) << part << "\n" << out;
  }
  // Beyond every segment nothing is settled.
  const std::string none = RunOk(TrackArgs(library, dir, {"--settle", "1000"}));
  EXPECT_NE(none.find("settled: 0 readings"), std::string::npos) << none;
  EXPECT_NE(none.find("n/a"), std::string::npos) << none;
}

// --settle and the model options reach the scores and the Tracker.
TEST(EvaluateTrackCli, SettleAndTrackingOptionsAreUsed) {
  const std::string library = CompiledLibrary(kPlateHypotheses);
  const std::string dir = PlateSequence();
  const json all = json::parse(RunOk(TrackArgs(library, dir, {"--settle", "0", "--json"})));
  EXPECT_EQ(all["settle"], 0);
  EXPECT_EQ(all["tracked"]["pose"]["settled_readings"], 2 * kSegment);
  const json lagged = json::parse(RunOk(TrackArgs(
      library, dir, {"--lag", "20", "--switch-rate", "0.01", "--jump-share", "0.5",
                     "--outlier-probability", "0", "--window", "3", "--json"})));
  EXPECT_EQ(lagged["track"], json({{"switch_rate", 0.01}, {"jump_share", 0.5},
                                   {"outlier_probability", 0.0}, {"lag", 20}, {"window", 3}}));
  EXPECT_EQ(lagged["readings"], 2 * kSegment);
  // The single-reading answers do not depend on the tracker.
  for (const char* key : {"correct", "delays", "false_switches"}) {
    EXPECT_EQ(lagged["single"]["pose"][key], all["single"]["pose"][key]) << key;
  }
}

// Bad options of evaluate --track: exit status 2, one line `cfid: error: ...`.
TEST(EvaluateTrackCli, RefusesBadOptions) {
  const std::string library = CompiledLibrary(kPlateHypotheses);
  const std::string dir = SimulateInto("sim", kPlateHypotheses, kPlateUniform, 20, 8);
  for (const auto& [option, value, parts] :
       std::vector<std::tuple<std::string, std::string, std::vector<std::string>>>{
           {"--settle", "-1", {"--settle", "-1", "whole number"}},
           {"--settle", "1.5", {"--settle", "1.5"}},
           {"--settle", "x", {"--settle", "x"}},
           {"--switch-rate", "0", {"switch rate must be in (0, 1)"}},
           {"--switch-rate", "1", {"switch rate must be in (0, 1)"}},
           {"--switch-rate", "abc", {"--switch-rate", "abc"}},
           {"--jump-share", "0", {"jump share must be in (0, 1]"}},
           {"--outlier-probability", "1", {"outlier probability must be in [0, 1)"}},
           {"--lag", "-1", {"lag"}},
           {"--lag", "x", {"--lag"}},
           {"--window", "0", {"window must be a whole number of readings in [1, 10000] (got 0)"}},
           {"--window", "1.5", {"window", "(got 1.5)"}}}) {
    EXPECT_TRUE(FailsWith(TrackArgs(library, dir, {option, value}), parts)) << option << " " << value;
  }
  // Options of the tracked report need --track; the plain report's options exclude it.
  std::vector<std::string> plain = TrackArgs(library, dir);
  plain.pop_back();
  for (const auto& [option, value] : std::vector<std::pair<std::string, std::string>>{
           {"--settle", "5"}, {"--switch-rate", "0.01"}, {"--jump-share", "0.5"},
           {"--outlier-probability", "0"}, {"--lag", "3"}, {"--window", "3"}}) {
    std::vector<std::string> args = plain;
    args.insert(args.end(), {option, value});
    EXPECT_TRUE(FailsWith(args, {option + " needs --track"})) << option;
  }
  EXPECT_TRUE(FailsWith(TrackArgs(library, dir, {"--plot", TestPath("out.svg")}), {"--track", "--plot"}));
  EXPECT_TRUE(FailsWith(TrackArgs(library, dir, {"--ambiguity-radius", "2"}), {"--track", "--ambiguity-radius"}));
  // The paper method has no likelihoods to track.
  EXPECT_TRUE(FailsWith(TrackArgs(library, dir, {"--method", "paper"}), {"specific method"}));
}

// Bad files of evaluate --track, as without it: the record or the counts named.
TEST(EvaluateTrackCli, RefusesBadFiles) {
  const std::string library = CompiledLibrary(kPlateHypotheses);
  const std::string dir = SimulateInto("sim", kPlateHypotheses, kPlateUniform, 20, 8);
  std::vector<std::string> lines = Lines(ReadTestFile(dir + "/truth.csv"));
  std::vector<std::string> fields = Fields(lines.at(4));  // record 3
  fields[1] = "no-such-formation";
  lines[4] = JoinFields(fields);
  std::filesystem::create_directories(TestPath("bad"));
  std::filesystem::create_directories(TestPath("short"));
  WriteTestFile("bad/truth.csv", JoinLines(lines));
  std::filesystem::copy_file(dir + "/readings.csv", TestPath("bad/readings.csv"));
  EXPECT_TRUE(FailsWith(TrackArgs(library, TestPath("bad")),
                        {"truth record 3", "'no-such-formation'", "not in the library"}));
  lines = Lines(ReadTestFile(dir + "/truth.csv"));
  lines.resize(6);
  WriteTestFile("short/truth.csv", JoinLines(lines));
  std::filesystem::copy_file(dir + "/readings.csv", TestPath("short/readings.csv"));
  EXPECT_TRUE(FailsWith(TrackArgs(library, TestPath("short")),
                        {"readings (20)", "truth records (5)", "differ in number"}));
}

// ---------------------------------------------------------------------------------------------
// Bad input to cfid simulate. Nothing is written when it fails.

std::vector<std::string> SimulateArgs(const std::string& hypotheses, const std::string& sensor,
                                      const std::string& out,
                                      const std::vector<std::string>& extra = {},
                                      const std::string& trials = "10") {
  std::vector<std::string> args = {"simulate", hypotheses, "--sensor", sensor, "--trials", trials,
                                   "--seed", "1", "-o", out};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST(SimulateBadInput, ZeroTrials) {
  const std::string out = TestPath("out");
  EXPECT_TRUE(FailsWith(SimulateArgs(kPlateHypotheses, kPlateUniform, out, {}, "0"),
                        {"trials", "got 0"}));
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_TRUE(FailsWith(SimulateArgs(kPlateHypotheses, kPlateUniform, out, {}, "abc"),
                        {"--trials", "abc"}));
}

TEST(SimulateBadInput, SeedOutOfRange) {
  const std::string out = TestPath("out");
  for (const char* seed : {"-1", "18446744073709551616", "x"}) {
    std::vector<std::string> args = SimulateArgs(kPlateHypotheses, kPlateUniform, out);
    args[7] = seed;  // the value of --seed
    EXPECT_TRUE(FailsWith(args, {"--seed", seed}));
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(SimulateBadInput, ForcesBeyondTheReadingRange) {
  const std::string out = TestPath("out");
  EXPECT_TRUE(FailsWith(SimulateArgs(kPlateHypotheses, kPlateUniform, out,
                                     {"--min-normal-force", "1e308", "--max-normal-force", "1e308"}),
                        {"max normal force"}));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(SimulateBadInput, BadLoadSharingOrUnknownFormation) {
  const std::string out = TestPath("out");
  EXPECT_TRUE(FailsWith(SimulateArgs(kPlateHypotheses, kPlateUniform, out, {"--load-sharing", "dirichlet:-2"}),
                        {"--load-sharing", "dirichlet:-2"}));
  EXPECT_TRUE(FailsWith(SimulateArgs(kPlateHypotheses, kPlateUniform, out, {"--load-sharing", "even"}),
                        {"--load-sharing", "even", "dominant"}));
  EXPECT_TRUE(FailsWith(SimulateArgs(kPlateHypotheses, kPlateUniform, out, {"--formation", "edge-face-z+"}),
                        {"--formation", "edge-face-z+", kPlateHypotheses}));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(SimulateCli, LoadSharingAndFormationSelectWhatIsDrawn) {
  const std::string out = TestPath("dirichlet");
  RunOk(SimulateArgs(kPlateHypotheses, kPlateUniform, out,
                     {"--load-sharing", "dirichlet:0.3", "--formation", "face-face", "--formation",
                      "vertex-face-x+y-"},
                     "50"));
  const std::vector<cfid::TruthRecord> truth = cfid::LoadTruthCsv(out + "/truth.csv");
  ASSERT_EQ(truth.size(), 50u);
  std::set<std::string> names;
  for (const cfid::TruthRecord& r : truth) names.insert(r.name);
  EXPECT_EQ(names, (std::set<std::string>{"face-face", "vertex-face-x+y-"}));
}

// A trajectory: one row per reading, and the formation changes only to a neighbour.
TEST(SimulateCli, TrajectoryChangesToNeighboursAfterDwellsOfAboutTheMean) {
  const std::string dir = TestPath("trajectory");
  const std::string out = RunOk({"simulate", kPegHypotheses, "--sensor", kPegUniform, "--trials",
                                 "3000", "--seed", "4", "--trajectory", "--dwell", "30", "-o", dir});
  EXPECT_NE(out.find("3000 readings"), std::string::npos) << out;
  EXPECT_NE(out.find("changes"), std::string::npos) << out;
  const std::vector<std::string> readings = Lines(ReadTestFile(dir + "/readings.csv"));
  ASSERT_EQ(readings.size(), 3001u);
  EXPECT_EQ(readings[0], kReadingsHeader);
  const std::vector<cfid::TruthRecord> truth = cfid::LoadTruthCsv(dir + "/truth.csv");
  ASSERT_EQ(truth.size(), 3000u);

  const std::vector<ContactFormation> formations = LoadHypotheses(kPegHypotheses);
  const NeighbourGraph graph = ComputeNeighbours(formations);
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < formations.size(); ++i) index[formations[i].name()] = i;
  std::size_t changes = 0, jumps = 0, run = 1;
  for (std::size_t k = 1; k < truth.size(); ++k) {
    if (truth[k].name == truth[k - 1].name) {
      ++run;
      continue;
    }
    // A neighbour, but for the share of changes that jump (kTrajectoryJumpShare).
    const std::vector<std::uint32_t>& next = graph.neighbours(index.at(truth[k - 1].name));
    jumps += !next.empty() && std::find(next.begin(), next.end(), index.at(truth[k].name)) == next.end();
    EXPECT_GE(run, 15u) << "reading " << k;
    EXPECT_LE(run, 45u) << "reading " << k;
    ++changes;
    run = 1;
  }
  // About 3000 / 30 = 100 dwells, a tenth of them jumps.
  EXPECT_LE(jumps, changes / 4);
  EXPECT_GT(changes, 80u);
  EXPECT_LT(changes, 120u);
  EXPECT_NE(out.find(std::to_string(changes) + " changes"), std::string::npos) << out;
}

TEST(SimulateCli, TrajectoryDefaultDwellAndSameSeedSameBytes) {
  const std::string a = TestPath("a"), b = TestPath("b");
  for (const std::string& dir : {a, b}) {
    RunOk({"simulate", kPlateHypotheses, "--sensor", kPlateGaussian, "--trials", "2000", "--seed",
           "8", "--trajectory", "-o", dir});
  }
  for (const char* file : {"/readings.csv", "/truth.csv"}) {
    EXPECT_EQ(ReadTestFile(a + file), ReadTestFile(b + file)) << file;
  }
  // Dwells of 250 to 750 readings (the mean is 500); the last one is cut.
  const std::vector<cfid::TruthRecord> truth = cfid::LoadTruthCsv(a + "/truth.csv");
  ASSERT_EQ(truth.size(), 2000u);
  std::size_t run = 1, changes = 0;
  for (std::size_t k = 1; k < truth.size(); ++k) {
    if (truth[k].name == truth[k - 1].name) {
      ++run;
      continue;
    }
    EXPECT_GE(run, 250u);
    EXPECT_LE(run, 750u);
    ++changes;
    run = 1;
  }
  EXPECT_GE(changes, 2u);
  EXPECT_LE(changes, 8u);
}

TEST(SimulateBadInput, DwellWithoutTrajectory) {
  const std::string out = TestPath("out");
  EXPECT_TRUE(FailsWith(SimulateArgs(kPlateHypotheses, kPlateUniform, out, {"--dwell", "20"}),
                        {"--dwell", "--trajectory"}));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(SimulateBadInput, DwellNotAFiniteNumberAtLeastOne) {
  const std::string out = TestPath("out");
  for (const char* dwell : {"0", "-5", "0.5", "nan", "inf"}) {
    SCOPED_TRACE(dwell);
    EXPECT_TRUE(FailsWith(SimulateArgs(kPlateHypotheses, kPlateUniform, out, {"--trajectory", "--dwell", dwell}),
                          {"mean dwell", ">= 1"}));
  }
  EXPECT_TRUE(FailsWith(SimulateArgs(kPlateHypotheses, kPlateUniform, out, {"--trajectory", "--dwell", "abc"}),
                        {"--dwell", "abc"}));
  EXPECT_TRUE(FailsWith(SimulateArgs(kPlateHypotheses, kPlateUniform, out, {"--trajectory", "--dwell"}),
                        {"--dwell"}));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(SimulateBadInput, NegativeMinNormalForce) {
  const std::string out = TestPath("out");
  EXPECT_TRUE(FailsWith(
      SimulateArgs(kPlateHypotheses, kPlateUniform, out, {"--min-normal-force", "-1"}),
      {"normal force", "0 < min"}));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(SimulateBadInput, FrictionUseAboveOne) {
  const std::string out = TestPath("out");
  EXPECT_TRUE(FailsWith(
      SimulateArgs(kPlateHypotheses, kPlateUniform, out, {"--max-friction-use", "2"}),
      {"friction use", "[0, 1]"}));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(SimulateBadInput, MissingHypothesesFile) {
  const std::string missing = TestPath("missing.json");
  EXPECT_TRUE(FailsWith(SimulateArgs(missing, kPlateUniform, TestPath("out")),
                        {missing, "cannot open"}));
}

TEST(SimulateBadInput, SensorFileWithBadJson) {
  const std::string sensor = WriteTestFile("sensor.json", "{\"format\": ");
  EXPECT_TRUE(FailsWith(SimulateArgs(kPlateHypotheses, sensor, TestPath("out")),
                        {sensor, "invalid JSON"}));
}

TEST(SimulateBadInput, OutputFolderUnderARegularFile) {
  const std::string file = WriteTestFile("file", "not a folder\n");
  const std::string out = file + "/sub";
  EXPECT_TRUE(FailsWith(SimulateArgs(kPlateHypotheses, kPlateUniform, out),
                        {out, "cannot create the output folder"}));
  EXPECT_EQ(ReadTestFile(file), "not a folder\n");
}

// The message names the formation, not the hypotheses file or field (reported: SPEC §4 asks
// for them).
TEST(SimulateBadInput, FormationNameWithComma) {
  std::ifstream file(kPlateHypotheses);
  json hypotheses = json::parse(file);
  hypotheses["hypotheses"][2]["name"] = "edge,face";
  const std::string path = WriteTestFile("comma.json", hypotheses.dump(2));
  const std::string out = TestPath("out");
  EXPECT_TRUE(FailsWith(SimulateArgs(path, kPlateUniform, out), {"comma.json", "hypotheses[2].name", "comma"}));
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace cfid
