#pragma once
/// @file
/// Ground truth: simulated readings of known contact formations (docs/evaluation.md), and the
/// files that carry them, `readings.csv` and `truth.csv`.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cfid/io/sensor.hpp"
#include "cfid/model/contact.hpp"
#include "cfid/model/wrench.hpp"
#include "cfid/offline/neighbours.hpp"

namespace cfid {

/// One way to share a trial's total normal force among its formation's contacts.
struct LoadSharing {
  enum class Kind {
    /// One contact, drawn uniformly, carries 1 - ε (ε uniform in [0, 0.05]); the others share ε
    /// in proportions drawn uniformly on the simplex.
    kDominant,
    /// Shares drawn from the symmetric Dirichlet distribution of `concentration` α: α = 1 is
    /// uniform on the simplex, large α near-even, small α puts nearly all force on few contacts.
    kDirichlet,
  };
  Kind kind = Kind::kDirichlet;
  /// α > 0, for kDirichlet.
  double concentration = 1;
};

/// The sharing `spec` names: a comma-separated list of `dominant` and `dirichlet:A` (A > 0, at
/// most 1000), one of which each trial draws uniformly; for example `dirichlet:0.3`, or the
/// default `dominant,dirichlet:1,dirichlet:4`.
/// @throws cfid::Error naming the part that is not one of those.
[[nodiscard]] std::vector<LoadSharing> ParseLoadSharing(const std::string& spec);

/// The text ParseLoadSharing reads back.
[[nodiscard]] std::string to_string(const std::vector<LoadSharing>& sharing);

/// How readings are drawn. Per trial: a formation uniformly (among `formations`, or all); a total
/// normal force log-uniform in [min_normal_force, max_normal_force]; its sharing among the
/// contacts by one of the ways of `load_sharing`, drawn uniformly (by default a third of the time
/// each: nearly all on one contact, uniform on the simplex, near-even); per contact a friction
/// use uniform in [0, max_friction_use] (0: along the normal, 1: on the pyramid's boundary) in a
/// uniformly drawn tangential direction; then the sensor's noise.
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
  /// The ways to share the normal force, at least one.
  std::vector<LoadSharing> load_sharing = ParseLoadSharing("dominant,dirichlet:1,dirichlet:4");
  /// The indices of the formations to draw from; empty for all of them.
  std::vector<std::size_t> formations;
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
/// @throws cfid::Error if `formations` is empty, an option is out of range (an index of
///   `options.formations` included), or a wrench lies
///   beyond what Identify accepts (kMaxReadingBoxes error-box half widths).
[[nodiscard]] std::vector<SimulatedReading> Simulate(const std::vector<ContactFormation>& formations,
                                                     const SensorModel& sensor,
                                                     const SimulationOptions& options);

/// The mean dwell of a trajectory, in readings: half a second of a 1 kHz sensor.
inline constexpr double kDefaultMeanDwell = 500;

/// Per reading, the largest step of a trajectory's load walks (docs/evaluation.md): each step is
/// uniform in [-step, step]. Over a 500-reading dwell a walk spreads by about step * sqrt(500 / 3)
/// (0.26 in log force, so the force moves by about 30%; 0.13 in friction use; 15 degrees of
/// direction), a substantial change; from one reading to the next each contact's force changes by
/// a few percent at most, smoothly.
inline constexpr double kLogForceStep = 0.02;
inline constexpr double kLogShareStep = 0.02;
inline constexpr double kFrictionUseStep = 0.01;
inline constexpr double kDirectionStep = 0.02;  // radians
/// No contact's share of the normal force falls below this fraction of an even share (1 / n of
/// n contacts): a contact pressed with less for hundreds of readings is, to a force sensor, the
/// formation without it, and the sequence would be labelled with a formation it does not show.
inline constexpr double kMinEvenShare = 0.2;
/// The share of a trajectory's changes that go to any other formation the walk may visit rather
/// than to a neighbour: walks then leave groups of neighbours that lead nowhere else (a
/// hand-written set's graph knows only shared contacts).
inline constexpr double kTrajectoryJumpShare = 0.1;

/// How a sequence of readings is drawn (SimulateTrajectory). `simulation` gives the number of
/// readings (`trials`), the seed, the force range, the friction use bound, the ways to share the
/// load at the start of a dwell, and the formations the walk may visit.
struct TrajectoryOptions {
  /// The draw's options; `trials` is the number of readings of the sequence.
  SimulationOptions simulation;
  /// D, the mean number of readings a formation lasts, finite and >= 1. Each dwell is uniform in
  /// [D/2, 3D/2], rounded, at least 1: not geometric, so that a tracker's geometric model of
  /// switches (tracker.hpp) is not the model that generated the data.
  double mean_dwell = kDefaultMeanDwell;
};

/// Draws a sequence of `options.simulation.trials` readings in which the contact formation
/// changes now and then, as a robot's contact state does. The first formation is drawn uniformly
/// among those of `options.simulation.formations` (or all); at the end of each dwell the next is
/// drawn uniformly among its neighbours in `neighbours` that the walk may visit, or, with
/// probability kTrajectoryJumpShare or when it has none, among all the other formations it may
/// visit (a formation that is the only one stays).
/// At each change a fresh load is drawn as Simulate draws one; within a dwell the total normal
/// force (log scale), the shares among the contacts (log scale), each contact's friction use and
/// its tangential direction drift as bounded random walks, one step per reading (kLogForceStep
/// and the others), reflected at the bounds of the force range and of the friction use. Every
/// reading gets one draw of the sensor's error. Deterministic by seed; fewer readings are a prefix
/// of more; the sequence of formations and noise-free wrenches in C does not depend on the
/// sensor's noise model.
/// @throws cfid::Error if Simulate would refuse `options.simulation`, `neighbours` is not a graph
///   over `formations`, or the mean dwell is not a finite number >= 1.
[[nodiscard]] std::vector<SimulatedReading> SimulateTrajectory(
    const std::vector<ContactFormation>& formations, const NeighbourGraph& neighbours,
    const SensorModel& sensor, const TrajectoryOptions& options);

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
