#include "cfid/evaluation/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <sstream>
#include <system_error>

#include "cfid/common/error.hpp"
#include "cfid/online/identify.hpp"
#include "cfid/online/monte_carlo.hpp"
#include "common/file_io.hpp"
#include "common/random.hpp"
#include "evaluation/parsers.hpp"
#include "io/csv.hpp"
#include "online/sensor_error.hpp"

namespace cfid {
namespace {

// No more than a file read whole may hold (kMaxRecordsReadWhole), so cfid evaluate reads every set.
constexpr int kMaxTrials = static_cast<int>(internal::kMaxRecordsReadWhole);
constexpr std::uint64_t kSimulationStream = 0x53494d554c415445ULL;  // "SIMULATE"
constexpr std::uint64_t kTrajectoryStream = 0x5452414a45435459ULL;  // "TRAJECTY"
constexpr std::uint64_t kTrajectoryNoiseStream = 0x5452414a4e4f4953ULL;  // "TRAJNOIS"
constexpr double kPi = 3.14159265358979323846;

constexpr double kMaxConcentration = 1000;
// The largest whole shape drawn as a sum of exponentials.
constexpr double kMaxExponentialSum = 16;

// A Gamma(shape, 1) variate: for a whole shape up to 16 the sum of that many exponentials, else
// Marsaglia and Tsang's method (boosted by U^(1/shape) for a shape below 1).
double Gamma(double shape, internal::RandomStream& random) {
  if (shape == std::floor(shape) && shape <= kMaxExponentialSum) {
    double sum = 0;
    for (int k = 0; k < static_cast<int>(shape); ++k) sum -= std::log(random.Uniform());
    return sum;
  }
  const double boost = shape < 1 ? std::pow(random.Uniform(), 1 / shape) : 1.0;
  const double d = (shape < 1 ? shape + 1 : shape) - 1.0 / 3;
  const double c = 1 / std::sqrt(9 * d);
  for (;;) {
    const double x = random.Gaussian();
    const double v = std::pow(1 + c * x, 3);
    if (v > 0 && std::log(random.Uniform()) < 0.5 * x * x + d - d * v + d * std::log(v)) {
      return boost * d * v;
    }
  }
}

// Shares of the total normal force, summing to 1, drawn one of the ways of `sharing`.
std::vector<double> DrawShares(std::size_t n, const std::vector<LoadSharing>& sharing,
                               internal::RandomStream& random) {
  std::vector<double> shares(n, 1.0);
  if (n == 1) return shares;
  const LoadSharing& way = sharing[random.Index(sharing.size())];
  if (way.kind == LoadSharing::Kind::kDominant) {
    // Nearly all on one contact: the rest share at most 5%.
    const double rest = random.Uniform(0.0, 0.05);
    double sum = 0;
    for (double& s : shares) sum += (s = -std::log(random.Uniform()));
    const std::size_t main = random.Index(n);
    const double main_weight = shares[main];
    for (std::size_t j = 0; j < n; ++j) {
      shares[j] = j == main ? 1 - rest : rest * shares[j] / (sum - main_weight);
    }
    return shares;
  }
  double sum = 0;
  for (double& s : shares) sum += (s = Gamma(way.concentration, random));
  if (!(sum > 0)) {
    // Every Gamma variate underflowed (α far below 1): the limit of such shares, all of the
    // load on one contact, drawn uniformly.
    std::fill(shares.begin(), shares.end(), 0.0);
    shares[random.Index(n)] = 1;
    return shares;
  }
  for (double& s : shares) s /= sum;
  return shares;
}

// A contact force of unit normal component inside the friction pyramid `edges` of a contact of
// normal `n`: the normal plus `use` times the point at `position` in [0, 1] on the segment
// between the tangential parts of edges `side` and `side + 1`. A frictionless contact pushes
// along its normal, whatever the use.
Vector3 PyramidForce(const Vector3& n, const Eigen::Matrix3Xd& edges, double use, Eigen::Index side,
                     double position) {
  if (edges.cols() == 1) return edges.col(0);
  const Eigen::Index next = (side + 1) % edges.cols();
  return n + use * ((1 - position) * (edges.col(side) - n) + position * (edges.col(next) - n));
}

// PyramidForce at `angle` (radians) around the pyramid's boundary: 2πk/m is edge k, linear in
// between, so that a direction that drifts by small angles drifts smoothly along the boundary.
Vector3 PyramidForceAt(const Vector3& n, const Eigen::Matrix3Xd& edges, double use, double angle) {
  const double x = angle / (2 * kPi) * static_cast<double>(edges.cols());
  const Eigen::Index side = std::min(static_cast<Eigen::Index>(x), edges.cols() - 1);
  return PyramidForce(n, edges, use, side, std::min(x - static_cast<double>(side), 1.0));
}

// A contact force of unit normal component with a friction use uniform in [0, max_use], in a
// tangential direction uniform along the pyramid's boundary.
Vector3 DrawDirection(const Contact& contact, double max_use, internal::RandomStream& random) {
  const Eigen::Matrix3Xd edges = FrictionPyramidEdges(contact);
  if (edges.cols() == 1) return edges.col(0);
  const double use = random.Uniform(0.0, max_use);
  const Eigen::Index k = static_cast<Eigen::Index>(random.Index(static_cast<std::size_t>(edges.cols())));
  return PyramidForce(contact.normal, edges, use, k, random.Uniform());
}

// The wrench [f; r x f] of force `f` at `point`, added to `w`.
void AddForce(const Vector3& point, const Vector3& f, Wrench& w) {
  w.head<3>() += f;
  w.tail<3>() += point.cross(f);
}

std::string Number(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

// Refuses what Simulate cannot draw from.
void CheckOptions(const std::vector<ContactFormation>& formations, const SimulationOptions& options) {
  CFID_THROW_UNLESS(!formations.empty(), "there is no formation to simulate");
  CFID_THROW_UNLESS(options.trials >= 1 && options.trials <= kMaxTrials,
                    "trials must be in [1, " + std::to_string(kMaxTrials) + "] (got " +
                        std::to_string(options.trials) + ")");
  CFID_THROW_UNLESS(std::isfinite(options.max_normal_force) && options.min_normal_force > 0 &&
                        options.min_normal_force <= options.max_normal_force,
                    "the normal force range [min, max] must satisfy 0 < min <= max < infinity (got [" +
                        Number(options.min_normal_force) + ", " + Number(options.max_normal_force) + "])");
  CFID_THROW_UNLESS(options.max_friction_use >= 0 && options.max_friction_use <= 1,
                    "the max friction use must be in [0, 1] (got " + Number(options.max_friction_use) + ")");
  CFID_THROW_UNLESS(!options.load_sharing.empty(), "there is no way to share the load");
  for (const LoadSharing& way : options.load_sharing) {
    CFID_THROW_UNLESS(way.kind == LoadSharing::Kind::kDominant ||
                          (way.concentration > 0 && way.concentration <= kMaxConcentration),
                      "a Dirichlet concentration must be in (0, " + Number(kMaxConcentration) +
                          "] (got " + Number(way.concentration) + ")");
  }
  for (std::size_t i : options.formations) {
    CFID_THROW_UNLESS(i < formations.size(), "formation index " + std::to_string(i) +
                                                 " is out of range (there are " +
                                                 std::to_string(formations.size()) + ")");
  }
}

// Reading `trial` of `formation`, whose contacts exert `w` on W: the external wrench g = -w
// (eq. 13) plus one draw of the sensor's error, both in the sensor frame.
// @throws cfid::Error if either lies beyond what Identify accepts.
SimulatedReading Observe(std::size_t trial, std::size_t formation, const Wrench& w,
                         const SensorModel& sensor, const ForceTransform& T_f,
                         internal::RandomStream& random) {
  const Wrench g_C = -w;
  const Wrench noisy_C = g_C + internal::DrawSensorError(sensor, T_f, random);
  for (const Wrench* x : {&g_C, &noisy_C}) {
    const bool in_range = x->allFinite() && (x->cwiseAbs().array() <=
                                             kMaxReadingBoxes * sensor.box.half_widths().array()).all();
    CFID_THROW_UNLESS(in_range, "trial " + std::to_string(trial) +
                                    ": the wrench is beyond the readings cfid identifies (more than " +
                                    Number(kMaxReadingBoxes) +
                                    " error-box half widths): lower the max normal force");
  }
  return SimulatedReading{formation, sensor.frame.ToSensor(g_C), sensor.frame.ToSensor(noisy_C)};
}

// ---------------------------------------------------------------------------------------------
// Trajectories.

// The bounds of a trajectory's load walks.
struct LoadRange {
  double log_min_force;
  double log_max_force;
  double max_friction_use;
};

// The load on a formation's contacts during a dwell.
struct Load {
  double log_force;  // of the total normal force
  std::vector<double> shares;  // of the total normal force, summing to 1
  std::vector<double> use;     // friction use per contact
  std::vector<double> angle;   // per contact, in [0, 2π): the direction around its pyramid
  std::vector<Eigen::Matrix3Xd> edges;  // per contact, its pyramid (fixed for the dwell)
};

// `x` folded into [lo, hi] by reflection at both ends; lo when the interval is a point.
double Reflect(double x, double lo, double hi) {
  const double width = hi - lo;
  if (!(width > 0)) return lo;
  double y = std::fmod(x - lo, 2 * width);
  if (y < 0) y += 2 * width;
  return lo + (y <= width ? y : 2 * width - y);
}

// `shares` (summing to 1) lifted by the least uniform offset that brings the smallest to the
// floor: a contact that carries nothing has broken, which would make another formation.
void LiftShares(std::vector<double>& shares) {
  const double n = static_cast<double>(shares.size());
  const double least = kMinEvenShare / n;
  const double smallest = *std::min_element(shares.begin(), shares.end());
  if (smallest >= least) return;
  const double offset = (least - smallest) / (1 - n * least);
  for (double& s : shares) s = (s + offset) / (1 + n * offset);
}

// A fresh load for `contacts`, drawn as Simulate draws one: the total normal force log-uniform in
// the range, the shares by one of the ways of `sharing`, the friction use uniform and the
// direction uniform.
Load DrawLoad(const std::vector<Contact>& contacts, const std::vector<LoadSharing>& sharing,
              const LoadRange& range, internal::RandomStream& random) {
  Load load;
  load.log_force = random.Uniform(range.log_min_force, range.log_max_force);
  load.shares = DrawShares(contacts.size(), sharing, random);
  LiftShares(load.shares);
  for (const Contact& c : contacts) {
    load.use.push_back(random.Uniform(0.0, range.max_friction_use));
    load.angle.push_back(random.Uniform(0.0, 2 * kPi));
    load.edges.push_back(FrictionPyramidEdges(c));
  }
  return load;
}

// One step of the load's walks, each uniform in [-step, step]: the log force and the friction
// uses reflected at their bounds, the log shares renormalised and lifted, the angles wrapped.
void StepLoad(const LoadRange& range, Load& load, internal::RandomStream& random) {
  load.log_force = Reflect(load.log_force + kLogForceStep * random.UniformSymmetric(),
                           range.log_min_force, range.log_max_force);
  double sum = 0;
  for (std::size_t j = 0; j < load.shares.size(); ++j) {
    sum += load.shares[j] *= std::exp(kLogShareStep * random.UniformSymmetric());
    load.use[j] = Reflect(load.use[j] + kFrictionUseStep * random.UniformSymmetric(), 0.0,
                          range.max_friction_use);
    double angle = std::fmod(load.angle[j] + kDirectionStep * random.UniformSymmetric(), 2 * kPi);
    if (angle < 0) angle += 2 * kPi;
    load.angle[j] = angle < 2 * kPi ? angle : 0.0;  // -1e-300 + 2π rounds to 2π
  }
  for (double& s : load.shares) s /= sum;
  LiftShares(load.shares);
}

// The wrench that `load` makes `contacts` exert on W.
Wrench LoadWrench(const std::vector<Contact>& contacts, const Load& load) {
  const double normal_force = std::exp(load.log_force);
  Wrench w = Wrench::Zero();
  for (std::size_t j = 0; j < contacts.size(); ++j) {
    AddForce(contacts[j].point,
             normal_force * load.shares[j] *
                 PyramidForceAt(contacts[j].normal, load.edges[j], load.use[j], load.angle[j]),
             w);
  }
  return w;
}

// A dwell's length in readings: uniform in [mean/2, 3 mean/2], rounded, at least 1, at most
// `longest` (the trajectory's length: a longer dwell would not end in it).
std::size_t DrawDwell(double mean, double longest, internal::RandomStream& random) {
  const double length = std::max(1.0, std::round(random.Uniform(0.5 * mean, 1.5 * mean)));
  return static_cast<std::size_t>(std::min(length, longest));
}

// The formation after `current`: a neighbour the walk may visit, drawn uniformly, except for a
// share kTrajectoryJumpShare of the changes (and always without such a neighbour): any other of
// the formations it may visit (`visited`, ascending); else `current`, the only one.
std::size_t NextFormation(std::size_t current, const NeighbourGraph& neighbours,
                          const std::vector<std::size_t>& visited, const std::vector<bool>& may_visit,
                          internal::RandomStream& random) {
  std::vector<std::size_t> candidates;
  for (const std::uint32_t j : neighbours.neighbours(current)) {
    if (may_visit[j]) candidates.push_back(j);
  }
  const bool jump = random.Uniform() < kTrajectoryJumpShare;
  if (!candidates.empty() && !jump) return candidates[random.Index(candidates.size())];
  if (visited.size() == 1) return current;
  // One of the others, skipping `current` without listing them (there may be many).
  const std::size_t k = random.Index(visited.size() - 1);
  const std::size_t at = static_cast<std::size_t>(
      std::lower_bound(visited.begin(), visited.end(), current) - visited.begin());
  return visited[k < at ? k : k + 1];
}

}  // namespace

std::vector<LoadSharing> ParseLoadSharing(const std::string& spec) {
  std::vector<LoadSharing> ways;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = std::min(spec.find(',', start), spec.size());
    const std::string part = spec.substr(start, end - start);
    const std::string prefix = "dirichlet:";
    if (part == "dominant") {
      ways.push_back(LoadSharing{LoadSharing::Kind::kDominant, 1});
    } else if (part.compare(0, prefix.size(), prefix) == 0) {
      const std::string number = part.substr(prefix.size());
      char* stop = nullptr;
      const double alpha = number.empty() ? 0.0 : std::strtod(number.c_str(), &stop);
      CFID_THROW_UNLESS(!number.empty() && *stop == '\0' && alpha > 0 && alpha <= kMaxConcentration,
                        "load sharing '" + part + "': the concentration after 'dirichlet:' must be a "
                        "number in (0, " + Number(kMaxConcentration) + "]");
      ways.push_back(LoadSharing{LoadSharing::Kind::kDirichlet, alpha});
    } else {
      throw Error("load sharing '" + part + "' is not 'dominant' or 'dirichlet:A' (in '" + spec + "')");
    }
    if (end == spec.size()) return ways;
    start = end + 1;
  }
}

std::string to_string(const std::vector<LoadSharing>& sharing) {
  std::string out;
  for (const LoadSharing& way : sharing) {
    if (!out.empty()) out += ',';
    out += way.kind == LoadSharing::Kind::kDominant ? "dominant" : "dirichlet:" + Number(way.concentration);
  }
  return out;
}

std::string TruthNameProblem(const std::string& name) {
  if (name.find_first_of(",\"\r\n") != std::string::npos) {
    return "cannot be written to truth.csv: it holds a comma, quote or line break";
  }
  if (name.find_first_of(" \t") == 0 || name.find_last_of(" \t") + 1 == name.size()) {
    return "'" + name + "' cannot be written to truth.csv: it starts or ends with a blank";
  }
  return "";
}

std::vector<SimulatedReading> Simulate(const std::vector<ContactFormation>& formations,
                                       const SensorModel& sensor, const SimulationOptions& options) {
  CheckOptions(formations, options);
  const ForceTransform T_f = sensor.frame.force_transform();
  const double log_min = std::log(options.min_normal_force);
  const double log_max = std::log(options.max_normal_force);
  std::vector<SimulatedReading> readings(static_cast<std::size_t>(options.trials));
  for (std::size_t trial = 0; trial < readings.size(); ++trial) {
    // A stream apart from the Monte Carlo set's ReadingSeed(seed, index), so that simulating and
    // identifying with the same seed do not reuse random numbers.
    internal::RandomStream random(ReadingSeed(options.seed, trial) ^ kSimulationStream);
    const std::size_t formation = options.formations.empty()
                                      ? random.Index(formations.size())
                                      : options.formations[random.Index(options.formations.size())];
    const std::vector<Contact>& contacts = formations[formation].contacts();
    const double normal_force = std::exp(random.Uniform(log_min, log_max));
    const std::vector<double> shares = DrawShares(contacts.size(), options.load_sharing, random);
    Wrench w = Wrench::Zero();  // what E exerts on W
    for (std::size_t j = 0; j < contacts.size(); ++j) {
      AddForce(contacts[j].point,
               normal_force * shares[j] * DrawDirection(contacts[j], options.max_friction_use, random), w);
    }
    readings[trial] = Observe(trial, formation, w, sensor, T_f, random);
  }
  return readings;
}

std::vector<SimulatedReading> SimulateTrajectory(const std::vector<ContactFormation>& formations,
                                                 const NeighbourGraph& neighbours,
                                                 const SensorModel& sensor,
                                                 const TrajectoryOptions& options) {
  const SimulationOptions& o = options.simulation;
  CheckOptions(formations, o);
  CFID_THROW_UNLESS(neighbours.size() == formations.size(),
                    "the neighbour graph is over " + std::to_string(neighbours.size()) +
                        " formations, not the " + std::to_string(formations.size()) + " simulated");
  CFID_THROW_UNLESS(std::isfinite(options.mean_dwell) && options.mean_dwell >= 1,
                    "the mean dwell must be a finite number >= 1 (got " + Number(options.mean_dwell) + ")");
  std::vector<std::size_t> visited = o.formations;  // the formations the walk may visit, ascending
  if (visited.empty()) {
    visited.resize(formations.size());
    std::iota(visited.begin(), visited.end(), 0);
  }
  std::sort(visited.begin(), visited.end());
  visited.erase(std::unique(visited.begin(), visited.end()), visited.end());
  std::vector<bool> may_visit(formations.size(), false);
  for (std::size_t i : visited) may_visit[i] = true;

  const LoadRange range{std::log(o.min_normal_force), std::log(o.max_normal_force),
                        o.max_friction_use};
  const ForceTransform T_f = sensor.frame.force_transform();
  const double readings_count = static_cast<double>(o.trials);
  // The walk and the noise draw from streams of their own, so that the walk does not depend on
  // how many numbers the sensor's noise model takes.
  internal::RandomStream walk(ReadingSeed(o.seed, 0) ^ kTrajectoryStream);
  internal::RandomStream noise(ReadingSeed(o.seed, 0) ^ kTrajectoryNoiseStream);
  std::size_t current = visited[walk.Index(visited.size())];
  Load load = DrawLoad(formations[current].contacts(), o.load_sharing, range, walk);
  std::size_t remaining = DrawDwell(options.mean_dwell, readings_count, walk);
  std::vector<SimulatedReading> readings(static_cast<std::size_t>(o.trials));
  for (std::size_t k = 0; k < readings.size(); ++k) {
    if (remaining == 0) {
      const std::size_t next = NextFormation(current, neighbours, visited, may_visit, walk);
      remaining = DrawDwell(options.mean_dwell, readings_count, walk);
      if (next != current) {
        // The contacts differ: the old load means nothing for the new ones.
        current = next;
        load = DrawLoad(formations[current].contacts(), o.load_sharing, range, walk);
      } else {
        StepLoad(range, load, walk);
      }
    } else if (k > 0) {
      StepLoad(range, load, walk);
    }
    --remaining;
    readings[k] = Observe(k, current, LoadWrench(formations[current].contacts(), load), sensor, T_f, noise);
  }
  return readings;
}

void SaveSimulation(const std::string& dir, const std::vector<ContactFormation>& formations,
                    const std::vector<SimulatedReading>& readings) {
  for (const ContactFormation& f : formations) {
    const std::string problem = TruthNameProblem(f.name());
    CFID_THROW_UNLESS(problem.empty(), "formation name " + problem);
  }
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  CFID_THROW_UNLESS(!error, dir + ": cannot create the output folder (" + error.message() + ")");
  std::string readings_csv = std::string(internal::kWrenchHeader) + "\n";
  std::string truth_csv = std::string("index,name,") + internal::kWrenchHeader + "\n";
  auto append = [](std::string& out, const Wrench& w) {
    for (int i = 0; i < 6; ++i) {
      if (i > 0) out += ',';
      out += internal::FormatNumber(w[i]);
    }
    out += '\n';
  };
  for (std::size_t k = 0; k < readings.size(); ++k) {
    CFID_THROW_UNLESS(readings[k].formation < formations.size(),
                      "reading " + std::to_string(k) + ": formation index " +
                          std::to_string(readings[k].formation) + " is out of range");
    append(readings_csv, readings[k].reading_S);
    truth_csv += std::to_string(k) + "," + formations[readings[k].formation].name() + ",";
    append(truth_csv, readings[k].noise_free_S);
  }
  const std::filesystem::path folder(dir);
  internal::WriteFilesAtomically({{(folder / "readings.csv").string(), readings_csv, "readings file"},
                                  {(folder / "truth.csv").string(), truth_csv, "truth file"}});
}

std::vector<TruthRecord> LoadTruthCsv(const std::string& path) {
  std::ifstream file = internal::OpenCsvFile(path);
  return internal::ReadTruthCsv(file, path);
}

std::vector<TruthRecord> internal::ReadTruthCsv(std::istream& in, const std::string& source) {
  const std::string expected = std::string("index,name[,") + internal::kWrenchHeader + "]";
  const internal::CsvTable table = internal::ReadCsv(in, source, expected);
  const std::size_t index = table.Column("index", true, expected);
  const std::size_t name = table.Column("name", true, expected);
  const std::array<std::size_t, 6> wrench = internal::WrenchColumns(table, false);
  const bool has_wrench = wrench[0] < table.header.size();
  std::vector<TruthRecord> truth;
  truth.reserve(table.rows.size());
  for (const internal::CsvTable::Row& row : table.rows) {
    const std::string expected_index = std::to_string(truth.size());
    CFID_THROW_UNLESS(row.fields[index] == expected_index,
                      table.Where(row) + "index must be " + expected_index + " (got \"" +
                          row.fields[index] + "\"): records are numbered 0, 1, 2, ... in order");
    CFID_THROW_UNLESS(!row.fields[name].empty(), table.Where(row) + "name is empty");
    TruthRecord record{row.fields[name], std::nullopt};
    if (has_wrench) record.noise_free_S = internal::ParseWrenchColumns(table, row, wrench);
    truth.push_back(std::move(record));
  }
  return truth;
}

}  // namespace cfid
