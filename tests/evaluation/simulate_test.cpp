// The simulator (simulate.hpp): readings drawn by seed, trial by trial; noise-free wrenches that
// the true formation's contacts can exert; the force range, sharing and friction as documented;
// the sensor's noise statistics; trajectories (switches to neighbours, dwell lengths, smooth
// drift); and the readings.csv / truth.csv files.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/evaluation/simulate.hpp"
#include "cfid/io/hypotheses.hpp"
#include "cfid/io/readings.hpp"
#include "cfid/io/scene.hpp"
#include "cfid/io/sensor.hpp"
#include "cfid/offline/hypothesize.hpp"
#include "cfid/offline/library.hpp"
#include "cfid/offline/neighbours.hpp"
#include "support/evaluation_sets.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::kPegDir;
using testing::kPlateDir;
using testing::PegHypotheses;
using testing::PegLibrary;
using testing::PlateHypotheses;
using testing::PlateLibrary;
using testing::ListDir;
using testing::TestDir;
using testing::TestPath;
using testing::ThrowsErrorWith;
using testing::WriteTestFile;

SimulationOptions Trials(int trials, std::uint64_t seed = 0) {
  SimulationOptions options;
  options.trials = trials;
  options.seed = seed;
  return options;
}

// Whether the two doubles have the same bits (so 0.0 and -0.0 differ, and NaN equals itself).
bool SameBits(double a, double b) {
  std::uint64_t x, y;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;
}

::testing::AssertionResult SameBits(const Wrench& a, const Wrench& b) {
  for (int i = 0; i < 6; ++i) {
    if (!SameBits(a[i], b[i])) {
      return ::testing::AssertionFailure()
             << "component " << i << " differs: " << a[i] << " vs " << b[i];
    }
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult SameReading(const SimulatedReading& a, const SimulatedReading& b) {
  if (a.formation != b.formation) {
    return ::testing::AssertionFailure() << "formation " << a.formation << " vs " << b.formation;
  }
  if (auto r = SameBits(a.noise_free_S, b.noise_free_S); !r) return r << " (noise-free)";
  if (auto r = SameBits(a.reading_S, b.reading_S); !r) return r << " (reading)";
  return ::testing::AssertionSuccess();
}

// ---------------------------------------------------------------------------------------------
// Seeds.

TEST(SimulateTest, SameSeedGivesIdenticalReadings) {
  const SensorModel sensor = LoadSensorModel(kPegDir + "/sensor-gaussian.json");
  const std::vector<SimulatedReading> a = Simulate(PegHypotheses(), sensor, Trials(200, 17));
  const std::vector<SimulatedReading> b = Simulate(PegHypotheses(), sensor, Trials(200, 17));
  ASSERT_EQ(a.size(), 200u);
  ASSERT_EQ(b.size(), 200u);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(SameReading(a[k], b[k])) << k;
}

TEST(SimulateTest, TrialDoesNotDependOnTheNumberOfTrials) {
  for (const char* file : {"/sensor-uniform.json", "/sensor-gaussian.json"}) {
    SCOPED_TRACE(file);
    const SensorModel sensor = LoadSensorModel(kPlateDir + file);
    const std::vector<SimulatedReading> few = Simulate(PlateHypotheses(), sensor, Trials(10, 5));
    const std::vector<SimulatedReading> many = Simulate(PlateHypotheses(), sensor, Trials(100, 5));
    ASSERT_EQ(few.size(), 10u);
    ASSERT_EQ(many.size(), 100u);
    for (std::size_t k = 0; k < few.size(); ++k) EXPECT_TRUE(SameReading(few[k], many[k])) << k;
  }
}

TEST(SimulateTest, DifferentSeedsGiveDifferentReadings) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  const std::vector<SimulatedReading> a = Simulate(PlateHypotheses(), sensor, Trials(100, 1));
  const std::vector<SimulatedReading> b = Simulate(PlateHypotheses(), sensor, Trials(100, 2));
  int same_formation = 0, same_reading = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    same_formation += a[k].formation == b[k].formation;
    same_reading += a[k].reading_S == b[k].reading_S;
  }
  EXPECT_EQ(same_reading, 0);
  // Nine formations: about 11 of 100 agree by chance.
  EXPECT_LT(same_formation, 35);
  // And within one seed, trials differ from each other.
  EXPECT_NE(a[0].reading_S, a[1].reading_S);
}

// ---------------------------------------------------------------------------------------------
// The noise-free wrench.

// Every noise-free wrench is one the true formation can balance: -g_C lies in its cone.
void ExpectNoiseFreeWrenchesInTheirCones(const Library& library, const SensorModel& sensor,
                                         const SimulationOptions& options) {
  std::vector<ContactFormation> formations;
  for (const CompiledFormation& f : library.formations()) formations.push_back(f.formation);
  const std::vector<SimulatedReading> readings = Simulate(formations, sensor, options);
  std::vector<int> seen(formations.size(), 0);
  for (std::size_t k = 0; k < readings.size(); ++k) {
    const SimulatedReading& r = readings[k];
    ASSERT_LT(r.formation, formations.size());
    ++seen[r.formation];
    const Wrench w = -sensor.frame.ToC(r.noise_free_S);
    const FaceForm& face = library.formations()[r.formation].face;
    EXPECT_LE(face.Violation(w), 1e-9 * w.norm())
        << "trial " << k << ", " << formations[r.formation].name() << ", w = " << w.transpose();
  }
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_GT(seen[i], 0) << formations[i].name() << " was never drawn";
  }
}

TEST(SimulateTest, NoiseFreeContactWrenchLiesInTheTrueFormationsCone) {
  ExpectNoiseFreeWrenchesInTheirCones(PlateLibrary(),
                                      LoadSensorModel(kPlateDir + "/sensor-uniform.json"),
                                      Trials(900, 3));
  // A rotated, translated sensor, and contacts of types A and B on several faces.
  ExpectNoiseFreeWrenchesInTheirCones(PegLibrary(),
                                      LoadSensorModel(kPegDir + "/sensor-gaussian.json"),
                                      Trials(900, 4));
}

TEST(SimulateTest, FullFrictionUseStaysInTheCone) {
  SimulationOptions options = Trials(500, 8);
  options.max_friction_use = 1;  // on the pyramid's boundary at most
  ExpectNoiseFreeWrenchesInTheirCones(PegLibrary(),
                                      LoadSensorModel(kPegDir + "/sensor-uniform.json"), options);
}

