#include "cfid/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <system_error>

#include "cfid/error.hpp"
#include "cfid/identify.hpp"
#include "cfid/monte_carlo.hpp"
#include "csv.hpp"
#include "file_io.hpp"
#include "random.hpp"
#include "sensor_error.hpp"

namespace cfid {
namespace {

constexpr int kMaxTrials = 100'000'000;
constexpr std::uint64_t kSimulationStream = 0x53494d554c415445ULL;  // "SIMULATE"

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
  const std::string expected = std::string("index,name[,") + internal::kWrenchHeader + "]";
  const internal::CsvTable table = internal::ReadCsv(path, expected);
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
