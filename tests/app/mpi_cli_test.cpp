// cfid compile started by mpirun as real processes: two ranks write the library a one-process
// compile writes, byte for byte, and a failing formation ends every rank with a nonzero status
// and one `cfid: error:` line, the one a one-process compile prints, as does an output rank 0
// cannot write, before any conversion.

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "support/compile_sets.hpp"
#include "support/run_cfid.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::kPaperHypotheses;
using testing::Outcome;
using testing::ReadTestFile;
using testing::RunCfid;
using testing::RunOk;
using testing::RunProgram;
using testing::TestPath;
using testing::WithoutProgress;

// `mpirun -n ranks cfid args`; as root (CI containers) too, with more ranks than cores, and
// without the shared-memory transport's cross-memory attach, which containers that forbid
// ptrace refuse.
Outcome RunMpi(int ranks, const std::vector<std::string>& args) {
  std::vector<std::string> mpi_args = {"--allow-run-as-root", "--oversubscribe",
                                       "--mca", "btl_vader_single_copy_mechanism", "none",
                                       "-n", std::to_string(ranks), CFID_BINARY};
  mpi_args.insert(mpi_args.end(), args.begin(), args.end());
  return RunProgram(CFID_MPIEXEC, mpi_args);
}

// The lines of `text` that start with "cfid: error:".
std::vector<std::string> ErrorLines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string line = text.substr(start, end - start + 1);
    if (line.rfind("cfid: error:", 0) == 0) lines.push_back(line);
    start = end + 1;
  }
  return lines;
}

TEST(MpiCliTest, RanksWriteTheOneProcessLibrary) {
  // Three ranks (two of them asking rank 0 for formations while its second thread compiles) on
  // the generated set only, which keeps the test within seconds on two cores.
  const std::vector<std::pair<std::string, int>> runs = {
      {kPaperHypotheses, 2}, {testing::SmallGeneratedSet(), 2}, {testing::SmallGeneratedSet(), 3}};
  for (const auto& [hypotheses, ranks] : runs) {
    SCOPED_TRACE(hypotheses + " on " + std::to_string(ranks) + " ranks");
    const std::string one = TestPath("one.cfidlib");
    RunOk({"compile", hypotheses, "-o", one, "--jobs", "1"});
    const std::string shared = TestPath("mpi.cfidlib");
    const Outcome o = RunMpi(ranks, {"compile", hypotheses, "-o", shared});
    ASSERT_TRUE(o.exited && o.status == 0) << o.err;
    EXPECT_EQ(ErrorLines(o.err), std::vector<std::string>{}) << o.err;
    EXPECT_EQ(ReadTestFile(shared), ReadTestFile(one));
  }
}

TEST(MpiCliTest, AFailingFormationEndsEveryRankWithOneErrorLine) {
  const std::string hypotheses = testing::FloatingFailureSet();
  const std::vector<std::string> args = {"compile", hypotheses, "-o", TestPath("x.cfidlib"), "--arithmetic",
                                         "floating"};
  std::vector<std::string> serial_args = args;
  serial_args.insert(serial_args.end(), {"--jobs", "1"});
  const Outcome serial = RunCfid(serial_args);
  ASSERT_EQ(serial.status, 2);
  // With three ranks each of the three formations goes to another rank at once, and the
  // corners' failure (the first to arrive) must not hide the ring's.
  for (const int ranks : {2, 3}) {
    SCOPED_TRACE(std::to_string(ranks) + " ranks");
    const Outcome o = RunMpi(ranks, args);
    EXPECT_TRUE(o.exited && o.status != 0) << o.err;
    // mpirun adds its own account of the nonzero exit; cfid's is one line, the serial one.
    EXPECT_EQ(ErrorLines(o.err), std::vector<std::string>{WithoutProgress(serial.err)});
  }
}

// Rank 0 writes the library, and checks that it can before any conversion: a formation over
// --max-contacts would fail the compile, and the one error line is the output's.
TEST(MpiCliTest, AnOutputRankZeroCannotWriteIsRefusedFirst) {
  const std::string output = TestPath("no-such-dir") + "/library.cfidlib";
  const Outcome o = RunMpi(2, {"compile", kPaperHypotheses, "-o", output, "--max-contacts", "1"});
  EXPECT_TRUE(o.exited && o.status == 2) << o.err;
  const std::vector<std::string> errors = ErrorLines(o.err);
  ASSERT_EQ(errors.size(), 1u) << o.err;
  EXPECT_NE(errors[0].find(output + ": cannot create a file beside it"), std::string::npos) << errors[0];
}

TEST(MpiCliTest, JobsAreRefusedUnderMpi) {
  const Outcome o = RunMpi(2, {"compile", kPaperHypotheses, "-o", TestPath("x.cfidlib"), "--jobs", "2"});
  EXPECT_TRUE(o.exited && o.status == 2) << o.err;
  const std::vector<std::string> errors = ErrorLines(o.err);
  ASSERT_EQ(errors.size(), 1u) << o.err;
  EXPECT_NE(errors[0].find("one rank per core"), std::string::npos);
}

}  // namespace
}  // namespace cfid
