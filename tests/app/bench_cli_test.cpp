// `cfid bench` as a user runs it: a real process, its JSON (docs/benchmarks.md), and the plot
// script that draws it. Nothing here asserts a time: speed is measured, never tested.

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_cfid.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using json = nlohmann::json;
using testing::Describe;
using testing::FailsWith;
using testing::Outcome;
using testing::ReadTestFile;
using testing::RunCfid;
using testing::TestPath;
using testing::WriteTestFile;

const json& QuickBench() {
  static const json bench = [] {
    const Outcome o = RunCfid({"bench", "--quick", "--json"});
    EXPECT_TRUE(o.exited && o.status == 0) << Describe({"bench", "--quick", "--json"}, o);
    EXPECT_EQ(o.err, "");
    return json::parse(o.out);
  }();
  return bench;
}

TEST(BenchCliTest, QuickJsonHasEveryDocumentedField) {
  const json& b = QuickBench();
  EXPECT_EQ(b["format"], "cfid-bench/1");
  EXPECT_EQ(b["quick"], true);
  EXPECT_GT(b["fma_gflops"].get<double>(), 0);
  ASSERT_TRUE(b["cones"].is_array());
  ASSERT_EQ(b["cones"].size(), 4u);  // face-face, then 2, 4 and 8 contacts with m = 8
  EXPECT_EQ(b["cones"][0]["name"], "paper-face-face");
  EXPECT_EQ(b["cones"][0]["rows"], 132);
  EXPECT_EQ(b["cones"][0]["dimension"], 6);
  EXPECT_EQ(b["cones"][0]["generators"], 32);
  for (const json& c : b["cones"]) {
    SCOPED_TRACE(c.dump());
    for (const char* key : {"kernel_ns_per_sample", "plain_loop_ns_per_sample", "cddlib_lp_us_per_sample",
                            "glpk_lp_us_per_sample", "cddlib_lp_over_kernel", "glpk_lp_over_kernel",
                            "kernel_gflops", "kernel_share_of_fma_peak", "fma_limit_ns_per_sample"}) {
      ASSERT_TRUE(c[key].is_number()) << key;
      EXPECT_GT(c[key].get<double>(), 0) << key;
    }
    // The ratios are the quotients of the times in the same record.
    EXPECT_NEAR(c["cddlib_lp_over_kernel"].get<double>(),
                c["cddlib_lp_us_per_sample"].get<double>() * 1e3 / c["kernel_ns_per_sample"].get<double>(),
                1e-9 * c["cddlib_lp_over_kernel"].get<double>());
    EXPECT_EQ(c["pyramid_sides"], 8);
    // The four tests answered alike on every reading (all of them inside the cone).
    EXPECT_EQ(c["answers_agree"], true);
  }
}

TEST(BenchCliTest, TextOutputNamesEachCone) {
  const Outcome o = RunCfid({"bench", "--quick"});
  ASSERT_TRUE(o.exited && o.status == 0) << Describe({"bench", "--quick"}, o);
  for (const char* part : {"FMA throughput", "paper-face-face", "random-8-m8", "GLPK", "cddlib"}) {
    EXPECT_NE(o.out.find(part), std::string::npos) << part << "\n" << o.out;
  }
}

TEST(BenchCliTest, UnknownOptionIsRefused) {
  EXPECT_TRUE(FailsWith({"bench", "--fastest"}, {"--fastest"}));
}

// scripts/plot-bench.py draws the JSON with gnuplot (both installed by scripts/install-deps.sh).
TEST(BenchCliTest, PlotScriptDrawsTheJson) {
  const std::string input = WriteTestFile("bench.json", QuickBench().dump());
  const std::string svg = TestPath("bench.svg");
  const std::string command = std::string("python3 ") + CFID_SOURCE_DIR + "/scripts/plot-bench.py '" +
                              input + "' '" + svg + "'";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const std::string picture = ReadTestFile(svg);
  EXPECT_NE(picture.find("<svg"), std::string::npos);
  EXPECT_NE(picture.find("batched kernel"), std::string::npos);
}

}  // namespace
}  // namespace cfid
