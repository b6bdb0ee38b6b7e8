#pragma once
// The pictures of an evaluation, drawn by gnuplot: the confusion matrix and the reliability
// diagram.

#include <string>

#include "cfid/evaluation/evaluate.hpp"

namespace cfid::app {

/// Checks that `path` names an SVG or PNG file, before any work is done for it.
/// @throws cfid::Error for another extension.
void CheckPlotPath(const std::string& path);

/// Writes the confusion matrix (rows: true formation, columns: identified; colour: share of the
/// row, label: count) to `path` as SVG (`.svg`) or PNG (`.png`), atomically. `title` heads it.
/// @throws cfid::Error for another extension, when gnuplot is not installed or fails, or when
///   the file cannot be written.
void PlotConfusionMatrix(const Evaluation& evaluation, const std::string& title,
                         const std::string& path);

/// Where `--plot PATH` puts the reliability diagram: PATH with `-reliability` before its
/// extension (`plot.svg` -> `plot-reliability.svg`).
/// @throws cfid::Error for an extension other than .svg and .png.
[[nodiscard]] std::string ReliabilityPlotPath(const std::string& path);

/// Writes the reliability diagram of the pose-level answers (accuracy against mean confidence in
/// each of the kCalibrationBins bins, for all readings and for those not inherently ambiguous,
/// over the diagonal of perfect calibration, with the share of readings per bin as bars) to
/// `path`, as PlotConfusionMatrix does.
/// @throws cfid::Error as PlotConfusionMatrix.
void PlotReliabilityDiagram(const Evaluation& evaluation, const std::string& title,
                            const std::string& path);

}  // namespace cfid::app
