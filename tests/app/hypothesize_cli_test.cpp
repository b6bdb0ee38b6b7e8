// `cfid hypothesize` as a real process, feeding the rest of the pipeline (docs/hypothesis.md):
// each bundled scene goes hypothesize -> compile -> identify -> simulate -> evaluate. The
// block-on-plate scene answers the paper's two readings as the hand-written hypotheses do; the
// peg-in-hole scene gives the evaluation set's untilted formations with their points and normals.

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_cfid.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using nlohmann::json;
using testing::Describe;
using testing::Outcome;
using testing::ReadTestFile;
using testing::RunCfid;
using testing::RunOk;
using testing::TestPath;

const std::string kExamples = std::string(CFID_SOURCE_DIR) + "/examples/";

json ReadJson(const std::string& path) { return json::parse(ReadTestFile(path)); }

// The first JSON line of `cfid identify` on one reading.
json IdentifyBest(const std::string& library, const std::string& sensor, const std::string& readings) {
  const std::string out = RunOk({"identify", library, "--sensor", sensor, "--input", readings});
  return json::parse(out.substr(0, out.find('\n')));
}

// Runs simulate and evaluate (specific method) on `hypotheses`, returning the evaluation's JSON.
json SimulateAndEvaluate(const std::string& hypotheses, const std::string& library, const std::string& sensor,
                         int trials) {
  const std::string dir = TestPath("sim");
  RunOk({"simulate", hypotheses, "--sensor", sensor, "--trials", std::to_string(trials), "--seed", "6", "-o", dir});
  return json::parse(RunOk({"evaluate", library, "--sensor", sensor, "--input", dir + "/readings.csv", "--truth",
                            dir + "/truth.csv", "--json"}));
}

TEST(HypothesizeCli, BlockOnPlateThroughThePipeline) {
  const std::string hypotheses = TestPath("plate.json");
  const std::string out = RunOk({"hypothesize", kExamples + "scenes/block-on-plate.json", "-o", hypotheses});
  EXPECT_EQ(out.rfind("cfid: 9 orientations, ", 0), 0u) << out;
  EXPECT_NE(out.find("wrote 9 hypotheses to " + hypotheses), std::string::npos) << out;
  const std::string library = TestPath("plate.cfidlib");
  RunOk({"compile", hypotheses, "-o", library});

  // The paper's readings get the formations the hand-written hypotheses give them (examples/paper).
  const json face = IdentifyBest(library, kExamples + "paper/sensor-face-face.json",
                                 kExamples + "paper/reading-face-face.csv");
  EXPECT_EQ(face["best"], "W.v0~plate.f5+W.v1~plate.f5+W.v2~plate.f5+W.v3~plate.f5@o0") << face.dump();
  // Each formation's short label travels from the hypotheses file through the library into the
  // records and inspect's summary.
  EXPECT_EQ(face["hypotheses"][0]["label"], "plate(4) @o0") << face.dump();
  const std::string summary = RunOk({"inspect", library, "--format", "summary"});
  EXPECT_NE(summary.find("arithmetic  label         name\n"), std::string::npos) << summary;
  EXPECT_NE(summary.find("exact       plate(4) @o0  W.v0~plate.f5+W.v1~plate.f5+W.v2~plate.f5+W.v3~plate.f5@o0\n"),
            std::string::npos)
      << summary;
  const json vertex = IdentifyBest(library, kExamples + "paper/sensor-vertex-face.json",
                                   kExamples + "paper/reading-vertex-face.csv");
  EXPECT_EQ(vertex["case"], "several") << vertex.dump();  // the corner, or a larger formation on it
  // vertex-face-x+y-: W's vertex 1 is (+1.25, -4.12, -5).
  EXPECT_EQ(vertex["best"].get<std::string>().rfind("W.v1~plate.f5@o", 0), 0u) << vertex.dump();

  const json e = SimulateAndEvaluate(hypotheses, library, kExamples + "evaluation/plate/sensor-uniform.json", 300);
  EXPECT_EQ(e["readings"], 300);
  EXPECT_EQ(e["names"].size(), 9u);
  EXPECT_GE(e["unambiguous_accuracy"].get<double>(), 0.98) << e.dump();
  EXPECT_GE(e["accuracy"].get<double>(), 0.75) << e.dump();
  // Scored at the formation level too: the names without their pose, confidences summed.
  std::set<std::string> sets;
  for (const json& name : e["names"]) {
    const std::string s = name.get<std::string>();
    sets.insert(s.substr(0, s.rfind('@')));
  }
  EXPECT_EQ(e["feature_sets"].size(), sets.size());
  EXPECT_GE(e["scores"]["formation"]["all"]["accuracy"].get<double>(), e["accuracy"].get<double>());
  EXPECT_LE(e["scores"]["pose"]["all"]["expected_calibration_error"].get<double>(), 0.1) << e.dump();
  EXPECT_GE(e["scores"]["pose"]["all"]["unique_precision"].get<double>(), 0.97) << e.dump();
}

