// cfid identify [LIBRARY] [--hypotheses FILE.json] --sensor SENSOR.json
//               (--wrench fx,fy,fz,mx,my,mz | --input READINGS.csv | --input -)
//               [--method specific|paper] [--significance A]
//               [--samples N] [--seed S] [--tolerance T] [--top K] [--no-prune]
//               [--track [--switch-rate R] [--jump-share S] [--outlier-probability D] [--lag L]]

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cfid/error.hpp"
#include "cfid/hypotheses.hpp"
#include "cfid/identify.hpp"
#include "cfid/library.hpp"
#include "cfid/readings.hpp"
#include "cfid/sensor.hpp"
#include "cfid/tracker.hpp"
#include "commands.hpp"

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
  int top = 0;  // hypotheses and feature sets listed per record; 0 for all
  bool track = false;
  TrackOptions track_options;
};

template <typename T>
nlohmann::ordered_json OrNull(const std::optional<T>& value) {
  return value.has_value() ? nlohmann::ordered_json(*value) : nlohmann::ordered_json(nullptr);
}

// A number, or null when it is absent or not finite (JSON has no infinity).
nlohmann::ordered_json FiniteOrNull(const std::optional<double>& value) {
  return value.has_value() && std::isfinite(*value) ? nlohmann::ordered_json(*value)
                                                    : nlohmann::ordered_json(nullptr);
}

// How many of `size` items a record lists: the `top` first (all for 0). With hundreds of
// formations, writing every one costs more than identifying the reading.
std::size_t Listed(std::size_t size, int top) {
  return top == 0 ? size : std::min(size, static_cast<std::size_t>(top));
}

// A hypothesis's entry in a record, with the confidence the record ranks it by.
nlohmann::ordered_json HypothesisJson(const Identifier& identifier, const HypothesisResult& h,
                                      const std::optional<double>& confidence) {
  return {{"name", identifier.name(h.hypothesis)},
          {"dimension", h.dimension},
          {"nominal_in_cone", h.nominal_in_cone},
          {"box_feasible", OrNull(h.box_feasible)},
          {"d_min", OrNull(h.d_min)},
          {"d_min_box", OrNull(h.d_min_box)},
          {"d_noise", OrNull(h.d_noise)},
          {"fit", OrNull(h.fit)},
          {"log_likelihood", FiniteOrNull(h.log_likelihood)},
          {"confidence", OrNull(confidence)}};
}

nlohmann::ordered_json FeatureSetsJson(const Identifier& identifier, const std::vector<FeatureSetResult>& sets,
                                       int top) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < Listed(sets.size(), top); ++k) {
    out.push_back({{"name", identifier.feature_set_name(sets[k].feature_set)}, {"confidence", OrNull(sets[k].confidence)}});
  }
  return out;
}

std::string Dump(const nlohmann::ordered_json& line) {
  return line.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

// One JSON Lines record (SPEC §4); also_consistent, best_feature_set, feature_sets, and per
// hypothesis dimension, d_min_box, d_noise, fit and log_likelihood are cfid's additions.
std::string ResultLine(const Identifier& identifier, const IdentifyResult& result,
                       std::size_t index, int top) {
  std::vector<std::size_t> rank(identifier.size());
  for (std::size_t k = 0; k < result.ranked.size(); ++k) rank[result.ranked[k].hypothesis] = k;
  nlohmann::ordered_json hypotheses = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < Listed(result.ranked.size(), top); ++k) {
    hypotheses.push_back(HypothesisJson(identifier, result.ranked[k], result.ranked[k].confidence));
  }
  nlohmann::ordered_json also = nlohmann::ordered_json::array();
  for (std::size_t j : result.also_consistent) {
    also.push_back({{"name", identifier.name(j)}, {"confidence", OrNull(result.ranked[rank[j]].confidence)}});
  }
  return Dump({{"index", index},
               {"case", to_string(result.identify_case)},
               {"best", identifier.name(result.ranked.front().hypothesis)},
               {"also_consistent", std::move(also)},
               {"best_feature_set", identifier.feature_set_name(result.feature_sets.front().feature_set)},
               {"feature_sets", FeatureSetsJson(identifier, result.feature_sets, top)},
               {"hypotheses", std::move(hypotheses)}});
}