TEST(SimulateTest, PlateNormalForceIsLogUniformInTheRange) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  SimulationOptions options = Trials(4000, 11);
  options.min_normal_force = 2;
  options.max_normal_force = 200;
  const std::vector<SimulatedReading> readings = Simulate(PlateHypotheses(), sensor, options);
  const double geometric_mean = std::sqrt(options.min_normal_force * options.max_normal_force);
  double lowest = std::numeric_limits<double>::infinity(), highest = 0;
  int below_geometric_mean = 0;
  for (const SimulatedReading& r : readings) {
    // All normals are +z: the contact wrench's fz is the total normal force.
    const double fz = -sensor.frame.ToC(r.noise_free_S)[2];
    EXPECT_GE(fz, options.min_normal_force * (1 - 1e-6));
    EXPECT_LE(fz, options.max_normal_force * (1 + 1e-6));
    lowest = std::min(lowest, fz);
    highest = std::max(highest, fz);
    below_geometric_mean += fz < geometric_mean;
  }
  // The range is covered to both ends...
  EXPECT_LT(lowest, 1.05 * options.min_normal_force);
  EXPECT_GT(highest, 0.95 * options.max_normal_force);
  // ... log-uniformly: half the draws below the geometric mean (a uniform draw would put 9%
  // there). 4000 draws: the standard deviation of the share is 0.8%.
  EXPECT_NEAR(below_geometric_mean / 4000.0, 0.5, 0.04);
}

TEST(SimulateTest, EqualForceBoundsGiveThatNormalForce) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  SimulationOptions options = Trials(200, 12);
  options.min_normal_force = options.max_normal_force = 7.25;
  for (const SimulatedReading& r : Simulate(PlateHypotheses(), sensor, options)) {
    EXPECT_NEAR(-sensor.frame.ToC(r.noise_free_S)[2], 7.25, 1e-9 * 7.25);
  }
}

TEST(SimulateTest, FormationsAreDrawnUniformly) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  const std::vector<SimulatedReading> readings = Simulate(PlateHypotheses(), sensor, Trials(9000, 13));
  std::vector<int> count(PlateHypotheses().size(), 0);
  for (const SimulatedReading& r : readings) ++count[r.formation];
  for (std::size_t i = 0; i < count.size(); ++i) {
    // 1000 expected, standard deviation 30.
    EXPECT_NEAR(count[i], 1000, 150) << PlateHypotheses()[i].name();
  }
}

TEST(SimulateTest, FrictionUseIsBoundedAndZeroMeansAlongTheNormal) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  const double mu = 0.3;  // every plate contact
  {
    SimulationOptions options = Trials(500, 14);
    options.max_friction_use = 0;
    for (const SimulatedReading& r : Simulate(PlateHypotheses(), sensor, options)) {
      const Wrench w = -sensor.frame.ToC(r.noise_free_S);
      EXPECT_LE(std::hypot(w[0], w[1]), 1e-12 * w[2]) << w.transpose();
      EXPECT_EQ(w[5], 0.0) << "no tangential force, no torsion about z";
    }
  }
  SimulationOptions options = Trials(2000, 15);
  options.max_friction_use = 0.5;
  double largest_ratio = 0;
  for (const SimulatedReading& r : Simulate(PlateHypotheses(), sensor, options)) {
    const Wrench w = -sensor.frame.ToC(r.noise_free_S);
    const double ratio = std::hypot(w[0], w[1]) / w[2];
    // The sum of the contacts' tangential forces is at most the sum of their bounds.
    EXPECT_LE(ratio, 0.5 * mu * (1 + 1e-6));
    largest_ratio = std::max(largest_ratio, ratio);
  }
  EXPECT_GT(largest_ratio, 0.4 * mu) << "the friction use never came near its maximum";
}

// The share of the first contact in the normal force of an edge-face reading of the plate (two
// contacts on a line of constant x or y on the face z = -5, where the centre of pressure gives
// both shares exactly), or nullopt for another formation.
std::optional<double> EdgeFaceShare(const SensorModel& sensor, const SimulatedReading& r) {
  const ContactFormation& f = PlateHypotheses()[r.formation];
  if (f.contacts().size() != 2) return std::nullopt;
  const Vector3 a = f.contacts()[0].point, b = f.contacts()[1].point;
  const Wrench w = -sensor.frame.ToC(r.noise_free_S);
  // m = sum r_j x f_j with r_z = -5: x_cop = (-5 fx - my) / fz, y_cop = (mx - 5 fy) / fz.
  const double x_cop = (-5 * w[0] - w[4]) / w[2];
  const double y_cop = (w[3] - 5 * w[1]) / w[2];
  const bool along_y = a.x() == b.x();
  EXPECT_NEAR(along_y ? x_cop : y_cop, along_y ? a.x() : a.y(), 1e-9) << f.name();
  const double share = along_y ? (y_cop - b.y()) / (a.y() - b.y()) : (x_cop - b.x()) / (a.x() - b.x());
  EXPECT_GE(share, -1e-9) << f.name();
  EXPECT_LE(share, 1 + 1e-9) << f.name();
  return share;
}

TEST(SimulateTest, OneContactCarriesNearlyAllTheForceInAboutAThirdOfTwoContactTrials) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  const std::vector<SimulatedReading> readings = Simulate(PlateHypotheses(), sensor, Trials(6000, 16));
  int two_contact = 0, dominated = 0, even = 0;
  for (const SimulatedReading& r : readings) {
    const std::optional<double> share = EdgeFaceShare(sensor, r);
    if (!share.has_value()) continue;
    ++two_contact;
    const double larger = std::max(*share, 1 - *share);
    dominated += larger >= 0.95;
    even += larger <= 0.6;
  }
  ASSERT_GT(two_contact, 2000);
  // Mode "nearly all on one" (a third) plus the uniform mode's tail (a tenth of a third): 37%.
  EXPECT_GT(dominated, 0.2 * two_contact);
  EXPECT_LT(dominated, 0.55 * two_contact);
  // Near-even and uniform sharing: about 22% within 0.4..0.6.
  EXPECT_GT(even, 0.1 * two_contact);
}