// The evaluation set's formation `name` has a generated counterpart at the nominal orientation
// with the same contact normals and points, up to the sampled height of the rim crossings.
void ExpectCounterpart(const json& generated, const json& evaluation_set, const std::string& name) {
  const auto named = std::find_if(evaluation_set["hypotheses"].begin(), evaluation_set["hypotheses"].end(),
                                  [&](const json& h) { return h["name"] == name; });
  ASSERT_NE(named, evaluation_set["hypotheses"].end()) << name;
  const json& wanted = (*named)["contacts"];
  int found = 0;
  for (const json& h : generated["hypotheses"]) {
    if (h["pose"]["orientation"] != 0 || h["contacts"].size() != wanted.size()) continue;
    const bool same = std::all_of(wanted.begin(), wanted.end(), [&](const json& w) {
      return std::any_of(h["contacts"].begin(), h["contacts"].end(), [&](const json& c) {
        double distance = 0;
        for (int i = 0; i < 3; ++i) {
          distance = std::max(distance, std::abs(c["point"][i].get<double>() - w["point"][i].get<double>()));
        }
        return c["normal"] == w["normal"] && distance <= 0.1;
      });
    });
    found += same;
  }
  EXPECT_EQ(found, 1) << name;
}

TEST(HypothesizeCli, PegInHoleThroughThePipeline) {
  const std::string hypotheses = TestPath("peg.json");
  RunOk({"hypothesize", kExamples + "scenes/peg-in-hole.json", "-o", hypotheses});
  const json generated = ReadJson(hypotheses);
  const json evaluation_set = ReadJson(kExamples + "evaluation/peg-in-hole/hypotheses.json");
  for (const std::string name : {"floor", "wall-x+", "wall-y+"}) ExpectCounterpart(generated, evaluation_set, name);

  const std::string library = TestPath("peg.cfidlib");
  RunOk({"compile", hypotheses, "-o", library});
  const std::string sensor = kExamples + "evaluation/peg-in-hole/sensor-gaussian.json";
  const json e = SimulateAndEvaluate(hypotheses, library, sensor, 300);
  EXPECT_EQ(e["readings"], 300);
  EXPECT_EQ(e["names"].size(), generated["hypotheses"].size());
  EXPECT_GE(e["unambiguous_accuracy"].get<double>(), 0.9) << e.dump();
}

TEST(HypothesizeCli, ResolutionSetsTheOrientationGrid) {
  const std::string scene = kExamples + "scenes/block-on-plate.json";
  const std::string out = RunOk({"hypothesize", scene, "-o", TestPath("h.json"), "--resolution", "5"});
  EXPECT_EQ(out.rfind("cfid: 25 orientations, ", 0), 0u) << out;
  // Finer tilts of the same block give the same kinds of formation at more orientations.
  const json h = ReadJson(TestPath("h.json"));
  EXPECT_EQ(h["hypotheses"].size(), 25u);
  const std::string one = RunOk({"hypothesize", scene, "-o", TestPath("one.json"), "--resolution", "1"});
  EXPECT_EQ(one.rfind("cfid: 1 orientation, ", 0), 0u) << one;
  EXPECT_EQ(ReadJson(TestPath("one.json"))["hypotheses"].size(), 1u);
}

}  // namespace
}  // namespace cfid
