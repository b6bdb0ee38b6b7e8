#pragma once
// The confusion matrix of an evaluation as a picture, drawn by gnuplot.

#include <string>

#include "cfid/evaluate.hpp"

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

}  // namespace cfid::app
