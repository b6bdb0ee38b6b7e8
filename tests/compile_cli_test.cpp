// cfid compile --jobs N as a real process: the same library file, byte for byte, for every N
// (the default, every core, included), a bad N refused with exit status 2, and a failing
// formation reported as a one-process compile reports it.

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "compile_sets.hpp"
#include "run_cfid.hpp"
#include "test_files.hpp"

namespace cfid {
namespace {

using testing::FailsWith;
using testing::kPaperHypotheses;
using testing::ReadTestFile;
using testing::RunCfid;
using testing::RunOk;
using testing::TestPath;
using testing::WithoutProgress;

// The library file `cfid compile hypotheses` writes with `extra` arguments.
std::string CompiledBytes(const std::string& hypotheses, const std::vector<std::string>& extra) {
  const std::string output = TestPath("compiled.cfidlib");
  std::vector<std::string> args = {"compile", hypotheses, "-o", output};
  args.insert(args.end(), extra.begin(), extra.end());
  RunOk(args);
  return ReadTestFile(output);
}

TEST(CompileCliTest, EveryJobCountWritesTheSameBytes) {
  for (const std::string& hypotheses : {kPaperHypotheses, testing::SmallGeneratedSet()}) {
    SCOPED_TRACE(hypotheses);
    const std::string serial = CompiledBytes(hypotheses, {"--jobs", "1"});
    ASSERT_FALSE(serial.empty());
    EXPECT_EQ(CompiledBytes(hypotheses, {"--jobs", "2"}), serial);
    EXPECT_EQ(CompiledBytes(hypotheses, {"-j", "3"}), serial);
    EXPECT_EQ(CompiledBytes(hypotheses, {}), serial);  // every core
  }
}

TEST(CompileCliTest, BadJobCountsAreRefused) {
  for (const char* jobs : {"0", "-1", "x", "1.5", "", "2x", "65537", "99999999999999999999"}) {
    EXPECT_TRUE(FailsWith({"compile", kPaperHypotheses, "-o", TestPath("x.cfidlib"), "--jobs", jobs},
                          {"--jobs", std::string("'") + jobs + "'"}));
  }
  EXPECT_TRUE(FailsWith({"compile", kPaperHypotheses, "-o", TestPath("x.cfidlib"), "--jobs"}, {"--jobs"}));
}

TEST(CompileCliTest, AFailingFormationIsReportedAsInAOneJobCompile) {
  const std::string hypotheses = testing::FloatingFailureSet();
  const std::vector<std::string> args = {"compile", hypotheses, "-o", TestPath("x.cfidlib"), "--arithmetic",
                                         "floating"};
  std::vector<std::string> serial_args = args;
  serial_args.insert(serial_args.end(), {"--jobs", "1"});
  const testing::Outcome serial = RunCfid(serial_args);
  const std::string first = nlohmann::json::parse(ReadTestFile(hypotheses))["hypotheses"][0]["name"];
  ASSERT_TRUE(FailsWith(serial_args, {"hypothesis '" + first + "'", "floating-point"}));
  for (const char* jobs : {"2", "3"}) {
    std::vector<std::string> parallel_args = args;
    parallel_args.insert(parallel_args.end(), {"--jobs", jobs});
    const testing::Outcome parallel = RunCfid(parallel_args);
    EXPECT_TRUE(parallel.exited && parallel.status == 2) << jobs;
    EXPECT_EQ(WithoutProgress(parallel.err), WithoutProgress(serial.err)) << jobs;
  }
}

}  // namespace
}  // namespace cfid
