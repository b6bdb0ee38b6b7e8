// `cfid identify --track` as a real process: one record per reading, in order, with the filtered
// answer and the single-reading one beside it; the same output from a file and from standard
// input, which is answered line by line as it arrives (after L more lines with --lag L); bad
// tracking options give exit status 2 and one line.

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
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
using testing::FailsWith;
using testing::Outcome;
using testing::ReadTestFile;
using testing::RunCfid;
using testing::RunOk;
using testing::TestPath;
using testing::WriteTestFile;

const std::string kHypotheses = std::string(CFID_SOURCE_DIR) + "/examples/paper/hypotheses.json";
const std::string kSensor = std::string(CFID_SOURCE_DIR) + "/examples/evaluation/plate/sensor-uniform.json";

std::vector<json> ParseLines(const std::string& out) {
  std::vector<json> records;
  std::size_t start = 0;
  while (start < out.size()) {
    const std::size_t end = out.find('\n', start);
    records.push_back(json::parse(out.substr(start, end - start)));
    start = end + 1;
  }
  return records;
}

const std::string& Library() {
  static const std::string path = [] {
    const std::string p = TestPath("plate.cfidlib");
    RunOk({"compile", kHypotheses, "-o", p});
    return p;
  }();
  return path;
}

// 60 light-load readings of face-face, then 60 of edge-face-x+, as one CSV.
const std::string& Sequence() {
  static const std::string path = [] {
    std::string csv = "fx,fy,fz,mx,my,mz\n";
    int seed = 0;
    for (const char* formation : {"face-face", "edge-face-x+"}) {
      const std::string dir = TestPath(std::string("part-") + formation);
      RunOk({"simulate", kHypotheses, "--sensor", kSensor, "-o", dir, "--trials", "60", "--seed",
             std::to_string(seed++), "--formation", formation, "--min-normal-force", "0.5",
             "--max-normal-force", "5"});
      const std::string part = ReadTestFile(dir + "/readings.csv");
      csv += part.substr(part.find('\n') + 1);
    }
    return WriteTestFile("sequence.csv", csv);
  }();
  return path;
}

