// Inputs that would exhaust memory or time, as a real process: each is refused up front (or
// stopped) with exit status 2 and one line naming the limit and the option that raises it, or
// runs in bounded memory. The limits are listed in docs/file-formats.md ("Limits").

#include <algorithm>
#include <cmath>
#include <csignal>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_cfid.hpp"
#include "support/test_files.hpp"


// GCC says __SANITIZE_ADDRESS__, clang __has_feature(address_sanitizer).
#if defined(__SANITIZE_ADDRESS__)
#define CFID_UNDER_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CFID_UNDER_ADDRESS_SANITIZER 1
#endif
#endif
#ifndef CFID_UNDER_ADDRESS_SANITIZER
#define CFID_UNDER_ADDRESS_SANITIZER 0
#endif

namespace cfid {
namespace {

using testing::FailsWith;
using testing::Outcome;
using testing::RunCfid;
using testing::RunOk;
using testing::TestPath;
using testing::WriteTestFile;

const std::string kExamples = std::string(CFID_SOURCE_DIR) + "/examples/";
const std::string kSensor = kExamples + "paper/sensor-face-face.json";
const std::string kReading = "-2.3763,-0.9345,-38.9998,2.3798,11.4358,8.1665\n";

// A hypotheses file of one formation of `contacts` contacts (points on a circle, all on the floor
// z = -1) with `sides` pyramid sides each.
std::string OneFormation(int contacts, int sides) {
  nlohmann::json list = nlohmann::json::array();
  for (int i = 0; i < contacts; ++i) {
    const double angle = 2 * M_PI * i / contacts;
    list.push_back({{"type", "B"},
                    {"point", {std::cos(angle), std::sin(angle), -1.0}},
                    {"normal", {0, 0, 1}},
                    {"mu", 0.3},
                    {"pyramid_sides", sides}});
  }
  const nlohmann::json document = {{"format", "cfid-hypotheses/1"},
                                   {"hypotheses", {{{"name", "many"}, {"contacts", list}}}}};
  return WriteTestFile("formation.json", document.dump());
}

std::string CompiledPaper() {
  const std::string library = TestPath("paper.cfidlib");
  RunOk({"compile", kExamples + "paper/hypotheses.json", "-o", library});
  return library;
}

// Runs `cfid args` with what `write` writes on its standard input, through a FIFO that a thread of
// this process feeds, so no file ever holds it all. The writer stops when cfid stops reading.
Outcome RunWithInput(const std::vector<std::string>& args, const std::function<bool(int)>& write) {
  const std::string fifo = TestPath("input.fifo");
  unlink(fifo.c_str());
  EXPECT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] {
    // Blocked here only: a cfid that stops reading makes write fail with EPIPE, not end the test.
    sigset_t pipe_signal;
    sigemptyset(&pipe_signal);
    sigaddset(&pipe_signal, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_signal, nullptr);
    const int fd = open(fifo.c_str(), O_WRONLY);
    if (fd < 0) return;
    while (write(fd)) {
    }
    close(fd);
  });
  Outcome outcome = RunCfid(args, fifo);
  writer.join();
  return outcome;
}