// Other ways to share the load: a two-contact Dirichlet(α) share is Beta(α, α), of mean 1/2 and
// variance 1 / (4 (2α + 1)); `dominant` alone always gives one contact at least 95%.
TEST(SimulateTest, LoadSharingDrawsTheDirichletAndDominantShares) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  for (double alpha : {0.3, 1.0, 2.5, 4.0}) {
    SCOPED_TRACE(alpha);
    SimulationOptions options = Trials(8000, 21);
    options.load_sharing = {LoadSharing{LoadSharing::Kind::kDirichlet, alpha}};
    double sum = 0, squares = 0;
    int n = 0;
    for (const SimulatedReading& r : Simulate(PlateHypotheses(), sensor, options)) {
      const std::optional<double> share = EdgeFaceShare(sensor, r);
      if (!share.has_value()) continue;
      ++n;
      sum += *share;
      squares += *share * *share;
    }
    ASSERT_GT(n, 3000);
    const double mean = sum / n;
    const double variance = squares / n - mean * mean;
    const double expected = 1 / (4 * (2 * alpha + 1));
    EXPECT_NEAR(mean, 0.5, 0.03);
    EXPECT_NEAR(variance, expected, 0.1 * expected);
  }
  SimulationOptions dominant = Trials(3000, 22);
  dominant.load_sharing = ParseLoadSharing("dominant");
  for (const SimulatedReading& r : Simulate(PlateHypotheses(), sensor, dominant)) {
    const std::optional<double> share = EdgeFaceShare(sensor, r);
    if (share.has_value()) {
      EXPECT_GE(std::max(*share, 1 - *share), 0.95 - 1e-9);
    }
  }
}

TEST(SimulateTest, LoadSharingSpecsReadBackAndBadOnesAreRefused) {
  for (const std::string spec : {"dominant", "dirichlet:0.3", "dominant,dirichlet:1,dirichlet:4",
                                 "dirichlet:1000"}) {
    EXPECT_EQ(to_string(ParseLoadSharing(spec)), spec);
  }
  const std::vector<LoadSharing> ways = ParseLoadSharing("dominant,dirichlet:0.25");
  ASSERT_EQ(ways.size(), 2u);
  EXPECT_EQ(ways[0].kind, LoadSharing::Kind::kDominant);
  EXPECT_EQ(ways[1].kind, LoadSharing::Kind::kDirichlet);
  EXPECT_EQ(ways[1].concentration, 0.25);
  EXPECT_EQ(to_string(SimulationOptions().load_sharing), "dominant,dirichlet:1,dirichlet:4");
  for (const std::string bad : {"", "dirichlet", "dirichlet:", "dirichlet:0", "dirichlet:-1",
                                "dirichlet:1001", "dirichlet:1x", "dirichlet:nan", "uniform",
                                "dominant,", ",dominant"}) {
    EXPECT_TRUE(ThrowsErrorWith([&] { (void)ParseLoadSharing(bad); }, {"load sharing"})) << bad;
  }
  SimulationOptions none = Trials(5);
  none.load_sharing.clear();
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)Simulate(PlateHypotheses(), LoadSensorModel(kPlateDir + "/sensor-uniform.json"), none); },
      {"no way to share"}));
}

TEST(SimulateTest, FormationsOptionDrawsOnlyThose) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  SimulationOptions options = Trials(300, 23);
  options.formations = {2, 7};
  std::map<std::size_t, int> count;
  for (const SimulatedReading& r : Simulate(PlateHypotheses(), sensor, options)) ++count[r.formation];
  ASSERT_EQ(count.size(), 2u);
  EXPECT_GT(count[2], 100);
  EXPECT_GT(count[7], 100);
  options.formations = {9};
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Simulate(PlateHypotheses(), sensor, options); },
                              {"formation index 9", "out of range"}));
}

// ---------------------------------------------------------------------------------------------
// Noise.

TEST(SimulateTest, UniformNoiseStaysInTheErrorBox) {
  for (const std::string& dir : {kPlateDir, kPegDir}) {
    SCOPED_TRACE(dir);
    const SensorModel sensor = LoadSensorModel(dir + "/sensor-uniform.json");
    const std::vector<ContactFormation>& formations = dir == kPlateDir ? PlateHypotheses() : PegHypotheses();
    const int n = 20000;
    const std::vector<SimulatedReading> readings = Simulate(formations, sensor, Trials(n, 21));
    const Wrench& half_widths = sensor.box.half_widths();
    Wrench largest = Wrench::Zero(), sum_sq_S = Wrench::Zero();
    for (const SimulatedReading& r : readings) {
      const Wrench error_C = sensor.frame.ToC(r.reading_S) - sensor.frame.ToC(r.noise_free_S);
      const Wrench error_S = r.reading_S - r.noise_free_S;
      for (int i = 0; i < 6; ++i) {
        const double slack = 1e-9 * (half_widths[i] + std::abs(sensor.frame.ToC(r.noise_free_S)[i]));
        ASSERT_LE(std::abs(error_C[i]), half_widths[i] + slack) << "component " << i;
        largest[i] = std::max(largest[i], std::abs(error_C[i]) / half_widths[i]);
        sum_sq_S[i] += error_S[i] * error_S[i];
      }
    }
    for (int i = 0; i < 6; ++i) {
      // In the sensor frame every component is uniform on [-b, b]: standard deviation b/sqrt(3).
      const double b = (*sensor.bounds_S)[i];
      EXPECT_NEAR(std::sqrt(sum_sq_S[i] / n), b / std::sqrt(3.0), 0.03 * b / std::sqrt(3.0)) << i;
    }
    if (dir == kPlateDir) {
      // S = C: the noise fills the box.
      for (int i = 0; i < 6; ++i) EXPECT_GT(largest[i], 0.99) << i;
    }
  }
}

