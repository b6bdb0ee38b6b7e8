#pragma once
// Runs the real cfid binary (CFID_BINARY) as a separate process, for the command-line tests.

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/test_files.hpp"

namespace cfid::testing {

struct Outcome {
  bool exited = false;  // false: killed by a signal (a crash)
  int status = -1;      // the exit status, or the signal number
  std::string out;
  std::string err;
  long peak_kib = 0;    // the process's peak resident size (getrusage's ru_maxrss), KiB
};

// Runs `program` with `args`, stdin from the file `stdin_path` (default /dev/null), stdout and
// stderr to files in the test's folder, and waits for it.
inline Outcome RunProgram(const std::string& program, const std::vector<std::string>& args,
                          const std::string& stdin_path = "/dev/null") {
  const std::string out_path = TestPath("stdout.txt");
  const std::string err_path = TestPath("stderr.txt");
  std::vector<std::string> argv_strings = {program};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);

  const pid_t pid = fork();
  if (pid == 0) {
    const int in = open(stdin_path.c_str(), O_RDONLY);
    const int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0 || err < 0 || dup2(in, STDIN_FILENO) < 0 ||
        dup2(out, STDOUT_FILENO) < 0 || dup2(err, STDERR_FILENO) < 0) {
      _exit(127);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  Outcome outcome;
  int wstatus = 0;
  rusage usage{};
  if (pid < 0 || wait4(pid, &wstatus, 0, &usage) != pid) {
    ADD_FAILURE() << "cannot run " << program;
    return outcome;
  }
  outcome.peak_kib = usage.ru_maxrss;
  outcome.exited = WIFEXITED(wstatus);
  outcome.status = outcome.exited ? WEXITSTATUS(wstatus) : WTERMSIG(wstatus);
  outcome.out = ReadTestFile(out_path);
  outcome.err = ReadTestFile(err_path);
  return outcome;
}

// Runs the cfid binary with `args`, as RunProgram.
inline Outcome RunCfid(const std::vector<std::string>& args,
                       const std::string& stdin_path = "/dev/null") {
  return RunProgram(CFID_BINARY, args, stdin_path);
}

inline std::string Describe(const std::vector<std::string>& args, const Outcome& o) {
  std::string command = "cfid";
  for (const std::string& a : args) command += " " + a;
  return command + (o.exited ? " exited with " : " was killed by signal ") +
         std::to_string(o.status) + "; stderr: " + o.err;
}

// Whether `cfid args` failed cleanly: exit status 2 (no signal), nothing on stdout, and stderr
// exactly one line starting with "cfid: error:" that holds every string of `parts`.
/// `err` without the progress lines `cfid compile` writes once it has run for a second (a slow
/// build, such as a Debug one with sanitizers, reaches that on the bundled examples).
inline std::string WithoutProgress(const std::string& err) {
  std::string kept;
  std::size_t start = 0;
  while (start < err.size()) {
    const std::size_t end = std::min(err.find('\n', start), err.size() - 1) + 1;
    const std::string line = err.substr(start, end - start);
    if (line.rfind("cfid: compiled ", 0) != 0) kept += line;
    start = end;
  }
  return kept;
}

// Runs `cfid args`, expecting success with nothing on stderr but compile progress; returns stdout.
inline std::string RunOk(const std::vector<std::string>& args) {
  const Outcome o = RunCfid(args);
  EXPECT_TRUE(o.exited && o.status == 0) << Describe(args, o);
  EXPECT_EQ(WithoutProgress(o.err), "") << Describe(args, o);
  return o.out;
}

inline ::testing::AssertionResult FailsWith(const std::vector<std::string>& args,
                                     const std::vector<std::string>& parts) {
  const Outcome o = RunCfid(args);
  if (!o.exited || o.status != 2) return ::testing::AssertionFailure() << Describe(args, o);
  const std::string err = WithoutProgress(o.err);
  if (err.rfind("cfid: error:", 0) != 0 || err.back() != '\n' ||
      err.find('\n') != err.size() - 1) {
    return ::testing::AssertionFailure() << "stderr is not one \"cfid: error:\" line: " << o.err;
  }
  if (!o.out.empty()) return ::testing::AssertionFailure() << "stdout not empty: " << o.out;
  for (const std::string& part : parts) {
    if (o.err.find(part) == std::string::npos) {
      return ::testing::AssertionFailure() << "stderr lacks \"" << part << "\": " << o.err;
    }
  }
  return ::testing::AssertionSuccess() << o.err;
}

}  // namespace cfid::testing
