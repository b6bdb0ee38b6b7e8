// cfid identify [LIBRARY] [--hypotheses FILE.json] --sensor SENSOR.json
//               (--wrench fx,fy,fz,mx,my,mz | --input READINGS.csv | --input -)
//               [--method specific|paper] [--significance A]
//               [--samples N] [--seed S] [--tolerance T] [--top K] [--no-prune]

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

// One JSON Lines record (SPEC §4); also_consistent, best_feature_set, feature_sets, and per
// hypothesis dimension, d_min_box, d_noise, fit and log_likelihood are cfid's additions. Lists
// the `top` best hypotheses and feature sets (all for 0): with hundreds of formations, writing
// every one costs more than identifying the reading.
std::string ResultLine(const Identifier& identifier, const IdentifyResult& result,
                       std::size_t index, int top) {
  auto listed = [top](std::size_t size) {
    return top == 0 ? size : std::min(size, static_cast<std::size_t>(top));
  };
  std::vector<std::size_t> rank(identifier.size());
  for (std::size_t k = 0; k < result.ranked.size(); ++k) rank[result.ranked[k].hypothesis] = k;
  nlohmann::ordered_json hypotheses = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < listed(result.ranked.size()); ++k) {
    const HypothesisResult& h = result.ranked[k];
    hypotheses.push_back({{"name", identifier.name(h.hypothesis)},
                          {"dimension", h.dimension},
                          {"nominal_in_cone", h.nominal_in_cone},
                          {"box_feasible", OrNull(h.box_feasible)},
                          {"d_min", OrNull(h.d_min)},
                          {"d_min_box", OrNull(h.d_min_box)},
                          {"d_noise", OrNull(h.d_noise)},
                          {"fit", OrNull(h.fit)},
                          {"log_likelihood", FiniteOrNull(h.log_likelihood)},
                          {"confidence", OrNull(h.confidence)}});
  }
  nlohmann::ordered_json also = nlohmann::ordered_json::array();
  for (std::size_t j : result.also_consistent) {
    also.push_back({{"name", identifier.name(j)}, {"confidence", OrNull(result.ranked[rank[j]].confidence)}});
  }
  nlohmann::ordered_json sets = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < listed(result.feature_sets.size()); ++k) {
    const FeatureSetResult& f = result.feature_sets[k];
    sets.push_back({{"name", identifier.feature_set_name(f.feature_set)}, {"confidence", OrNull(f.confidence)}});
  }
  const nlohmann::ordered_json line = {
      {"index", index},
      {"case", to_string(result.identify_case)},
      {"best", identifier.name(result.ranked.front().hypothesis)},
      {"also_consistent", std::move(also)},
      {"best_feature_set", identifier.feature_set_name(result.feature_sets.front().feature_set)},
      {"feature_sets", std::move(sets)},
      {"hypotheses", std::move(hypotheses)}};
  return line.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

// `--input -`: readings from standard input, each answered (and flushed) as soon as its line
// arrives, for a sensor driver piped into cfid. A bad line stops the stream there with exit
// status 2, after the answers to the lines before it.
void StreamIdentify(const Identifier& identifier, int top) {
  ReadingsCsvStream stream(std::cin, "standard input");
  Workspace workspace(identifier);
  for (std::size_t i = 0;; ++i) {
    const std::optional<Wrench> reading = stream.Next();
    if (!reading.has_value()) return;
    try {
      identifier.CheckReading(*reading);
    } catch (const Error& e) {
      throw Error("standard input: line " + std::to_string(stream.line()) + ": " + e.what());
    }
    const std::string line = ResultLine(identifier, Identify(identifier, workspace, *reading, i), i, top) + "\n";
    std::fwrite(line.data(), 1, line.size(), stdout);
    std::fflush(stdout);
  }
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
    StreamIdentify(identifier, args.top);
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
  Workspace workspace(identifier);
  std::string out;
  for (std::size_t i = 0; i < readings.size(); ++i) {
    out += ResultLine(identifier, Identify(identifier, workspace, readings[i], i), i, args.top);
    out += '\n';
    if (out.size() > (1 << 16)) {
      std::fwrite(out.data(), 1, out.size(), stdout);
      out.clear();
    }
  }
  std::fwrite(out.data(), 1, out.size(), stdout);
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
  cmd->callback([args, wrench, input] {
    if (wrench->count() + input->count() != 1) throw Error("give exactly one of --wrench and --input");
    RunIdentify(*args);
  });
}

}  // namespace cfid::app