TEST(SimulateTest, GaussianNoiseHasTheSensorsSigmaInTheSensorFrame) {
  for (const std::string& dir : {kPlateDir, kPegDir}) {
    SCOPED_TRACE(dir);
    const SensorModel sensor = LoadSensorModel(dir + "/sensor-gaussian.json");
    ASSERT_TRUE(sensor.sigma.has_value());
    const std::vector<ContactFormation>& formations = dir == kPlateDir ? PlateHypotheses() : PegHypotheses();
    const int n = 20000;
    const std::vector<SimulatedReading> readings = Simulate(formations, sensor, Trials(n, 22));
    Wrench sum = Wrench::Zero();
    Eigen::Matrix<double, 6, 6> sum_outer = Eigen::Matrix<double, 6, 6>::Zero();
    int beyond_box = 0;
    for (const SimulatedReading& r : readings) {
      const Wrench e = r.reading_S - r.noise_free_S;
      sum += e;
      sum_outer += e * e.transpose();
      for (int i = 0; i < 6; ++i) beyond_box += std::abs(e[i]) > (*sensor.bounds_S)[i];
    }
    const Wrench mean = sum / n;
    const Eigen::Matrix<double, 6, 6> covariance = sum_outer / n - mean * mean.transpose();
    for (int i = 0; i < 6; ++i) {
      const double sigma = (*sensor.sigma)[i];
      // The sample standard deviation is off by sigma / sqrt(2n) = 0.5% typically.
      EXPECT_NEAR(std::sqrt(covariance(i, i)), sigma, 0.03 * sigma) << i;
      EXPECT_NEAR(mean[i], 0.0, 5 * sigma / std::sqrt(n)) << i;
      for (int j = 0; j < i; ++j) {
        const double correlation = covariance(i, j) / std::sqrt(covariance(i, i) * covariance(j, j));
        EXPECT_LT(std::abs(correlation), 0.05) << i << "," << j;
      }
    }
    // Gaussian, not bounded: the bounds are 3 sigma, passed by 0.27% of the components.
    EXPECT_GT(beyond_box, 6 * n / 1000);
    EXPECT_LT(beyond_box, 6 * n * 6 / 1000);
  }
}

// ---------------------------------------------------------------------------------------------
// Options.

TEST(SimulateTest, RefusesOptionsOutOfRange) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  const auto refused = [&](SimulationOptions options) {
    return ThrowsErrorWith([&] { (void)Simulate(PlateHypotheses(), sensor, options); }, {});
  };
  SimulationOptions o;
  o.trials = 0;
  EXPECT_TRUE(refused(o));
  o.trials = -5;
  EXPECT_TRUE(refused(o));
  o.trials = 100'000'001;
  EXPECT_TRUE(refused(o));
  o = SimulationOptions{};
  o.min_normal_force = 0;
  EXPECT_TRUE(refused(o));
  o.min_normal_force = -1;
  EXPECT_TRUE(refused(o));
  o.min_normal_force = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(refused(o));
  o = SimulationOptions{};
  o.min_normal_force = 60;  // above max 50
  EXPECT_TRUE(refused(o));
  o = SimulationOptions{};
  o.max_normal_force = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(refused(o));
  o = SimulationOptions{};
  o.max_friction_use = 1.5;
  EXPECT_TRUE(refused(o));
  o.max_friction_use = -0.1;
  EXPECT_TRUE(refused(o));
  o.max_friction_use = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(refused(o));
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Simulate({}, sensor, SimulationOptions{}); },
                              {"no formation"}));
  // Forces so large that the wrenches overflow, or leave the range Identify accepts.
  for (const double force : {1e308, 1e11}) {
    o = SimulationOptions{};
    o.min_normal_force = o.max_normal_force = force;
    EXPECT_TRUE(ThrowsErrorWith([&] { (void)Simulate(PlateHypotheses(), sensor, o); },
                                {"trial 0", "max normal force"}))
        << force;
  }
  // The limits themselves are accepted.
  o = SimulationOptions{};
  o.trials = 1;
  o.max_friction_use = 1;
  EXPECT_EQ(Simulate(PlateHypotheses(), sensor, o).size(), 1u);
  o.max_friction_use = 0;
  EXPECT_EQ(Simulate(PlateHypotheses(), sensor, o).size(), 1u);
}

// ---------------------------------------------------------------------------------------------
// Trajectories.

TrajectoryOptions Trajectory(int readings, double mean_dwell, std::uint64_t seed = 0) {
  TrajectoryOptions options;
  options.simulation = Trials(readings, seed);
  options.mean_dwell = mean_dwell;
  return options;
}

// The formations `cfid hypothesize examples/scenes/peg-in-hole.json` generates.
const std::vector<ContactFormation>& GeneratedPegFormations() {
  static const std::vector<ContactFormation> formations = [] {
    std::vector<ContactFormation> f;
    const Scene scene = LoadScene(std::string(CFID_SOURCE_DIR) + "/examples/scenes/peg-in-hole.json");
    for (const GeneratedFormation& g : Hypothesize(scene).formations) f.push_back(g.formation);
    return f;
  }();
  return formations;
}

// A run of readings of one formation: [begin, end).
struct Dwell {
  std::size_t formation, begin, end;
  [[nodiscard]] std::size_t length() const { return end - begin; }
};

// The readings cut where the formation changes (every change is a dwell's end when the walk has
// more than one formation, since it never switches to the same one).
std::vector<Dwell> Dwells(const std::vector<SimulatedReading>& readings) {
  std::vector<Dwell> dwells;
  for (std::size_t k = 0; k < readings.size(); ++k) {
    if (k == 0 || readings[k].formation != readings[k - 1].formation) {
      dwells.push_back({readings[k].formation, k, k});
    }
    dwells.back().end = k + 1;
  }
  return dwells;
}

bool Contains(const std::vector<std::uint32_t>& list, std::size_t i) {
  return std::find(list.begin(), list.end(), i) != list.end();
}

// Every change goes to a neighbour in `graph` that the walk may visit (`allowed`, empty for
// all), but for the jumps: a share kTrajectoryJumpShare of the changes, and every change from a
// formation with no such neighbour, goes to any other allowed formation. Returns the number of
// changes.
std::size_t ExpectChangesToNeighbours(const std::vector<ContactFormation>& formations,
                                      const NeighbourGraph& graph,
                                      const std::vector<SimulatedReading>& readings,
                                      const std::vector<std::size_t>& allowed = {}) {
  const auto may_visit = [&](std::size_t i) {
    return allowed.empty() || std::find(allowed.begin(), allowed.end(), i) != allowed.end();
  };
  const std::vector<Dwell> dwells = Dwells(readings);
  for (const Dwell& d : dwells) EXPECT_TRUE(may_visit(d.formation)) << formations[d.formation].name();
  std::size_t from_connected = 0, jumps = 0;
  for (std::size_t k = 1; k < dwells.size(); ++k) {
    const std::size_t from = dwells[k - 1].formation, to = dwells[k].formation;
    bool has_neighbour = false;
    for (const std::uint32_t j : graph.neighbours(from)) has_neighbour |= may_visit(j);
    from_connected += has_neighbour;
    jumps += has_neighbour && !Contains(graph.neighbours(from), to);
  }
  // A jump lands on a non-neighbour at most a tenth of the time; over hundreds of changes the
  // share stays well within twice that.
  EXPECT_LE(static_cast<double>(jumps), 2 * kTrajectoryJumpShare * static_cast<double>(from_connected) + 3);
  return dwells.size() - 1;
}

