#pragma once
/// @file
/// Ground truth: simulated readings of known contact formations (docs/evaluation.md), and the
/// files that carry them, `readings.csv` and `truth.csv`.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cfid/contact.hpp"
#include "cfid/sensor.hpp"
#include "cfid/wrench.hpp"

namespace cfid {

/// How readings are drawn. Per trial: a formation uniformly; a total normal force log-uniform in
/// [min_normal_force, max_normal_force]; its sharing among the contacts in one of three ways,
/// each a third of the time (nearly all on one contact, uniform on the simplex, near-even); per
/// contact a friction use uniform in [0, max_friction_use] (0: along the normal, 1: on the
/// pyramid's boundary) in a uniformly drawn tangential direction; then the sensor's noise.
struct SimulationOptions {
  /// Number of readings, in [1, 1e8].
  int trials = 1000;
  /// Trial k draws from its own stream of `seed` and k (apart from the Monte Carlo set's): a
  /// trial does not depend on how many there are.
  std::uint64_t seed = 0;
  /// Range of the total normal force, in the user's force unit, 0 < min <= max.
  double min_normal_force = 5;
  double max_normal_force = 50;
  /// The largest friction use, in [0, 1].
  double max_friction_use = 0.95;
};

/// One simulated reading.
struct SimulatedReading {
  /// Index of the true formation.
  std::size_t formation = 0;
  /// The external wrench the contacts balance (SPEC §2: `g = -w`), in the sensor frame.
  Wrench noise_free_S = Wrench::Zero();
  /// What the sensor reads: noise_free_S plus one draw of the sensor's error.
  Wrench reading_S = Wrench::Zero();
};

/// Draws `options.trials` readings of `formations` through `sensor`. Deterministic by seed.
/// @throws cfid::Error if `formations` is empty, an option is out of range, or a wrench lies
///   beyond what Identify accepts (kMaxReadingBoxes error-box half widths).
[[nodiscard]] std::vector<SimulatedReading> Simulate(const std::vector<ContactFormation>& formations,
                                                     const SensorModel& sensor,
                                                     const SimulationOptions& options);

/// A record of `truth.csv`: the true formation's name and, when the file has them, the
/// noise-free wrench in the sensor frame.
struct TruthRecord {
  std::string name;
  std::optional<Wrench> noise_free_S;
};

/// Why a formation name cannot go into `truth.csv` (a comma, quote or line break, or a leading or
/// trailing blank, which CSV readers trim), or an empty string when it can.
[[nodiscard]] std::string TruthNameProblem(const std::string& name);

/// Writes `DIR/readings.csv` (header `fx,fy,fz,mx,my,mz`) and `DIR/truth.csv` (header
/// `index,name,fx,fy,fz,mx,my,mz`, the noise-free wrench), creating DIR if needed. Both are
/// written to temporary files first and renamed only when both are complete, so a failed save
/// leaves the old pair; only an interruption between the two renames can mix them. Numbers have 17 significant digits, so they read back exactly.
/// @throws cfid::Error if a name has a TruthNameProblem, or a file cannot be written.
void SaveSimulation(const std::string& dir, const std::vector<ContactFormation>& formations,
                    const std::vector<SimulatedReading>& readings);

/// Reads a `truth.csv`: header with `index` and `name`, optionally all of `fx,fy,fz,mx,my,mz`;
/// indices must be 0, 1, 2, ... in order.
/// @throws cfid::Error naming the file and line for a missing file, a missing column, an index
///   out of sequence, an empty name, or a value that is not a finite number.
[[nodiscard]] std::vector<TruthRecord> LoadTruthCsv(const std::string& path);

}  // namespace cfid