// A writer of the readings CSV header and then `lines` copies of kReading, a block at a time.
std::function<bool(int)> Readings(long long lines) {
  auto left = std::make_shared<long long>(lines);
  auto header_sent = std::make_shared<bool>(false);
  return [left, header_sent](int fd) {
    std::string block;
    if (!*header_sent) {
      block = "fx,fy,fz,mx,my,mz\n";
      *header_sent = true;
    }
    for (int i = 0; i < 4096 && *left > 0; ++i, --*left) block += kReading;
    if (block.empty()) return false;
    for (std::size_t done = 0; done < block.size();) {
      const ssize_t n = ::write(fd, block.data() + done, block.size() - done);
      if (n <= 0) return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  };
}

std::string Joined(const std::vector<std::string>& args) {
  std::string command = "cfid";
  for (const std::string& a : args) command += " " + a;
  return command;
}

TEST(LimitsCliTest, AFormationOfTooManyContactsIsRefusedBeforeAnyConversion) {
  const std::string output = TestPath("x.cfidlib");
  EXPECT_TRUE(FailsWith({"compile", OneFormation(100000, 3), "-o", output},
                        {"'many'", "100000 contacts", "limit of 32", "--max-contacts"}));
  EXPECT_TRUE(FailsWith({"compile", OneFormation(3, 4), "-o", output, "--max-contacts", "2"},
                        {"3 contacts", "limit of 2", "--max-contacts"}));
  RunOk({"compile", OneFormation(3, 4), "-o", output, "--max-contacts", "3"});
  EXPECT_TRUE(FailsWith({"compile", OneFormation(3, 4), "-o", output, "--max-contacts", "0"}, {"--max-contacts"}));
}

TEST(LimitsCliTest, AFormationOfTooManyGeneratorsIsRefusedBeforeAnyConversion) {
  const std::string output = TestPath("x.cfidlib");
  EXPECT_TRUE(FailsWith({"compile", OneFormation(2, 200), "-o", output},
                        {"'many'", "400 cone generators", "limit of 256", "--max-generators"}));
  EXPECT_TRUE(FailsWith({"compile", OneFormation(1, 16), "-o", output, "--max-generators", "15"},
                        {"16 cone generators", "limit of 15", "--max-generators"}));
  RunOk({"compile", OneFormation(1, 16), "-o", output, "--max-generators", "16"});
  EXPECT_TRUE(FailsWith({"compile", OneFormation(1, 16), "-o", output, "--max-generators", "-1"},
                        {"--max-generators"}));
}

TEST(LimitsCliTest, APyramidOfTooManySidesIsRefused) {
  EXPECT_TRUE(FailsWith({"compile", OneFormation(1, 10000), "-o", TestPath("x.cfidlib")},
                        {"pyramid_sides", "[3, 256]", "10000"}));
}

TEST(LimitsCliTest, ASceneGivingTooManyHypothesesIsStopped) {
  const std::string scene = kExamples + "scenes/peg-in-hole.json";
  EXPECT_TRUE(FailsWith({"hypothesize", scene, "-o", TestPath("h.json"), "--max-hypotheses", "10"},
                        {"more than 10 hypotheses", "--max-hypotheses"}));
  RunOk({"hypothesize", scene, "-o", TestPath("h.json"), "--max-hypotheses", "61"});  // all it has
}

TEST(LimitsCliTest, AnOrientationGridBeyondTheLimitIsRefusedUpFront) {
  nlohmann::json scene = nlohmann::json::parse(testing::ReadTestFile(kExamples + "scenes/peg-in-hole.json"));
  scene["uncertainty"]["rotation"] = {0.05, 0.05, 0.05};
  const std::string path = WriteTestFile("scene.json", scene.dump());
  EXPECT_TRUE(FailsWith({"hypothesize", path, "-o", TestPath("h.json"), "--resolution", "101"},
                        {"1030301 orientations", "at most 100000", "rotation resolution"}));
}

TEST(LimitsCliTest, AReadingsLineLongerThanTheLimitIsRefusedBeforeItIsAllRead) {
  const std::string library = CompiledPaper();
  const std::string input = WriteTestFile("long.csv", "fx,fy,fz,mx,my,mz\n" + kReading + std::string(2 << 20, '1'));
  const std::vector<std::vector<std::string>> modes = {{}, {"--track"}};
  for (const std::vector<std::string>& extra : modes) {
    std::vector<std::string> args = {"identify", library, "--sensor", kSensor, "--input", "-"};
    args.insert(args.end(), extra.begin(), extra.end());
    const Outcome o = RunCfid(args, input);
    EXPECT_TRUE(o.exited && o.status == 2) << testing::Describe(args, o);
    EXPECT_NE(o.err.find("line 3: longer than 1048576 bytes, the limit of a line"), std::string::npos) << o.err;
  }
  EXPECT_TRUE(FailsWith({"identify", library, "--sensor", kSensor, "--input", input}, {input, "line 3", "limit"}));
}

// --input /dev/stdin reads standard input whole, as a file, which checks every reading first.
TEST(LimitsCliTest, AReadingsFileReadWholeIsRefusedBeyondAMillionReadings) {
  const std::string library = CompiledPaper();
  const Outcome o = RunWithInput({"identify", library, "--sensor", kSensor, "--input", "/dev/stdin"},
                                 Readings(1'000'001));
  EXPECT_TRUE(o.exited && o.status == 2) << o.err;
  EXPECT_EQ(o.out, "");  // refused before any answer
  EXPECT_NE(o.err.find("line 1000002: more than 1000000 readings, the limit of a file read whole"),
            std::string::npos)
      << o.err;
  EXPECT_NE(o.err.find("--input -"), std::string::npos) << o.err;
}

// Standard input is answered reading by reading: 100,000 readings take no more memory than 1,000
// (2 MiB of slack, less than the 4.8 MB the bare readings alone would take), filtered or tracked.
TEST(LimitsCliTest, ReadingsOnStandardInputRunInBoundedMemory) {
#if CFID_UNDER_ADDRESS_SANITIZER
  GTEST_SKIP() << "AddressSanitizer's quarantine keeps freed memory (up to 256 MB), so the peak RSS "
                  "of a sanitized cfid does not measure what cfid holds";
#endif
  const std::string library = CompiledPaper();
  const std::vector<std::vector<std::string>> modes = {{}, {"--track"}, {"--track", "--lag", "50"}};
  for (const std::vector<std::string>& extra : modes) {
    std::vector<std::string> args = {"identify", library, "--sensor", kSensor, "--input", "-",
                                     "--samples", "1", "--top", "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    SCOPED_TRACE(Joined(args));
    const Outcome few = RunWithInput(args, Readings(1'000));
    ASSERT_TRUE(few.exited && few.status == 0) << few.err;
    const Outcome many = RunWithInput(args, Readings(100'000));
    ASSERT_TRUE(many.exited && many.status == 0) << many.err;
    EXPECT_EQ(std::count(many.out.begin(), many.out.end(), '\n'), 100'000);
    EXPECT_GT(few.peak_kib, 0);
    EXPECT_LE(many.peak_kib, few.peak_kib + 2048);
  }
}

}  // namespace
}  // namespace cfid