TEST(SimulateTrajectoryTest, SameSeedGivesIdenticalReadingsAndFewerArePrefix) {
  const SensorModel sensor = LoadSensorModel(kPegDir + "/sensor-gaussian.json");
  const NeighbourGraph graph = ComputeNeighbours(PegHypotheses());
  const std::vector<SimulatedReading> a = SimulateTrajectory(PegHypotheses(), graph, sensor, Trajectory(3000, 50, 17));
  const std::vector<SimulatedReading> b = SimulateTrajectory(PegHypotheses(), graph, sensor, Trajectory(3000, 50, 17));
  const std::vector<SimulatedReading> few = SimulateTrajectory(PegHypotheses(), graph, sensor, Trajectory(1234, 50, 17));
  ASSERT_EQ(a.size(), 3000u);
  ASSERT_EQ(few.size(), 1234u);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(SameReading(a[k], b[k])) << k;
  for (std::size_t k = 0; k < few.size(); ++k) EXPECT_TRUE(SameReading(a[k], few[k])) << k;
  const std::vector<SimulatedReading> c = SimulateTrajectory(PegHypotheses(), graph, sensor, Trajectory(3000, 50, 18));
  int same = 0;
  for (std::size_t k = 0; k < a.size(); ++k) same += a[k].noise_free_S == c[k].noise_free_S;
  EXPECT_EQ(same, 0);
}

// The walk and the noise have streams of their own: the noise model changes the readings only.
TEST(SimulateTrajectoryTest, NoiseModelDoesNotChangeTheWalk) {
  const SensorModel uniform = LoadSensorModel(kPegDir + "/sensor-uniform.json");
  const SensorModel gaussian = LoadSensorModel(kPegDir + "/sensor-gaussian.json");
  const NeighbourGraph graph = ComputeNeighbours(PegHypotheses());
  const std::vector<SimulatedReading> a = SimulateTrajectory(PegHypotheses(), graph, uniform, Trajectory(2000, 100, 3));
  const std::vector<SimulatedReading> b = SimulateTrajectory(PegHypotheses(), graph, gaussian, Trajectory(2000, 100, 3));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].formation, b[k].formation) << k;
    EXPECT_TRUE(SameBits(a[k].noise_free_S, b[k].noise_free_S)) << k;
    EXPECT_NE(a[k].reading_S, b[k].reading_S) << k;
  }
}

TEST(SimulateTrajectoryTest, EveryChangeGoesToANeighbourOnTheEvaluationSets) {
  for (const std::string& dir : {kPlateDir, kPegDir}) {
    SCOPED_TRACE(dir);
    const std::vector<ContactFormation>& formations = dir == kPlateDir ? PlateHypotheses() : PegHypotheses();
    const SensorModel sensor = LoadSensorModel(dir + "/sensor-uniform.json");
    const NeighbourGraph graph = ComputeNeighbours(formations);
    ASSERT_GT(graph.edge_count(), 0u);
    const std::vector<SimulatedReading> readings =
        SimulateTrajectory(formations, graph, sensor, Trajectory(20000, 20, 5));
    EXPECT_GT(ExpectChangesToNeighbours(formations, graph, readings), 500u);
    if (dir == kPlateDir) {
      // The plate's graph is connected: the walk visits every formation.
      std::vector<int> seen(formations.size(), 0);
      for (const SimulatedReading& r : readings) ++seen[r.formation];
      for (std::size_t i = 0; i < seen.size(); ++i) {
        EXPECT_GT(seen[i], 0) << formations[i].name() << " was never visited";
      }
    }
  }
}

// The peg's walls, corner and tilts have no neighbour: they leave for any formation, and so
// sooner or later for the floor's family, which the walk never leaves.
TEST(SimulateTrajectoryTest, FormationWithoutNeighbourLeavesForAnyOther) {
  const SensorModel sensor = LoadSensorModel(kPegDir + "/sensor-uniform.json");
  const NeighbourGraph graph = ComputeNeighbours(PegHypotheses());
  std::map<std::size_t, int> left_isolated_for;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const std::vector<SimulatedReading> readings =
        SimulateTrajectory(PegHypotheses(), graph, sensor, Trajectory(100, 10, seed));
    const std::vector<Dwell> dwells = Dwells(readings);
    for (std::size_t k = 1; k < dwells.size(); ++k) {
      if (graph.neighbours(dwells[k - 1].formation).empty()) ++left_isolated_for[dwells[k].formation];
    }
  }
  // Half the first formations have no neighbour, each leaves for one of the 9 others.
  EXPECT_EQ(left_isolated_for.size(), PegHypotheses().size());
}

TEST(SimulateTrajectoryTest, EveryChangeGoesToANeighbourOnAGeneratedSet) {
  const std::vector<ContactFormation>& formations = GeneratedPegFormations();
  ASSERT_GT(formations.size(), 50u);
  const NeighbourGraph graph = ComputeNeighbours(formations);
  const SensorModel sensor = LoadSensorModel(kPegDir + "/sensor-uniform.json");
  const std::vector<SimulatedReading> readings =
      SimulateTrajectory(formations, graph, sensor, Trajectory(20000, 10, 6));
  EXPECT_GT(ExpectChangesToNeighbours(formations, graph, readings), 1000u);
}

TEST(SimulateTrajectoryTest, RestrictedWalkStaysAmongTheNamedFormations) {
  const std::vector<ContactFormation>& formations = GeneratedPegFormations();
  const NeighbourGraph graph = ComputeNeighbours(formations);
  const SensorModel sensor = LoadSensorModel(kPegDir + "/sensor-uniform.json");
  // A formation, some of its neighbours and some formations far from it (none of which may
  // have a neighbour among the named ones: they are left for any other).
  std::size_t hub = 0;
  for (std::size_t i = 0; i < formations.size(); ++i) {
    if (graph.neighbours(i).size() > graph.neighbours(hub).size()) hub = i;
  }
  ASSERT_GE(graph.neighbours(hub).size(), 3u);
  TrajectoryOptions options = Trajectory(5000, 10, 7);
  options.simulation.formations = {hub, graph.neighbours(hub)[0], graph.neighbours(hub)[1],
                                   graph.neighbours(hub)[2], formations.size() - 1, 1, 1};
  const std::vector<SimulatedReading> readings = SimulateTrajectory(formations, graph, sensor, options);
  EXPECT_GT(ExpectChangesToNeighbours(formations, graph, readings, options.simulation.formations), 200u);
}

