// cfid compile --jobs N as a real process: the same library file, byte for byte, for every N
// (the default, every core, included), a bad N refused with exit status 2, a failing
// formation reported as a one-process compile reports it, and a compile killed at any moment
// leaves the old library or the whole new one and no process behind.

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "support/compile_sets.hpp"
#include "support/run_cfid.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::FailsWith;
using testing::kPaperHypotheses;
using testing::ListDir;
using testing::ReadTestFile;
using testing::RunCfid;
using testing::RunOk;
using testing::TestPath;
using testing::WithoutProgress;
using testing::WriteTestFile;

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

// Starts `cfid args` without waiting for it, its output discarded; returns its pid.
pid_t StartCfid(const std::vector<std::string>& args) {
  std::vector<std::string> strings = {CFID_BINARY};
  strings.insert(strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : strings) argv.push_back(a.data());
  argv.push_back(nullptr);
  // Under AddressSanitizer, LeakSanitizer checks a process at its exit from a tracer process it
  // clones; a kill that lands during that check orphans the tracer, which then aborts: the
  // sanitizer's process, not cfid's. The leak check stays off in the compiles killed here (the
  // tests whose compiles finish check them for leaks).
  std::vector<std::string> environment;
  bool asan_options = false;
  for (char** e = environ; *e != nullptr; ++e) {
    environment.emplace_back(*e);
    if (environment.back().rfind("ASAN_OPTIONS=", 0) == 0) {
      environment.back() += ":detect_leaks=0";
      asan_options = true;
    }
  }
  if (!asan_options) environment.emplace_back("ASAN_OPTIONS=detect_leaks=0");
  std::vector<char*> envp;
  for (std::string& e : environment) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_RDWR);
    if (null < 0 || dup2(null, STDIN_FILENO) < 0 || dup2(null, STDOUT_FILENO) < 0 || dup2(null, STDERR_FILENO) < 0) {
      _exit(127);
    }
    execve(argv[0], argv.data(), envp.data());
    _exit(127);
  }
  return pid;
}

// The fields of /proc/PID/status, "Name:\tvalue" as {"Name", "value"} (empty once PID is gone).
std::vector<std::pair<std::string, std::string>> ProcessStatus(const std::string& pid) {
  std::vector<std::pair<std::string, std::string>> fields;
  std::ifstream status("/proc/" + pid + "/status");
  std::string line;
  while (std::getline(status, line)) {
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::size_t value = line.find_first_not_of(" \t", colon + 1);
    fields.emplace_back(line.substr(0, colon), value == std::string::npos ? "" : line.substr(value));
  }
  return fields;
}

std::string Field(const std::vector<std::pair<std::string, std::string>>& fields, const std::string& name) {
  for (const auto& [key, value] : fields) {
    if (key == name) return value;
  }
  return "";
}

// This process's children (orphaned descendants are among them: see below), pid and status.
std::vector<std::pair<pid_t, std::vector<std::pair<std::string, std::string>>>> Children() {
  std::vector<std::pair<pid_t, std::vector<std::pair<std::string, std::string>>>> children;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    auto fields = ProcessStatus(name);
    if (Field(fields, "PPid") == std::to_string(getpid())) children.emplace_back(std::stoi(name), std::move(fields));
  }
  return children;
}