std::vector<std::string> Track(std::vector<std::string> extra, const std::string& input) {
  std::vector<std::string> args = {"identify", Library(), "--sensor", kSensor, "--input", input, "--track"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST(TrackCliTest, OneFilteredRecordPerReadingWithTheSingleAnswerBeside) {
  const std::vector<json> tracked = ParseLines(RunOk(Track({}, Sequence())));
  const std::vector<json> single =
      ParseLines(RunOk({"identify", Library(), "--sensor", kSensor, "--input", Sequence()}));
  ASSERT_EQ(tracked.size(), 120u);
  ASSERT_EQ(single.size(), 120u);
  std::size_t single_right = 0, tracked_right = 0;
  for (std::size_t t = 0; t < tracked.size(); ++t) {
    SCOPED_TRACE(t);
    const json& r = tracked[t];
    EXPECT_EQ(r["index"], t);
    for (const char* field : {"case", "best", "also_consistent", "best_feature_set", "feature_sets", "hypotheses",
                              "single_case", "single_best", "single_confidence"}) {
      EXPECT_TRUE(r.contains(field)) << field;
    }
    EXPECT_EQ(r["single_best"], single[t]["best"]);
    EXPECT_EQ(r["single_case"], single[t]["case"]);
    EXPECT_EQ(r["best"], r["hypotheses"][0]["name"]);
    double sum = 0, previous = 2;
    for (const json& h : r["hypotheses"]) {
      const double c = h["confidence"].get<double>();
      EXPECT_LE(c, previous);
      previous = c;
      sum += c;
      EXPECT_TRUE(h["single_confidence"].is_number());
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    const std::string truth = t < 60 ? "face-face" : "edge-face-x+";
    if (t % 60 >= 20) {
      tracked_right += r["best"] == truth;
      single_right += single[t]["best"] == truth;
    }
  }
  EXPECT_GT(tracked_right, single_right);
  EXPECT_GE(tracked_right, 76u);  // of 80 settled readings
}

TEST(TrackCliTest, StandardInputGivesTheFilesAnswersWithAndWithoutLag) {
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{}, std::vector<std::string>{"--lag", "7", "--switch-rate", "0.01"},
        std::vector<std::string>{"--window", "10", "--lag", "3"}}) {
    const std::vector<std::string> args = Track(extra, "-");
    const Outcome piped = RunCfid(args, Sequence());
    ASSERT_TRUE(piped.exited && piped.status == 0) << Describe(args, piped);
    const std::string from_file = RunOk(Track(extra, Sequence()));
    EXPECT_EQ(piped.out, from_file);
    const std::vector<json> records = ParseLines(from_file);
    ASSERT_EQ(records.size(), 120u);
    for (std::size_t t = 0; t < records.size(); ++t) EXPECT_EQ(records[t]["index"], t);
  }
}

// --window W: the emissions come from the mean of the last W readings (identified with the
// Gaussian noise of the uniform sensor's covariance), so the tracked confidences change; the
// single-reading answers beside them do not. `evaluate --track --window` reports the window.
TEST(TrackCliTest, AWindowChangesTheEmissionsAndNotTheSingleAnswers) {
  const std::vector<json> plain = ParseLines(RunOk(Track({}, Sequence())));
  const std::vector<json> windowed = ParseLines(RunOk(Track({"--window", "10"}, Sequence())));
  ASSERT_EQ(windowed.size(), plain.size());
  std::size_t differ = 0;
  for (std::size_t t = 0; t < plain.size(); ++t) {
    for (const char* field : {"single_case", "single_best", "single_confidence"}) {
      EXPECT_EQ(windowed[t][field], plain[t][field]) << t << " " << field;
    }
    differ += windowed[t]["hypotheses"][0]["confidence"] != plain[t]["hypotheses"][0]["confidence"];
  }
  EXPECT_GT(differ, 60u);
  const std::string truth = WriteTestFile("sequence-truth.csv", [] {
    std::string csv = "index,name\n";
    for (int t = 0; t < 120; ++t) csv += std::to_string(t) + "," + (t < 60 ? "face-face" : "edge-face-x+") + "\n";
    return csv;
  }());
  const json report = json::parse(RunOk({"evaluate", Library(), "--sensor", kSensor, "--input", Sequence(),
                                         "--truth", truth, "--track", "--window", "10", "--json"}));
  EXPECT_EQ(report["track"]["window"], 10);
}

// The smoother answers reading t from readings up to t + L: not the filter's answers, and with a
// larger lag the change is named no later.
TEST(TrackCliTest, LagSmoothsTheAnswer) {
  const std::vector<json> filtered = ParseLines(RunOk(Track({}, Sequence())));
  const std::vector<json> smoothed = ParseLines(RunOk(Track({"--lag", "10"}, Sequence())));
  ASSERT_EQ(smoothed.size(), filtered.size());
  auto first_edge = [](const std::vector<json>& records) {
    std::size_t t = 60;
    while (t < records.size() && records[t]["best"] != "edge-face-x+") ++t;
    return t;
  };
  EXPECT_LE(first_edge(smoothed), first_edge(filtered));
  bool differs = false;
  for (std::size_t t = 0; t < filtered.size(); ++t) differs |= filtered[t]["hypotheses"] != smoothed[t]["hypotheses"];
  EXPECT_TRUE(differs);
}

// A process reading standard input from a pipe, for answers that must come as lines arrive.
class Interactive {
 public:
  explicit Interactive(const std::vector<std::string>& args) {
    int in[2], out[2];
    EXPECT_EQ(pipe(in), 0);
    EXPECT_EQ(pipe(out), 0);
    std::vector<std::string> strings = {CFID_BINARY};
    strings.insert(strings.end(), args.begin(), args.end());
    pid_ = fork();
    if (pid_ == 0) {
      dup2(in[0], STDIN_FILENO);
      dup2(out[1], STDOUT_FILENO);
      close(in[1]);
      close(out[0]);
      std::vector<char*> argv;
      for (std::string& s : strings) argv.push_back(s.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(in[0]);
    close(out[1]);
    to_ = in[1];
    from_ = out[0];
  }
  ~Interactive() {
    if (to_ >= 0) close(to_);
    close(from_);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  void Send(const std::string& line) { ASSERT_EQ(write(to_, line.data(), line.size()), static_cast<ssize_t>(line.size())); }
  void Close() {
    close(to_);
    to_ = -1;
  }
  // The lines that arrive within `seconds`, waiting for at least `count`.
  std::size_t Lines(std::size_t count, int seconds) {
    while (CountLines() < count) {
      pollfd p{from_, POLLIN, 0};
      if (poll(&p, 1, seconds * 1000) <= 0) break;
      char buffer[65536];
      const ssize_t n = read(from_, buffer, sizeof buffer);
      if (n <= 0) break;
      received_.append(buffer, static_cast<std::size_t>(n));
    }
    return CountLines();
  }

 private:
  std::size_t CountLines() const { return static_cast<std::size_t>(std::count(received_.begin(), received_.end(), '\n')); }
  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  std::string received_;
};

TEST(TrackCliTest, StandardInputIsAnsweredAsItArrives) {
  const std::string csv = ReadTestFile(Sequence());
  std::vector<std::string> lines;
  for (std::size_t start = 0; start < csv.size();) {
    const std::size_t end = csv.find('\n', start);
    lines.push_back(csv.substr(start, end - start + 1));
    start = end + 1;
  }
  {
    Interactive filter(Track({}, "-"));
    filter.Send(lines[0]);  // the header
    for (std::size_t k = 1; k <= 3; ++k) {
      filter.Send(lines[k]);
      EXPECT_EQ(filter.Lines(k, 60), k);  // each answer before the next line is sent
    }
  }
  Interactive smoother(Track({"--lag", "2"}, "-"));
  smoother.Send(lines[0]);
  smoother.Send(lines[1]);
  smoother.Send(lines[2]);
  EXPECT_EQ(smoother.Lines(1, 2), 0u);  // reading 0 waits for reading 2
  smoother.Send(lines[3]);
  EXPECT_EQ(smoother.Lines(1, 60), 1u);
  smoother.Close();  // the end: the last two readings are answered with what there is
  EXPECT_EQ(smoother.Lines(3, 60), 3u);
}

// Uniform noise given in C takes a window too, its mean's Gaussian errors drawn in C: with the
// sensor frame at C, the same bounds given as `bounds_C` and as `bounds` are the same sensor, and
// the records are the same bytes.
TEST(TrackCliTest, AWindowTakesBoundsGivenInC) {
  const std::string input = Sequence();
  const std::string in_c = WriteTestFile(
      "sensor-bounds-c.json",
      R"({"format": "cfid-sensor/1", "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "translation": [0, 0, 0],
          "bounds_C": [0.0445, 0.0445, 0.0445, 1.356, 1.356, 1.356]})");
  const std::string by_c =
      RunOk({"identify", Library(), "--sensor", in_c, "--input", input, "--track", "--window", "3", "--lag", "2"});
  EXPECT_EQ(std::count(by_c.begin(), by_c.end(), '\n'), 120);
  EXPECT_EQ(by_c, RunOk({"identify", Library(), "--sensor", kSensor, "--input", input, "--track", "--window", "3",
                         "--lag", "2"}));
}

TEST(TrackCliTest, RefusesBadTrackingOptions) {
  const std::string input = Sequence();
  for (const auto& [option, value, message] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"--switch-rate", "0", "switch rate must be in (0, 1)"},
           {"--switch-rate", "1", "switch rate"},
           {"--switch-rate", "-0.1", "switch rate"},
           {"--switch-rate", "nan", "switch rate"},
           {"--switch-rate", "x", "--switch-rate"},
           {"--jump-share", "0", "jump share must be in (0, 1]"},
           {"--jump-share", "1.5", "jump share"},
           {"--outlier-probability", "1", "outlier probability must be in [0, 1)"},
           {"--outlier-probability", "-1e-3", "outlier probability"},
           {"--lag", "-1", "lag"},
           {"--lag", "2.5", "--lag"},
           {"--lag", "10001", "lag must be a whole number of readings in [0, 10000]"},
           {"--lag", "x", "--lag"},
           {"--lag", "3000000000", "lag must be a whole number of readings in [0, 10000] (got 3000000000)"},
           {"--lag", "99999999999999999999", "(got 99999999999999999999)"},
           {"--window", "0", "window must be a whole number of readings in [1, 10000] (got 0)"},
           {"--window", "-3", "window"},
           {"--window", "2.5", "window must be a whole number of readings in [1, 10000] (got 2.5)"},
           {"--window", "10001", "window"},
           {"--window", "x", "--window"},
           // A count as typed, decimal only (CLI11 would read 010 as octal 8).
           {"--lag", "1234567", "lag must be a whole number of readings in [0, 10000] (got 1234567)"},
           {"--lag", "010", "lag must be a whole number of readings in [0, 10000] (got 010)"},
           {"--window", "1e1", "window must be a whole number of readings in [1, 10000] (got 1e1)"},
           {"--window", "10.0", "(got 10.0)"}}) {
    EXPECT_TRUE(FailsWith(Track({option, value}, input), {message})) << option << " " << value;
  }
  EXPECT_TRUE(FailsWith({"identify", Library(), "--sensor", kSensor, "--input", input, "--lag", "3"},
                        {"--lag needs --track"}));
  EXPECT_TRUE(FailsWith({"identify", Library(), "--sensor", kSensor, "--input", input, "--window", "3"},
                        {"--window needs --track"}));
  EXPECT_TRUE(FailsWith(Track({"--method", "paper"}, input), {"--track", "specific method"}));
  EXPECT_TRUE(FailsWith(Track({"--switch-rate", "1e-300", "--jump-share", "1e-30"}, input), {"too small"}));
  RunOk(Track({"--outlier-probability", "1e-320"}, input));  // a subnormal is a number
}

// A bad line ends the stream with exit status 2 after the answers to every line before it,
// those the lag still held included.
TEST(TrackCliTest, ABadLineEndsTheStreamAfterEveryEarlierAnswer) {
  const std::string csv = ReadTestFile(Sequence());
  std::string head;
  std::size_t lines = 0, start = 0;
  for (; lines < 7; ++lines) start = csv.find('\n', start) + 1;  // the header and six readings
  const std::string bad = WriteTestFile("bad-track.csv", csv.substr(0, start) + "1,2,nan,4,5,6\n" + csv.substr(start));
  for (const char* lag : {"0", "2", "10"}) {
    const std::vector<std::string> args = Track({"--lag", lag}, "-");
    const Outcome o = RunCfid(args, bad);
    EXPECT_TRUE(o.exited && o.status == 2) << Describe(args, o);
    const std::vector<json> records = ParseLines(o.out);
    ASSERT_EQ(records.size(), 6u) << "lag " << lag;
    for (std::size_t t = 0; t < records.size(); ++t) EXPECT_EQ(records[t]["index"], t);
    EXPECT_NE(o.err.find("standard input: line 8"), std::string::npos) << o.err;
    EXPECT_EQ(o.err.find('\n'), o.err.size() - 1) << o.err;
  }
}

// A reading the identifier takes alone but a window's mean could not (beyond 1e12 / sqrt(W)
// error boxes) is refused by number before any answer from a file, and ends the stream at its
// line from standard input.
TEST(TrackCliTest, AReadingBeyondTheWindowsRangeIsRefusedByNumber) {
  const std::string csv = ReadTestFile(Sequence());
  std::size_t start = 0;
  for (int lines = 0; lines < 4; ++lines) start = csv.find('\n', start) + 1;  // the header and three readings
  // fz at 0.9e12 of the sensor's half width 0.0445: within 1e12 boxes, beyond 1e12 / sqrt(5).
  const std::string large = WriteTestFile("large-track.csv", csv.substr(0, start) + "0,0,-4.005e10,0,0,0\n" + csv.substr(start));
  RunOk(Track({}, large));
  const Outcome file = RunCfid(Track({"--window", "5"}, large));
  EXPECT_TRUE(FailsWith(Track({"--window", "5"}, large),
                        {"large-track.csv: reading 3: reading component fz is out of range for a window of 5 readings"}))
      << Describe(Track({"--window", "5"}, large), file);
  EXPECT_EQ(file.out, "");
  const std::vector<std::string> args = Track({"--window", "5"}, "-");
  const Outcome stream = RunCfid(args, large);
  EXPECT_TRUE(stream.exited && stream.status == 2) << Describe(args, stream);
  EXPECT_EQ(ParseLines(stream.out).size(), 3u);
  EXPECT_NE(stream.err.find("standard input: line 5: reading component fz is out of range for a window of 5"),
            std::string::npos)
      << stream.err;
  EXPECT_EQ(stream.err.find('\n'), stream.err.size() - 1) << stream.err;
}

}  // namespace
}  // namespace cfid
