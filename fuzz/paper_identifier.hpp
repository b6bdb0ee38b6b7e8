#pragma once
// The bundled paper example (examples/paper) for the fuzz targets that identify readings: its
// sensor, its reading, its library (compiled once, in this process) and options cheap enough for
// thousands of executions a second.

#include "cfid/io/hypotheses.hpp"
#include "cfid/io/readings.hpp"
#include "cfid/io/sensor.hpp"
#include "cfid/offline/library.hpp"
#include "cfid/online/identify.hpp"
#include "fuzz_support.hpp"

namespace cfid::fuzz {

inline const SensorModel& PaperSensor() {
  static const SensorModel sensor = LoadSensorModel(ExampleFile("paper/sensor-vertex-face.json"));
  return sensor;
}

inline const Wrench& PaperReading() {
  static const Wrench reading = LoadReadingsCsv(ExampleFile("paper/reading-vertex-face.csv")).front();
  return reading;
}

inline const Library& PaperLibrary() {
  static const Library library = CompileLibrary(LoadHypotheses(ExampleFile("paper/hypotheses.json")));
  return library;
}

/// The default options with the smallest Monte Carlo set and solid-angle estimate: the paths
/// through the code are the same, at a fraction of the cost per execution.
inline IdentifyOptions QuickOptions() {
  IdentifyOptions options;
  options.samples = 16;
  options.solid_angle_directions = 16;
  return options;
}

}  // namespace cfid::fuzz