// The record of a tracked reading: the same fields, with the case, the ranking and every
// confidence the tracker's, and beside them the single-reading answer (`single_case`,
// `single_best`, `single_confidence` of the best, and per hypothesis its `single_confidence`).
std::string TrackLine(const Identifier& identifier, const TrackResult& tracked, int top) {
  const IdentifyResult& single = *tracked.single;
  std::vector<std::size_t> rank(identifier.size());
  for (std::size_t k = 0; k < single.ranked.size(); ++k) rank[single.ranked[k].hypothesis] = k;
  auto confidence = [&](std::size_t h) { return tracked.confidence[static_cast<Eigen::Index>(h)]; };
  nlohmann::ordered_json hypotheses = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < Listed(tracked.ranked.size(), top); ++k) {
    const HypothesisResult& h = single.ranked[rank[tracked.ranked[k]]];
    nlohmann::ordered_json item = HypothesisJson(identifier, h, confidence(h.hypothesis));
    item["single_confidence"] = OrNull(h.confidence);
    hypotheses.push_back(std::move(item));
  }
  nlohmann::ordered_json also = nlohmann::ordered_json::array();
  for (std::size_t j : tracked.also_consistent) {
    also.push_back({{"name", identifier.name(j)}, {"confidence", confidence(j)}});
  }
  const HypothesisResult& single_best = single.ranked.front();
  return Dump({{"index", tracked.index},
               {"case", to_string(tracked.identify_case)},
               {"best", identifier.name(tracked.ranked.front())},
               {"also_consistent", std::move(also)},
               {"best_feature_set", identifier.feature_set_name(tracked.feature_sets.front().feature_set)},
               {"feature_sets", FeatureSetsJson(identifier, tracked.feature_sets, top)},
               {"hypotheses", std::move(hypotheses)},
               {"single_case", to_string(single.identify_case)},
               {"single_best", identifier.name(single_best.hypothesis)},
               {"single_confidence", OrNull(single_best.confidence)}});
}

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
  // Answers reading i (tracked: the reading `lag` before it, if any), into `out`.
  void Answer(const Wrench& reading, std::size_t i, std::string& out) {
    if (!tracker_) {
      out += ResultLine(identifier_, Identify(identifier_, workspace_, reading, i), i, top_) + '\n';
    } else if (const TrackResult* tracked = tracker_->Update(reading)) {
      out += TrackLine(identifier_, *tracked, top_) + '\n';
    }
  }
  // The tracked readings that the lag still holds, at the end of the sequence.
  void Finish(std::string& out) {
    while (tracker_) {
      const TrackResult* tracked = tracker_->Flush();
      if (tracked == nullptr) return;
      out += TrackLine(identifier_, *tracked, top_) + '\n';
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
        identifier.CheckReading(*reading);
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
  const Identifier identifier(library, uncompiled, sensor, WithMethod(args.options, args.method));
  if (args.input == "-") {
    StreamIdentify(identifier, args);
    return;
  }
  const std::vector<Wrench> readings = args.input.empty()
                                           ? std::vector<Wrench>{ParseWrench(args.wrench, "--wrench")}
                                           : LoadReadingsCsv(args.input);
  for (std::size_t i = 0; i < readings.size(); ++i) {  // all refused before any is answered
    try {
      identifier.CheckReading(readings[i]);
    } catch (const Error& e) {
      const std::string where = args.input.empty() ? "--wrench" : args.input + ": reading " + std::to_string(i);
      throw Error(where + ": " + e.what());
    }
  }
  Answerer answerer(identifier, args);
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
