// cfid identify [LIBRARY] [--hypotheses FILE.json] --sensor SENSOR.json
//               (--wrench fx,fy,fz,mx,my,mz | --input READINGS.csv | --input -)
//               [--method specific|paper] [--significance A]
//               [--samples N] [--seed S] [--tolerance T] [--top K] [--no-prune]
//               [--track [--switch-rate R] [--jump-share S] [--outlier-probability D] [--lag L]
//                        [--window W]]

#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "cfid/common/error.hpp"
#include "cfid/io/hypotheses.hpp"
#include "cfid/io/readings.hpp"
#include "cfid/io/sensor.hpp"
#include "cfid/offline/library.hpp"
#include "cfid/online/identify.hpp"
#include "cfid/online/tracker.hpp"
#include "commands.hpp"
#include "records.hpp"

namespace cfid::app {
namespace {

struct IdentifyArgs {
  std::string library;
  std::string hypotheses;
  std::string sensor;
  std::string wrench;
  std::string input;
  std::string method;
  IdentifyOptions options;
  int top = 0;  // hypotheses and feature sets listed per record (records.hpp); 0 for all
  bool track = false;
  TrackOptions track_options;
};

// Answers readings one at a time, alone or tracked, writing each record to standard output.
class Answerer {
 public:
  Answerer(const Identifier& identifier, const IdentifyArgs& args)
      : identifier_(identifier), top_(args.top), workspace_(identifier) {
    if (!args.track) return;
    try {
      tracker_.emplace(identifier, args.track_options);
    } catch (const Error& e) {
      throw Error(std::string("--track: ") + e.what());
    }
  }
  // Refuses a reading that the identifier or, tracked, the tracker would refuse.
  void Check(const Wrench& reading) const {
    if (tracker_) {
      tracker_->CheckReading(reading);
    } else {
      identifier_.CheckReading(reading);
    }
  }
  // Answers reading i (tracked: the reading `lag` before it, if any), into `out`.
  void Answer(const Wrench& reading, std::size_t i, std::string& out) {
    if (!tracker_) {
      out += ResultRecord(identifier_, Identify(identifier_, workspace_, reading, i), i, top_) + '\n';
    } else if (const TrackResult* tracked = tracker_->Update(reading)) {
      out += TrackRecord(identifier_, *tracked, top_) + '\n';
    }
  }
  // The tracked readings that the lag still holds, at the end of the sequence.
  void Finish(std::string& out) {
    while (tracker_) {
      const TrackResult* tracked = tracker_->Flush();
      if (tracked == nullptr) return;
      out += TrackRecord(identifier_, *tracked, top_) + '\n';
    }
  }

 private:
  const Identifier& identifier_;
  int top_;
  Workspace workspace_;
  std::optional<Tracker> tracker_;
};

void Write(std::string& out) {
  std::fwrite(out.data(), 1, out.size(), stdout);
  out.clear();
}

// `--input -`: readings from standard input, each answered (and flushed) as soon as its line
// arrives, for a sensor driver piped into cfid. A bad line stops the stream there with exit
// status 2, after the answers to the lines before it.
void StreamIdentify(const Identifier& identifier, const IdentifyArgs& args) {
  ReadingsCsvStream stream(std::cin, "standard input");
  Answerer answerer(identifier, args);
  std::string out;
  try {
    for (std::size_t i = 0;; ++i) {
      const std::optional<Wrench> reading = stream.Next();
      if (!reading.has_value()) break;
      try {
        answerer.Check(*reading);
      } catch (const Error& e) {
        throw Error("standard input: line " + std::to_string(stream.line()) + ": " + e.what());
      }
      answerer.Answer(*reading, i, out);
      Write(out);
      std::fflush(stdout);
    }
  } catch (const Error&) {
    // The stream ends at a bad line: the readings a lag still holds are answered first.
    answerer.Finish(out);
    Write(out);
    std::fflush(stdout);
    throw;
  }
  answerer.Finish(out);
  Write(out);
  std::fflush(stdout);
}

void RunIdentify(const IdentifyArgs& args) {
  if (args.library.empty() && args.hypotheses.empty()) {
    throw Error("give a compiled LIBRARY, --hypotheses FILE.json, or both");
  }
  const Library library = args.library.empty() ? Library() : Library::Load(args.library);
  const std::vector<ContactFormation> uncompiled =
      args.hypotheses.empty() ? std::vector<ContactFormation>() : LoadHypotheses(args.hypotheses);
  const SensorModel sensor = LoadSensorModel(args.sensor);
  const IdentifyOptions options = WithMethod(args.options, args.method);
  const Identifier identifier(library, uncompiled, sensor, options);
  if (args.input == "-") {
    StreamIdentify(identifier, args);
    return;
  }
  const std::vector<Wrench> readings = args.input.empty()
                                           ? std::vector<Wrench>{ParseWrench(args.wrench, "--wrench")}
                                           : LoadReadingsCsv(args.input);
  Answerer answerer(identifier, args);
  for (std::size_t i = 0; i < readings.size(); ++i) {  // all refused before any is answered
    try {
      answerer.Check(readings[i]);
    } catch (const Error& e) {
      const std::string where = args.input.empty() ? "--wrench" : args.input + ": reading " + std::to_string(i);
      throw Error(where + ": " + e.what());
    }
  }
  std::string out;
  for (std::size_t i = 0; i < readings.size(); ++i) {
    answerer.Answer(readings[i], i, out);
    if (out.size() > (1 << 16)) Write(out);
  }
  answerer.Finish(out);
  Write(out);
  std::fflush(stdout);
}

}  // namespace

void AddIdentifyCommand(CLI::App& app) {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "identify", "Identify the contact formation of sensor readings (JSON Lines on stdout)");
  cmd->add_option("library", args->library, "Compiled library (face-form route)");
  cmd->add_option("--hypotheses", args->hypotheses,
                  "Hypotheses without a face form (cfid-hypotheses/1 JSON), tested by LP");
  cmd->add_option("--sensor", args->sensor, "Sensor model (cfid-sensor/1 JSON)")->required();
  auto* wrench = cmd->add_option("--wrench", args->wrench,
                                 "One sensor-frame reading fx,fy,fz,mx,my,mz");
  auto* input = cmd->add_option("--input", args->input,
                                "CSV of sensor-frame readings with header fx,fy,fz,mx,my,mz; - "
                                "reads standard input and answers each line as it arrives");
  wrench->excludes(input);
  cmd->add_option("--top", args->top,
                  "List only the K best hypotheses and feature sets in each record; 0 lists all")
      ->option_text("K")
      ->default_val(0)
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            const bool digits = !text.empty() && text.size() <= 9 &&
                                text.find_first_not_of("0123456789") == std::string::npos;
            return digits ? "" : "K is a whole number from 0 to 999999999 (got " + text + ")";
          },
          "K"));
  AddIdentifyOptions(*cmd, args->method, args->options);
  cmd->add_flag("--track", args->track,
                "Treat the readings as one sequence and follow the formation through it with a hidden "
                "Markov model over the formations (docs/tracking.md)");
  const std::vector<CLI::Option*> track_options = AddTrackOptions(*cmd, args->track_options);
  cmd->callback([args, wrench, input, track_options] {
    if (wrench->count() + input->count() != 1) throw Error("give exactly one of --wrench and --input");
    for (const CLI::Option* option : track_options) {
      if (option->count() > 0 && !args->track) throw Error(option->get_name() + " needs --track");
    }
    RunIdentify(*args);
  });
}

}  // namespace cfid::app
