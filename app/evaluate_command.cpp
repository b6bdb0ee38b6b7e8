// cfid evaluate LIBRARY --sensor SENSOR.json --input readings.csv --truth truth.csv
//               [--method specific|paper] [--json] [--plot FILE.svg|FILE.png]
//               [--ambiguity-radius R] [identification options]
// cfid evaluate LIBRARY --sensor SENSOR.json --input readings.csv --truth truth.csv --track
//               [--switch-rate r] [--jump-share s] [--outlier-probability d] [--lag L] [--window W]
//               [--settle k] [--json] [identification options]

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cfid/common/error.hpp"
#include "cfid/evaluation/evaluate.hpp"
#include "cfid/evaluation/simulate.hpp"
#include "cfid/io/readings.hpp"
#include "cfid/io/sensor.hpp"
#include "cfid/offline/library.hpp"
#include "commands.hpp"
#include "evaluation_plots.hpp"
#include "records.hpp"
#include "text_columns.hpp"

namespace cfid::app {
namespace {

struct EvaluateArgs {
  std::string library;
  std::string sensor;
  std::string input;
  std::string truth;
  std::string method;
  std::string plot;
  bool json = false;
  bool track = false;
  EvaluationOptions options;
  // With --track: the tracker's model and the settled readings (options.identify is used).
  SequenceEvaluationOptions sequence;
};

double Share(std::size_t part, std::size_t whole) {
  return whole == 0 ? 0.0 : static_cast<double>(part) / static_cast<double>(whole);
}

nlohmann::ordered_json ScoresJson(const Scores& s) {
  nlohmann::ordered_json bins = nlohmann::ordered_json::array();
  for (const CalibrationBin& b : s.bins) {
    if (b.readings == 0) continue;
    bins.push_back({{"min", b.min},
                    {"max", b.max},
                    {"readings", b.readings},
                    {"mean_confidence", b.confidence_sum / static_cast<double>(b.readings)},
                    {"accuracy", Share(b.correct, b.readings)}});
  }
  return {{"readings", s.readings},
          {"correct", s.correct},
          {"accuracy", s.accuracy()},
          {"expected_calibration_error", s.expected_calibration_error},
          {"calibrated_readings", s.binned()},
          {"log_loss", s.log_loss},
          {"log_loss_readings", s.log_loss_readings},
          {"unique", s.unique},
          {"unique_correct", s.unique_correct},
          {"unique_precision", s.unique_precision()},
          {"calibration", std::move(bins)}};
}

nlohmann::ordered_json LevelJson(const LevelScores& level, bool has_ambiguity) {
  nlohmann::ordered_json out = {{"all", ScoresJson(level.all)}};
  if (has_ambiguity) out["unambiguous"] = ScoresJson(level.unambiguous);
  return out;
}

void PrintScoreRow(const char* title, const Scores& s) {
  std::printf("%-24s  %8zu  %6.4f  %6.4f  %8.4f  %7zu  %9.4f\n", title, s.readings, s.accuracy(),
              s.expected_calibration_error, s.log_loss, s.unique, s.unique_precision());
}

void PrintReliability(const Scores& s, const char* title) {
  if (s.binned() == 0) return;
  std::printf("\n%s\n", title);
  std::printf("%-15s  %8s  %15s  %8s\n", "confidence", "readings", "mean confidence", "accuracy");
  for (const CalibrationBin& b : s.bins) {
    if (b.readings == 0) continue;
    std::printf("[%5.3f, %5.3f%c  %8zu  %15.4f  %8.4f\n", b.min, b.max, b.max == 1.0 ? ']' : ')',
                b.readings, b.confidence_sum / static_cast<double>(b.readings),
                Share(b.correct, b.readings));
  }
}

nlohmann::ordered_json ToJson(const Evaluation& e, const EvaluationOptions& options) {
  const bool has_ambiguity = !e.ambiguous.empty();
  const std::size_t unambiguous = e.readings() - e.ambiguous_count();
  nlohmann::ordered_json formations = nlohmann::ordered_json::array();
  for (std::size_t t = 0; t < e.names.size(); ++t) {
    const FormationScore& f = e.formations[t];
    nlohmann::ordered_json item = {{"name", e.names[t]},
                                   {"label", LabelJson(e.labels[t])},
                                   {"readings", f.readings},
                                   {"correct", f.correct},
                                   {"accuracy", Share(f.correct, f.readings)}};
    if (has_ambiguity) {
      item["ambiguous"] = f.ambiguous;
      item["unambiguous_accuracy"] =
          f.readings > f.ambiguous ? nlohmann::ordered_json(Share(f.unambiguous_correct, f.readings - f.ambiguous))
                                   : nlohmann::ordered_json(nullptr);
    }
    formations.push_back(std::move(item));
  }
  nlohmann::ordered_json out = {{"method", to_string(options.identify.method)},
                                {"readings", e.readings()},
                                {"correct", e.correct()},
                                {"accuracy", Share(e.correct(), e.readings())}};
  if (has_ambiguity) {
    out["ambiguity_radius"] = options.ambiguity_radius;
    out["ambiguous"] = e.ambiguous_count();
    out["ambiguous_share"] = Share(e.ambiguous_count(), e.readings());
    out["unambiguous_correct"] = e.unambiguous_correct();
    out["unambiguous_accuracy"] = Share(e.unambiguous_correct(), unambiguous);
  }
  out["seconds"] = e.seconds;
  out["readings_per_second"] = e.seconds > 0 ? static_cast<double>(e.readings()) / e.seconds : 0.0;
  out["names"] = e.names;
  out["confusion"] = e.confusion;
  out["formations"] = std::move(formations);
  out["feature_sets"] = e.feature_sets;
  out["scores"] = {{"pose", LevelJson(e.pose, has_ambiguity)},
                   {"formation", LevelJson(e.formation, has_ambiguity)}};
  return out;
}

void PrintText(const Evaluation& e, const EvaluationOptions& options) {
  const bool has_ambiguity = !e.ambiguous.empty();
  const std::size_t unambiguous = e.readings() - e.ambiguous_count();
  std::printf("method %s: %zu readings identified in %.3f s (%.0f readings/s)\n",
              to_string(options.identify.method), e.readings(), e.seconds,
              e.seconds > 0 ? static_cast<double>(e.readings()) / e.seconds : 0.0);
  std::printf("top-1 accuracy            %.4f (%zu/%zu)\n", Share(e.correct(), e.readings()),
              e.correct(), e.readings());
  if (has_ambiguity) {
    std::printf("inherently ambiguous      %.4f (%zu/%zu within %g error-box units of a cone of "
                "another formation of the same or lower dimension)\n",
                Share(e.ambiguous_count(), e.readings()), e.ambiguous_count(), e.readings(),
                options.ambiguity_radius);
    std::printf("top-1 on the rest         %.4f (%zu/%zu)\n", Share(e.unambiguous_correct(), unambiguous),
                e.unambiguous_correct(), unambiguous);
  } else {
    std::printf("(truth has no noise-free wrenches: ambiguity not assessed)\n");
  }
  std::printf("\n%-24s  %8s  %6s  %6s  %8s  %7s  %9s\n", "scores", "readings", "top-1", "ECE",
              "log loss", "unique", "precision");
  PrintScoreRow("pose, all readings", e.pose.all);
  if (has_ambiguity) PrintScoreRow("pose, the rest", e.pose.unambiguous);
  PrintScoreRow("formation, all readings", e.formation.all);
  if (has_ambiguity) PrintScoreRow("formation, the rest", e.formation.unambiguous);
  std::printf("(formation: the feature set, %zu of them, confidences summed over poses; ECE over %d "
              "equal-width bins of the answer's confidence; log loss -ln P(true); precision of the "
              "answers of case unique)\n",
              e.feature_sets.size(), kCalibrationBins);
  // Each formation by its label when it has one (generated names run to 200 characters; the
  // JSON output has both).
  std::vector<std::string> shown;
  for (std::size_t t = 0; t < e.names.size(); ++t) shown.push_back(e.labels[t].empty() ? e.names[t] : e.labels[t]);
  std::size_t width = 4;
  for (const std::string& name : shown) width = std::max(width, CharacterCount(name));
  std::printf("\n%s  %8s  %8s  %9s  %8s\n", PadRight("true formation", width + 4).c_str(), "readings", "accuracy",
              "ambiguous", "the rest");
  for (std::size_t t = 0; t < e.names.size(); ++t) {
    const FormationScore& f = e.formations[t];
    std::printf("%2zu  %s  %8zu  %8.4f", t, PadRight(shown[t], width).c_str(), f.readings,
                Share(f.correct, f.readings));
    if (has_ambiguity && f.readings > f.ambiguous) {
      std::printf("  %9zu  %8.4f", f.ambiguous, Share(f.unambiguous_correct, f.readings - f.ambiguous));
    } else if (has_ambiguity) {
      std::printf("  %9zu  %8s", f.ambiguous, "n/a");
    }
    std::printf("\n");
  }
  std::printf("\nconfusion matrix (rows: true formation, columns: identified as, by number)\n%-4s", "");
  for (std::size_t p = 0; p < e.names.size(); ++p) std::printf(" %5zu", p);
  std::printf("\n");
  for (std::size_t t = 0; t < e.names.size(); ++t) {
    std::printf("%2zu  ", t);
    for (std::size_t p = 0; p < e.names.size(); ++p) std::printf(" %5zu", e.confusion[t][p]);
    std::printf("\n");
  }
  PrintReliability(e.pose.all, "reliability: all readings by the confidence of their answer");
  if (has_ambiguity) {
    PrintReliability(e.pose.unambiguous, "reliability: readings that are not inherently ambiguous");
  }
}

nlohmann::ordered_json SequenceScoresJson(const SequenceScores& s) {
  auto delay = [](const std::optional<std::size_t>& d) {
    return d.has_value() ? nlohmann::ordered_json(*d) : nlohmann::ordered_json(nullptr);
  };
  return {{"readings", s.readings},
          {"correct", s.correct},
          {"accuracy", s.accuracy()},
          {"settled_readings", s.settled_readings},
          {"settled_correct", s.settled_correct},
          {"settled_accuracy", s.settled_accuracy()},
          {"settled_error_rate", s.settled_error_rate()},
          {"switches", s.switches},
          {"detected", s.delays.size()},
          {"missed", s.missed()},
          {"median_delay", delay(s.median_delay)},
          {"p95_delay", delay(s.p95_delay)},
          {"delays", s.delays},
          {"false_switches", s.false_switches},
          {"false_switches_per_10k", s.false_switches_per_10k()}};
}

nlohmann::ordered_json AnswersJson(const SequenceAnswers& a) {
  return {{"pose", SequenceScoresJson(a.pose)}, {"formation", SequenceScoresJson(a.formation)}};
}

nlohmann::ordered_json SequenceJson(const SequenceEvaluation& e, const SequenceEvaluationOptions& options) {
  return {{"method", to_string(options.identify.method)},
          {"readings", e.readings()},
          {"settle", options.settle},
          {"track",
           {{"switch_rate", options.track.switch_rate},
            {"jump_share", options.track.jump_share},
            {"outlier_probability", options.track.outlier_probability},
            {"lag", options.track.lag},
            {"window", options.track.window}}},
          {"seconds", e.seconds},
          {"readings_per_second", e.seconds > 0 ? static_cast<double>(e.readings()) / e.seconds : 0.0},
          {"names", e.names},
          {"feature_sets", e.feature_sets},
          {"tracked", AnswersJson(e.tracked)},
          {"single", AnswersJson(e.single)}};
}

// A delay, or n/a when no switch was detected.
std::string DelayText(const std::optional<std::size_t>& d) {
  return d.has_value() ? std::to_string(*d) : "n/a";
}

// The rows of one level, the tracked answer beside the single-reading one; the rows of the
// switches only when `switches`.
void PrintSequenceRows(const char* level, const SequenceScores& tracked, const SequenceScores& single,
                       bool switches) {
  std::printf("\n%-34s  %10s  %14s\n", level, "tracked", "single reading");
  auto rate = [](const char* title, double a, double b) {
    std::printf("%-34s  %10.4f  %14.4f\n", title, a, b);
  };
  rate("accuracy", tracked.accuracy(), single.accuracy());
  if (tracked.settled_readings == 0) {
    std::printf("%-34s  %10s  %14s\n", "accuracy, settled", "n/a", "n/a");
  } else {
    rate("accuracy, settled", tracked.settled_accuracy(), single.settled_accuracy());
    rate("error rate, settled", tracked.settled_error_rate(), single.settled_error_rate());
  }
  if (!switches) return;
  auto text = [](const char* title, const std::string& a, const std::string& b) {
    std::printf("%-34s  %10s  %14s\n", title, a.c_str(), b.c_str());
  };
  text("median detection delay (readings)", DelayText(tracked.median_delay), DelayText(single.median_delay));
  text("p95 detection delay (readings)", DelayText(tracked.p95_delay), DelayText(single.p95_delay));
  text("missed switches", std::to_string(tracked.missed()) + "/" + std::to_string(tracked.switches),
       std::to_string(single.missed()) + "/" + std::to_string(single.switches));
  std::printf("%-34s  %10.1f  %14.1f\n", "false switches per 10,000 readings",
              tracked.false_switches_per_10k(), single.false_switches_per_10k());
}

void PrintSequenceText(const SequenceEvaluation& e, const SequenceEvaluationOptions& options) {
  const TrackOptions& track = options.track;
  std::printf("method %s, one sequence of %zu readings identified and tracked in %.3f s (%.0f "
              "readings/s)\n",
              to_string(options.identify.method), e.readings(), e.seconds,
              e.seconds > 0 ? static_cast<double>(e.readings()) / e.seconds : 0.0);
  std::printf("tracker: switch rate %g, jump share %g, outlier probability %g, lag %d\n",
              track.switch_rate, track.jump_share, track.outlier_probability, track.lag);
  std::printf("true switches: %zu; settled: %zu readings, each at least %zu after the last switch "
              "or the start\n",
              e.tracked.pose.switches, e.tracked.pose.settled_readings, options.settle);
  PrintSequenceRows("pose (the formation named)", e.tracked.pose, e.single.pose, true);
  PrintSequenceRows("formation (its feature set)", e.tracked.formation, e.single.formation, false);
  std::printf("(definitions: docs/evaluation.md, \"Scoring a sequence\")\n");
}

void RunEvaluateSequence(EvaluateArgs args) {
  args.sequence.identify = WithMethod(args.options.identify, args.method);
  const Library library = Library::Load(args.library);
  const SensorModel sensor = LoadSensorModel(args.sensor);
  const std::vector<Wrench> readings = LoadReadingsCsv(args.input);
  const std::vector<TruthRecord> truth = LoadTruthCsv(args.truth);
  const SequenceEvaluation evaluation = [&] {
    try {
      return EvaluateSequence(library, sensor, readings, truth, args.sequence);
    } catch (const Error& e) {
      throw Error("evaluating the sequence " + args.input + " against " + args.truth + " with " +
                  args.library + ": " + e.what());
    }
  }();
  if (args.json) {
    std::cout << SequenceJson(evaluation, args.sequence)
                     .dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace)
              << "\n";
  } else {
    PrintSequenceText(evaluation, args.sequence);
  }
  std::fflush(stdout);
}

void RunEvaluate(EvaluateArgs args) {
  args.options.identify = WithMethod(args.options.identify, args.method);
  if (!args.plot.empty()) CheckPlotPath(args.plot);
  const Library library = Library::Load(args.library);
  const SensorModel sensor = LoadSensorModel(args.sensor);
  const std::vector<Wrench> readings = LoadReadingsCsv(args.input);
  const std::vector<TruthRecord> truth = LoadTruthCsv(args.truth);
  const Evaluation evaluation = [&] {
    try {
      return Evaluate(library, sensor, readings, truth, args.options);
    } catch (const Error& e) {
      throw Error("evaluating " + args.input + " against " + args.truth + " with " + args.library +
                  ": " + e.what());
    }
  }();
  if (!args.plot.empty()) {
    const std::string title = "cfid evaluate, method " + args.method + ": " + args.input;
    PlotConfusionMatrix(evaluation, title, args.plot);
    PlotReliabilityDiagram(evaluation, title, ReliabilityPlotPath(args.plot));
  }
  if (args.json) {
    std::cout << ToJson(evaluation, args.options).dump(2, ' ', false,
                                                       nlohmann::ordered_json::error_handler_t::replace)
              << "\n";
  } else {
    PrintText(evaluation, args.options);
  }
  std::fflush(stdout);
}

}  // namespace