// Checks the orphans of a compile just killed (and reaped), then reaps them: empty if each was
// already dead or had SIGKILL pending, or else ends by SIGKILL (one already taken from the
// pending set, still exiting) or with status 0 (a worker forked just before the kill, before its
// PR_SET_PDEATHSIG, ends by itself doing no work); and all end within 5 s. Else what was wrong: a
// worker left computing finishes its formation, fails to send it and exits 1.
// The kernel sends PR_SET_PDEATHSIG's signal while the parent exits, before waitpid can see it.
std::string OrphansProblem() {
  std::string problem;
  std::vector<pid_t> suspects;
  for (const auto& [pid, fields] : Children()) {
    const std::string state = Field(fields, "State");
    // SigPnd: the thread's pending signals in hex, SIGKILL (9) is bit 8.
    const bool dying = state.rfind('Z', 0) == 0 || state.rfind('X', 0) == 0 ||
                       (std::stoull("0" + Field(fields, "SigPnd"), nullptr, 16) & (1ull << (SIGKILL - 1))) != 0;
    if (!dying) suspects.push_back(pid);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (true) {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid < 0 && errno == ECHILD) return problem;
    if (pid > 0) {
      if (std::find(suspects.begin(), suspects.end(), pid) != suspects.end() &&
          !(WIFEXITED(status) && WEXITSTATUS(status) == 0) && !(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)) {
        problem += "process " + std::to_string(pid) + " outlived its parent and ended with status " +
                   std::to_string(status) + "; ";
      }
      continue;
    }
    if (std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (const auto& child : Children()) kill(child.first, SIGKILL);
  while (waitpid(-1, nullptr, 0) > 0) {
  }
  return problem + "a process was still running 5 s after its parent was killed";
}

// SIGKILL at 20 moments spread over a compile writing over an older library, with one job and with
// two: every time the file is the old one or the whole new one, byte for byte, cfid inspect reads
// it, and no worker is left running (this process is the subreaper of the orphans, so it sees
// them). A later compile to the same path works, and removes the temporaries killed writes left.
TEST(CompileCliTest, AKilledCompileLeavesTheOldOrTheNewLibraryAndNoProcess) {
  ASSERT_EQ(prctl(PR_SET_CHILD_SUBREAPER, 1), 0) << std::strerror(errno);
  const std::string hypotheses = testing::SmallGeneratedSet();
  const std::string old_bytes = CompiledBytes(kPaperHypotheses, {"--jobs", "1"});
  const auto start = std::chrono::steady_clock::now();
  const std::string new_bytes = CompiledBytes(hypotheses, {"--jobs", "1"});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_NE(old_bytes, new_bytes);
  std::filesystem::create_directory(TestPath("target"));
  const std::string path = TestPath("target/lib.cfidlib");
  std::mt19937 random(14);
  // Up to 1.2 times a whole compile, so some kills land after the rename.
  std::uniform_real_distribution<double> moment(0, 1.2 * seconds);
  for (const char* jobs : {"1", "2"}) {
    int old_seen = 0;
    for (int kill_number = 0; kill_number < 20; ++kill_number) {
      WriteTestFile("target/lib.cfidlib", old_bytes);
      const double delay = moment(random);
      const pid_t pid = StartCfid({"compile", hypotheses, "-o", path, "--jobs", jobs});
      ASSERT_GT(pid, 0);
      std::this_thread::sleep_for(std::chrono::duration<double>(delay));
      kill(pid, SIGKILL);
      int status = 0;
      ASSERT_EQ(waitpid(pid, &status, 0), pid);
      SCOPED_TRACE(std::string("--jobs ") + jobs + ", killed after " + std::to_string(delay) + " s");
      EXPECT_EQ(OrphansProblem(), "");
      const std::string bytes = ReadTestFile(path);
      EXPECT_TRUE(bytes == old_bytes || bytes == new_bytes) << bytes.size() << " bytes";
      old_seen += bytes == old_bytes;
      RunOk({"inspect", path});
    }
    // Recorded, not asserted: where the kills land depends on the machine's load.
    ::testing::Test::RecordProperty(std::string("kills_leaving_the_old_library_jobs_") + jobs, old_seen);
  }
  // What a write killed between its temporary and its rename leaves, by a process now gone.
  const pid_t gone = fork();
  if (gone == 0) _exit(0);
  ASSERT_EQ(waitpid(gone, nullptr, 0), gone);
  const std::string stale = "lib.cfidlib.tmp-" + std::to_string(gone) + "-AbC123";
  WriteTestFile("target/" + stale, new_bytes.substr(0, new_bytes.size() / 2));
  RunOk({"inspect", path});
  RunOk({"identify", path, "--sensor", std::string(CFID_SOURCE_DIR) + "/examples/paper/sensor-face-face.json",
         "--wrench", "-2.3763,-0.9345,-38.9998,2.3798,11.4358,8.1665", "--samples", "16"});
  RunOk({"compile", hypotheses, "-o", path, "--jobs", "2"});
  EXPECT_EQ(ReadTestFile(path), new_bytes);
  EXPECT_EQ(ListDir(TestPath("target")), std::vector<std::string>{"lib.cfidlib"});
}

}  // namespace
}  // namespace cfid