TEST(SimulateTrajectoryTest, SingleFormationStaysAndItsLoadDrifts) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  TrajectoryOptions options = Trajectory(3000, 100, 8);
  options.simulation.formations = {0};
  const std::vector<SimulatedReading> readings =
      SimulateTrajectory(PlateHypotheses(), ComputeNeighbours(PlateHypotheses()), sensor, options);
  for (const SimulatedReading& r : readings) ASSERT_EQ(r.formation, 0u);
  // No fresh load at the end of a dwell: the drift goes on, step by step.
  for (std::size_t k = 1; k < readings.size(); ++k) {
    const double ratio = readings[k].noise_free_S[2] / readings[k - 1].noise_free_S[2];
    EXPECT_LE(std::abs(std::log(ratio)), kLogForceStep * (1 + 1e-9)) << k;
  }
  EXPECT_NE(readings.front().noise_free_S, readings.back().noise_free_S);
}

TEST(SimulateTrajectoryTest, DwellsLastBetweenHalfAndThreeHalvesOfTheMean) {
  const SensorModel sensor = LoadSensorModel(kPegDir + "/sensor-uniform.json");
  const NeighbourGraph graph = ComputeNeighbours(PegHypotheses());
  for (const double mean : {40.0, 8.0}) {
    SCOPED_TRACE(mean);
    const std::vector<SimulatedReading> readings =
        SimulateTrajectory(PegHypotheses(), graph, sensor, Trajectory(40000, mean, 9));
    const std::vector<Dwell> dwells = Dwells(readings);
    ASSERT_GT(dwells.size(), 900u);
    double sum = 0;
    std::size_t shortest = readings.size(), longest = 0;
    for (std::size_t k = 0; k + 1 < dwells.size(); ++k) {
      sum += static_cast<double>(dwells[k].length());
      shortest = std::min(shortest, dwells[k].length());
      longest = std::max(longest, dwells[k].length());
    }
    // Uniform in [D/2, 3D/2], rounded: the ends are reached, nothing beyond them (a geometric
    // dwell of mean 40 would be shorter than 20 readings 40% of the time).
    EXPECT_EQ(shortest, static_cast<std::size_t>(std::round(mean / 2)));
    EXPECT_EQ(longest, static_cast<std::size_t>(std::round(1.5 * mean)));
    EXPECT_LE(dwells.back().length(), longest) << "the last dwell is cut, never longer";
    // The mean of over 900 dwells: standard deviation D / sqrt(12 * 900) < 0.4.
    EXPECT_NEAR(sum / static_cast<double>(dwells.size() - 1), mean, 0.03 * mean);
  }
}

TEST(SimulateTrajectoryTest, UnitMeanDwellChangesFormationEveryReading) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  const std::vector<SimulatedReading> readings = SimulateTrajectory(
      PlateHypotheses(), ComputeNeighbours(PlateHypotheses()), sensor, Trajectory(500, 1, 10));
  for (std::size_t k = 1; k < readings.size(); ++k) EXPECT_NE(readings[k].formation, readings[k - 1].formation) << k;
}

// Within a dwell the load drifts: each step moves the wrench a little, a long dwell a lot.
TEST(SimulateTrajectoryTest, LoadDriftsSmoothlyWithinADwell) {
  for (const std::string& dir : {kPlateDir, kPegDir}) {
    SCOPED_TRACE(dir);
    const SensorModel sensor = LoadSensorModel(dir + "/sensor-uniform.json");
    const std::vector<ContactFormation>& formations = dir == kPlateDir ? PlateHypotheses() : PegHypotheses();
    const std::vector<SimulatedReading> readings = SimulateTrajectory(
        formations, ComputeNeighbours(formations), sensor, Trajectory(40000, 1000, 11));
    const std::vector<Dwell> dwells = Dwells(readings);
    ASSERT_GT(dwells.size(), 30u);
    double largest_step = 0;
    int far = 0;
    for (const Dwell& d : dwells) {
      for (std::size_t k = d.begin + 1; k < d.end; ++k) {
        const Wrench a = sensor.frame.ToC(readings[k - 1].noise_free_S);
        const Wrench b = sensor.frame.ToC(readings[k].noise_free_S);
        largest_step = std::max(largest_step, (b - a).norm() / a.norm());
        if (dir == kPlateDir) {
          // All normals are +z: fz is the total normal force, which moves by at most its step
          // and stays in the range.
          EXPECT_LE(std::abs(std::log(b[2] / a[2])), kLogForceStep * (1 + 1e-9)) << k;
          EXPECT_GE(-b[2], 5 * (1 - 1e-9)) << k;
          EXPECT_LE(-b[2], 50 * (1 + 1e-9)) << k;
        }
      }
      if (d.length() < 500) continue;  // the last one may be short
      const Wrench first = sensor.frame.ToC(readings[d.begin].noise_free_S);
      const Wrench last = sensor.frame.ToC(readings[d.end - 1].noise_free_S);
      far += (last - first).norm() > 0.1 * first.norm();
    }
    EXPECT_LT(largest_step, 0.15);
    EXPECT_GE(far, static_cast<int>(dwells.size()) * 3 / 4) << "of " << dwells.size() << " dwells";
  }
}

TEST(SimulateTrajectoryTest, SharesStayAboveTheFloor) {
  // The plate's edge-face shares are read off the centre of pressure.
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  TrajectoryOptions options = Trajectory(20000, 500, 12);
  options.simulation.load_sharing = ParseLoadSharing("dominant,dirichlet:0.05");
  for (std::size_t i = 0; i < PlateHypotheses().size(); ++i) {
    if (PlateHypotheses()[i].contacts().size() == 2) options.simulation.formations.push_back(i);
  }
  double smallest = 1;
  for (const SimulatedReading& r : SimulateTrajectory(PlateHypotheses(), ComputeNeighbours(PlateHypotheses()),
                                                      sensor, options)) {
    const std::optional<double> share = EdgeFaceShare(sensor, r);
    ASSERT_TRUE(share.has_value());
    smallest = std::min({smallest, *share, 1 - *share});
  }
  const double floor = kMinEvenShare / 2;  // two contacts
  EXPECT_GE(smallest, floor * (1 - 1e-6));
  EXPECT_LT(smallest, 1.01 * floor) << "the dominant draws should press against the floor";
}