void AddEvaluateCommand(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate", "Score identification against known formations: accuracy and confusion matrix");
  cmd->add_option("library", args->library, "Compiled library")->required();
  cmd->add_option("--sensor", args->sensor, "Sensor model (cfid-sensor/1 JSON)")->required();
  cmd->add_option("--input", args->input, "CSV of sensor-frame readings (cfid simulate's readings.csv)")
      ->required();
  cmd->add_option("--truth", args->truth, "CSV of true formations, index,name[,fx,...,mz] "
                  "(cfid simulate's truth.csv)")->required();
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  CLI::Option* plot = cmd->add_option("--plot", args->plot, "Draw the confusion matrix into FILE.svg or FILE.png "
                                      "and the reliability diagram into FILE-reliability.svg or .png (gnuplot)");
  CLI::Option* radius = cmd->add_option("--ambiguity-radius", args->options.ambiguity_radius,
                                        "Error-box units within which a reading is inherently ambiguous")
                            ->default_val(args->options.ambiguity_radius);
  AddIdentifyOptions(*cmd, args->method, args->options.identify);
  // The report of a sequence has no confusion matrix and no ambiguity test (docs/evaluation.md).
  cmd->add_flag("--track", args->track,
                "Score the readings as one sequence, tracked and reading by reading "
                "side by side: accuracy, detection delays, false switches (docs/evaluation.md)")
      ->excludes(plot)
      ->excludes(radius);
  std::vector<CLI::Option*> track_only = AddTrackOptions(*cmd, args->sequence.track);
  track_only.push_back(
      cmd->add_option("--settle", args->sequence.settle,
                      "With --track: readings after each true switch (and the start) left out of the "
                      "settled scores")
          ->option_text("K")
          ->default_val(args->sequence.settle)
          ->check(CLI::Validator(
              [](std::string& text) -> std::string {
                // Digits only: CLI11 alone reads -1 into a std::size_t as a huge number.
                const bool digits = !text.empty() && text.size() <= 9 &&
                                    text.find_first_not_of("0123456789") == std::string::npos;
                return digits ? "" : "K is a whole number of readings from 0 to 999999999 (got " + text + ")";
              },
              "K")));
  cmd->callback([args, track_only] {
    for (const CLI::Option* option : track_only) {
      if (option->count() > 0 && !args->track) throw Error(option->get_name() + " needs --track");
    }
    if (args->track) {
      RunEvaluateSequence(*args);
    } else {
      RunEvaluate(*args);
    }
  });
}

}  // namespace cfid::app