TEST(SimulateTrajectoryTest, NoiseFreeContactWrenchLiesInTheTrueFormationsCone) {
  const SensorModel sensor = LoadSensorModel(kPegDir + "/sensor-gaussian.json");
  const Library& library = PegLibrary();
  const NeighbourGraph graph = ComputeNeighbours(PegHypotheses());
  const auto expect_in_cones = [&](const TrajectoryOptions& options) {
    const std::vector<SimulatedReading> readings = SimulateTrajectory(PegHypotheses(), graph, sensor, options);
    for (std::size_t k = 0; k < readings.size(); ++k) {
      const SimulatedReading& r = readings[k];
      const Wrench w = -sensor.frame.ToC(r.noise_free_S);
      ASSERT_LE(library.formations()[r.formation].face.Violation(w), 1e-9 * w.norm())
          << "reading " << k << ", " << PegHypotheses()[r.formation].name();
    }
  };
  for (const double max_use : {0.95, 1.0}) {
    SCOPED_TRACE(max_use);
    // The whole walk, through its changes.
    TrajectoryOptions options = Trajectory(5000, 30, 13);
    options.simulation.max_friction_use = max_use;
    expect_in_cones(options);
    // Every formation, its load drifting through a long dwell.
    for (std::size_t i = 0; i < PegHypotheses().size(); ++i) {
      SCOPED_TRACE(PegHypotheses()[i].name());
      options.simulation.formations = {i};
      expect_in_cones(options);
    }
  }
}

TEST(SimulateTrajectoryTest, RefusesOptionsOutOfRange) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  const NeighbourGraph graph = ComputeNeighbours(PlateHypotheses());
  const auto refused = [&](const TrajectoryOptions& options, std::vector<std::string> parts) {
    return ThrowsErrorWith([&] { (void)SimulateTrajectory(PlateHypotheses(), graph, sensor, options); },
                           std::move(parts));
  };
  for (const double dwell : {0.0, 0.5, -3.0, std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity()}) {
    EXPECT_TRUE(refused(Trajectory(10, dwell), {"mean dwell", ">= 1"})) << dwell;
  }
  EXPECT_TRUE(refused(Trajectory(0, 10), {"trials", "got 0"}));
  TrajectoryOptions o = Trajectory(10, 10);
  o.simulation.max_friction_use = 2;
  EXPECT_TRUE(refused(o, {"friction use"}));
  o = Trajectory(10, 10);
  o.simulation.formations = {9};
  EXPECT_TRUE(refused(o, {"formation index 9"}));
  o = Trajectory(10, 10);
  o.simulation.min_normal_force = o.simulation.max_normal_force = 1e11;
  EXPECT_TRUE(refused(o, {"trial 0", "max normal force"}));
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)SimulateTrajectory(PlateHypotheses(), ComputeNeighbours(PegHypotheses()), sensor, Trajectory(10, 10)); },
      {"neighbour graph", "10", "9"}));
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)SimulateTrajectory({}, NeighbourGraph(), sensor, Trajectory(10, 10)); },
                              {"no formation"}));
  // A dwell far longer than the trajectory is one dwell.
  const std::vector<SimulatedReading> one = SimulateTrajectory(PlateHypotheses(), graph, sensor, Trajectory(100, 1e300));
  EXPECT_EQ(Dwells(one).size(), 1u);
}

// ---------------------------------------------------------------------------------------------
// Files.

TEST(SimulateTest, SavedFilesReadBackExactly) {
  const SensorModel sensor = LoadSensorModel(kPegDir + "/sensor-gaussian.json");
  std::vector<SimulatedReading> readings = Simulate(PegHypotheses(), sensor, Trials(300, 31));
  // Values that a short format would lose: subnormals, huge, negative zero, 0.1.
  readings[0].reading_S << 0.1, -0.0, 4.9e-324, 1.7976931348623157e308, -2.2250738585072014e-308,
      1.0 / 3;
  readings[0].noise_free_S << -0.1, 0.0, 1e-300, -1e300, 123456789.123456789, -1.0 / 7;
  const std::string dir = TestPath("nested/output");  // created with its parent
  SaveSimulation(dir, PegHypotheses(), readings);
  EXPECT_EQ(ListDir(dir), (std::vector<std::string>{"readings.csv", "truth.csv"}))
      << "no temporary file left behind";

  const std::vector<Wrench> loaded = LoadReadingsCsv(dir + "/readings.csv");
  const std::vector<TruthRecord> truth = LoadTruthCsv(dir + "/truth.csv");
  ASSERT_EQ(loaded.size(), readings.size());
  ASSERT_EQ(truth.size(), readings.size());
  for (std::size_t k = 0; k < readings.size(); ++k) {
    EXPECT_TRUE(SameBits(loaded[k], readings[k].reading_S)) << k;
    EXPECT_EQ(truth[k].name, PegHypotheses()[readings[k].formation].name()) << k;
    ASSERT_TRUE(truth[k].noise_free_S.has_value()) << k;
    EXPECT_TRUE(SameBits(*truth[k].noise_free_S, readings[k].noise_free_S)) << k;
  }
  // The headers are the documented ones.
  const std::string truth_text = testing::ReadTestFile(dir + "/truth.csv");
  EXPECT_EQ(truth_text.substr(0, truth_text.find('\n')), "index,name,fx,fy,fz,mx,my,mz");
  const std::string readings_text = testing::ReadTestFile(dir + "/readings.csv");
  EXPECT_EQ(readings_text.substr(0, readings_text.find('\n')), "fx,fy,fz,mx,my,mz");
}

TEST(SimulateTest, SavingAgainReplacesTheFiles) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  const std::string dir = TestPath("out");
  SaveSimulation(dir, PlateHypotheses(), Simulate(PlateHypotheses(), sensor, Trials(50, 1)));
  const std::vector<SimulatedReading> second = Simulate(PlateHypotheses(), sensor, Trials(7, 2));
  SaveSimulation(dir, PlateHypotheses(), second);
  const std::vector<Wrench> loaded = LoadReadingsCsv(dir + "/readings.csv");
  ASSERT_EQ(loaded.size(), 7u);
  EXPECT_TRUE(SameBits(loaded[6], second[6].reading_S));
  EXPECT_EQ(LoadTruthCsv(dir + "/truth.csv").size(), 7u);
}

TEST(SimulateTest, SaveRefusesANameACsvCannotHold) {
  const SensorModel sensor = LoadSensorModel(kPlateDir + "/sensor-uniform.json");
  const std::vector<Contact> contacts = PlateHypotheses().front().contacts();
  // A line break cannot be in a formation's name at all (ContactFormation refuses it).
  for (const std::string name : {"face\nface", "face\rface"}) EXPECT_THROW(ContactFormation(name, contacts), Error);
  for (const std::string name : {"face,face", "face\"face"}) {
    const std::vector<ContactFormation> formations{ContactFormation(name, contacts)};
    const std::vector<SimulatedReading> readings = Simulate(formations, sensor, Trials(3));
    const std::string dir = TestPath("refused");
    try {
      SaveSimulation(dir, formations, readings);
      ADD_FAILURE() << "saved a formation named \"" << name << "\"";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("comma, quote or line break"), std::string::npos)
          << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(dir + "/truth.csv")) << "nothing is written";
    EXPECT_FALSE(std::filesystem::exists(dir + "/readings.csv")) << "nothing is written";
  }
}

// ---------------------------------------------------------------------------------------------
// LoadTruthCsv.

std::string Truth(const std::string& text) { return WriteTestFile("truth.csv", text); }

::testing::AssertionResult TruthRefused(const std::string& text, std::vector<std::string> parts) {
  const std::string path = Truth(text);
  parts.push_back(path);
  return ThrowsErrorWith([&] { (void)LoadTruthCsv(path); }, parts);
}

TEST(SimulateTest, LoadTruthCsvReadsNamesWithAndWithoutWrenches) {
  {
    const std::vector<TruthRecord> truth = LoadTruthCsv(Truth("index,name\n0,face-face\n\n1,edge\n"));
    ASSERT_EQ(truth.size(), 2u);
    EXPECT_EQ(truth[0].name, "face-face");
    EXPECT_EQ(truth[1].name, "edge");
    EXPECT_FALSE(truth[0].noise_free_S.has_value());
    EXPECT_FALSE(truth[1].noise_free_S.has_value());
  }
  {
    // Columns in any order, extra columns ignored.
    const std::vector<TruthRecord> truth =
        LoadTruthCsv(Truth("name,mz,my,mx,fz,fy,fx,t,index\nvf,6,5,4,3,2,1,0.5,0\n"));
    ASSERT_EQ(truth.size(), 1u);
    EXPECT_EQ(truth[0].name, "vf");
    ASSERT_TRUE(truth[0].noise_free_S.has_value());
    EXPECT_EQ(*truth[0].noise_free_S, (Wrench() << 1, 2, 3, 4, 5, 6).finished());
  }
  EXPECT_TRUE(LoadTruthCsv(Truth("index,name\n")).empty());
}

TEST(SimulateTest, LoadTruthCsvRefusesAMissingFile) {
  const std::string path = TestPath("absent.csv");
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)LoadTruthCsv(path); }, {path, "cannot open"}));
}

TEST(SimulateTest, LoadTruthCsvRefusesAMissingColumn) {
  EXPECT_TRUE(TruthRefused("index,title\n0,a\n", {"line 1", "name"}));
  EXPECT_TRUE(TruthRefused("name\na\n", {"line 1", "index"}));
  EXPECT_TRUE(TruthRefused("index,name,name\n0,a,b\n", {"line 1", "twice"}));
  EXPECT_TRUE(TruthRefused("", {"empty"}));
}

TEST(SimulateTest, LoadTruthCsvRefusesAnIndexOutOfSequence) {
  EXPECT_TRUE(TruthRefused("index,name\n0,a\n2,b\n", {"line 3", "index must be 1", "\"2\""}));
  EXPECT_TRUE(TruthRefused("index,name\n1,a\n", {"line 2", "index must be 0"}));
  EXPECT_TRUE(TruthRefused("index,name\n0,a\n0,b\n", {"line 3", "index must be 1"}));
  EXPECT_TRUE(TruthRefused("index,name\n0,a\n\n01,b\n", {"line 4", "index must be 1"}));
  EXPECT_TRUE(TruthRefused("index,name\nzero,a\n", {"line 2", "index must be 0"}));
}

TEST(SimulateTest, LoadTruthCsvRefusesAnEmptyName) {
  EXPECT_TRUE(TruthRefused("index,name\n0,a\n1,\n", {"line 3", "name is empty"}));
  EXPECT_TRUE(TruthRefused("index,name\n0,  \n", {"line 2", "name is empty"}));
}

TEST(SimulateTest, LoadTruthCsvRefusesANonFiniteNumber) {
  const std::string header = "index,name,fx,fy,fz,mx,my,mz\n";
  EXPECT_TRUE(TruthRefused(header + "0,a,1,2,3,4,5,6\n1,b,1,2,nan,4,5,6\n",
                           {"line 3", "fz", "not a finite number"}));
  EXPECT_TRUE(TruthRefused(header + "0,a,inf,2,3,4,5,6\n", {"line 2", "fx", "not a finite number"}));
  EXPECT_TRUE(TruthRefused(header + "0,a,1,2,3,4,5,1e999\n", {"line 2", "mz", "not a finite number"}));
  EXPECT_TRUE(TruthRefused(header + "0,a,1,2,3,x,5,6\n", {"line 2", "mx", "not a finite number"}));
  EXPECT_TRUE(TruthRefused(header + "0,a,1,2,3,,5,6\n", {"line 2", "mx", "not a finite number"}));
}

TEST(SimulateTest, LoadTruthCsvRefusesSomeButNotAllWrenchColumns) {
  EXPECT_TRUE(TruthRefused("index,name,fx,fy,fz\n0,a,1,2,3\n", {"line 1", "all six"}));
  EXPECT_TRUE(TruthRefused("index,name,mz\n0,a,1\n", {"line 1", "all six"}));
}

TEST(SimulateTest, LoadTruthCsvRefusesARowOfTheWrongWidth) {
  EXPECT_TRUE(TruthRefused("index,name\n0,a,extra\n", {"line 2"}));
}

}  // namespace
}  // namespace cfid
