// The tracker (tracker.hpp): its forward recursion against a brute-force sum over every path,
// its sparse transitions against the dense matrix they stand for, its fixed-lag smoother against
// forward-backward, a switch detected in a simulated sequence, no allocation per reading, the
// caller's identifications (Update(Workspace&)) against its own, the window's tempered
// likelihood of the mean (and that it names persistent loads better), the ranking's sort, and
// threads sharing one Identifier with a Workspace and a Tracker each.

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <new>
#include <numeric>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/evaluation/simulate.hpp"
#include "cfid/online/tracker.hpp"
#include "online/feature_sets.hpp"  // lib/: the ranking's sort
#include "support/evaluation_sets.hpp"
#include "support/test_files.hpp"

#include "support/count_allocations.hpp"

namespace cfid {
namespace {

using testing::g_allocations;
using testing::g_counting;

using testing::ThrowsErrorWith;

SensorModel PlateSensor() { return LoadSensorModel(testing::kPlateDir + "/sensor-uniform.json"); }

// Three plate formations: edge-face-x+ and its corner x+y+ are neighbours, the far corner x-y-
// is nobody's neighbour (so its changes are all jumps).
const Library& ThreeFormations() {
  static const Library library = [] {
    std::vector<ContactFormation> chosen;
    for (const ContactFormation& f : testing::PlateHypotheses()) {
      if (f.name() == "edge-face-x+" || f.name() == "vertex-face-x+y+" || f.name() == "vertex-face-x-y-") {
        chosen.push_back(f);
      }
    }
    return CompileLibrary(chosen);
  }();
  return library;
}

// The transition matrix the documentation states (tracker.hpp, TrackOptions::switch_rate),
// written out densely.
Eigen::MatrixXd DenseTransitions(const NeighbourGraph& graph, const TrackOptions& options) {
  const Eigen::Index n = static_cast<Eigen::Index>(graph.size());
  const double r = options.switch_rate, s = options.jump_share;
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& adjacent = graph.neighbours(static_cast<std::size_t>(i));
    for (Eigen::Index j = 0; j < n; ++j) {
      if (i == j) {
        T(i, j) = 1 - r;
        continue;
      }
      const bool neighbour = std::find(adjacent.begin(), adjacent.end(), j) != adjacent.end();
      T(i, j) = adjacent.empty() ? r / static_cast<double>(n - 1)
                                 : r * s / static_cast<double>(n - 1) +
                                       (neighbour ? r * (1 - s) / static_cast<double>(adjacent.size()) : 0.0);
    }
  }
  return T;
}

// The emission vector of a single-reading answer as tracker.hpp defines it: the likelihoods
// scaled to a largest of 1, mixed with the outlier's flat emission.
Eigen::VectorXd Emission(const IdentifyResult& single, double delta) {
  Eigen::VectorXd e(static_cast<Eigen::Index>(single.ranked.size()));
  double largest = -std::numeric_limits<double>::infinity();
  for (const HypothesisResult& r : single.ranked) largest = std::max(largest, *r.log_likelihood);
  for (const HypothesisResult& r : single.ranked) {
    e[static_cast<Eigen::Index>(r.hypothesis)] = (1 - delta) * std::exp(*r.log_likelihood - largest) + delta;
  }
  return e;
}

// Readings of `formation` (its index in `library`), simulated with light loads.
std::vector<Wrench> Readings(const Library& library, std::size_t formation, int count, std::uint64_t seed,
                             double min_force = 0.5, double max_force = 5, const SensorModel& sensor = PlateSensor()) {
  std::vector<ContactFormation> formations;
  for (const CompiledFormation& f : library.formations()) formations.push_back(f.formation);
  SimulationOptions options;
  options.trials = count;
  options.seed = seed;
  options.min_normal_force = min_force;
  options.max_normal_force = max_force;
  options.formations = {formation};
  std::vector<Wrench> readings;
  for (const SimulatedReading& r : Simulate(formations, sensor, options)) readings.push_back(r.reading_S);
  return readings;
}

// A short sequence over the three formations: two of each, in turn.
std::vector<Wrench> ShortSequence(const SensorModel& sensor = PlateSensor()) {
  std::vector<Wrench> readings;
  for (std::size_t f = 0; f < 3; ++f) {
    for (const Wrench& w : Readings(ThreeFormations(), f, 2, 10 + f, 0.5, 5, sensor)) readings.push_back(w);
  }
  return readings;
}

TEST(TrackerTest, FilteringIsTheSumOverEveryPath) {
  const Identifier identifier(ThreeFormations(), {}, PlateSensor());
  TrackOptions options;
  options.switch_rate = 0.2;  // large, so that every path counts
  options.jump_share = 0.3;
  Tracker tracker(identifier, options);
  const Eigen::MatrixXd T = DenseTransitions(identifier.neighbours(), options);
  const std::vector<Wrench> readings = ShortSequence();
  std::vector<Eigen::VectorXd> emissions;
  for (std::size_t t = 0; t < readings.size(); ++t) {
    const TrackResult* result = tracker.Update(readings[t]);
    ASSERT_NE(result, nullptr);
    EXPECT_EQ(result->index, t);
    emissions.push_back(Emission(*result->single, options.outlier_probability));
    // Σ over paths x_0..x_t of π(x_0) e_0(x_0) Π T(x_{k-1}, x_k) e_k(x_k), by their last state.
    Eigen::VectorXd by_last = Eigen::VectorXd::Zero(3);
    std::vector<int> path(t + 1, 0);
    std::function<void(std::size_t, double)> walk = [&](std::size_t k, double weight) {
      for (int x = 0; x < 3; ++x) {
        const double w = weight * (k == 0 ? 1.0 / 3 : T(path[k - 1], x)) * emissions[k][x];
        path[k] = x;
        if (k == t) {
          by_last[x] += w;
        } else {
          walk(k + 1, w);
        }
      }
    };
    walk(0, 1.0);
    by_last /= by_last.sum();
    for (int x = 0; x < 3; ++x) {
      EXPECT_NEAR(result->confidence[x], by_last[x], 1e-12) << "reading " << t << ", formation " << x;
      EXPECT_NEAR(tracker.filtered()[x], by_last[x], 1e-12);
    }
  }
}

// The sparse recursion on a generated set of many formations, against the dense matrix.
TEST(TrackerTest, SparseTransitionsAreTheDenseMatrix) {
  const Identifier identifier(testing::PegLibrary(), {}, LoadSensorModel(testing::kPegDir + "/sensor-uniform.json"));
  ASSERT_GT(identifier.neighbours().edge_count(), 0u);
  TrackOptions options;
  options.switch_rate = 0.05;
  Tracker tracker(identifier, options);
  const Eigen::MatrixXd T = DenseTransitions(identifier.neighbours(), options);
  for (Eigen::Index i = 0; i < T.rows(); ++i) EXPECT_NEAR(T.row(i).sum(), 1.0, 1e-15);
  std::vector<ContactFormation> formations;
  for (const CompiledFormation& f : testing::PegLibrary().formations()) formations.push_back(f.formation);
  SimulationOptions simulation;
  simulation.trials = 30;
  simulation.seed = 5;
  Eigen::VectorXd alpha = Eigen::VectorXd::Constant(T.rows(), 1.0 / static_cast<double>(T.rows()));
  bool first = true;
  for (const SimulatedReading& r : Simulate(formations, identifier.sensor(), simulation)) {
    const TrackResult* result = tracker.Update(r.reading_S);
    const Eigen::VectorXd e = Emission(*result->single, options.outlier_probability);
    alpha = (first ? alpha : Eigen::VectorXd(T.transpose() * alpha)).cwiseProduct(e);
    alpha /= alpha.sum();
    first = false;
    EXPECT_LT((result->confidence - alpha).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// A Tracker of `options` (lag L >= 1) over `readings`: no answer for the first L readings, then
// the answer for reading t - L after reading t and the last L from Flush, each reading once, every
// posterior forward-backward over readings 0..last with the dense transition matrix and the
// emissions of a filter without lag.
void ExpectTheSmootherIsForwardBackward(const Identifier& identifier, const TrackOptions& options,
                                        const std::vector<Wrench>& readings) {
  const std::size_t lag = static_cast<std::size_t>(options.lag);
  ASSERT_GE(lag, 1u);
  Tracker tracker(identifier, options);
  const Eigen::MatrixXd T = DenseTransitions(identifier.neighbours(), options);
  TrackOptions no_lag = options;
  no_lag.lag = 0;
  Tracker filter(identifier, no_lag);
  std::vector<Eigen::VectorXd> e, alpha;
  for (const Wrench& w : readings) {
    e.push_back(Emission(*filter.Update(w)->single, options.outlier_probability));
    alpha.push_back(alpha.empty() ? Eigen::VectorXd(e.back() / static_cast<double>(e.back().size()))
                                  : Eigen::VectorXd((T.transpose() * alpha.back()).cwiseProduct(e.back())));
    alpha.back() /= alpha.back().sum();
  }
  std::vector<std::size_t> answered;
  auto check = [&](const TrackResult* result, std::size_t last) {
    ASSERT_NE(result, nullptr);
    answered.push_back(result->index);
    Eigen::VectorXd beta = Eigen::VectorXd::Ones(T.rows());
    for (std::size_t k = last; k > result->index; --k) beta = T * e[k].cwiseProduct(beta);
    const Eigen::VectorXd gamma = alpha[result->index].cwiseProduct(beta);
    EXPECT_LT((result->confidence - gamma / gamma.sum()).cwiseAbs().maxCoeff(), 1e-12) << "reading " << result->index;
  };
  for (std::size_t t = 0; t < readings.size(); ++t) {
    const TrackResult* result = tracker.Update(readings[t]);
    if (t < lag) {
      EXPECT_EQ(result, nullptr);
      continue;
    }
    check(result, t);
    EXPECT_EQ(result->index, t - lag);
  }
  while (const TrackResult* result = tracker.Flush()) check(result, readings.size() - 1);
  std::vector<std::size_t> every(readings.size());
  std::iota(every.begin(), every.end(), 0);
  EXPECT_EQ(answered, every);
}

// The smoother's backward steps over the same generated set (formations with from few to many
// neighbours), against dense forward-backward.
TEST(TrackerTest, SparseBackwardStepsAreTheDenseMatrix) {
  const Identifier identifier(testing::PegLibrary(), {}, LoadSensorModel(testing::kPegDir + "/sensor-uniform.json"));
  std::size_t fewest = identifier.size(), most = 0;
  for (std::size_t i = 0; i < identifier.size(); ++i) {
    fewest = std::min(fewest, identifier.neighbours().neighbours(i).size());
    most = std::max(most, identifier.neighbours().neighbours(i).size());
  }
  ASSERT_LT(fewest + 2, most);
  TrackOptions options;
  options.switch_rate = 0.05;
  options.lag = 3;
  std::vector<ContactFormation> formations;
  for (const CompiledFormation& f : testing::PegLibrary().formations()) formations.push_back(f.formation);
  SimulationOptions simulation;
  simulation.trials = 12;
  simulation.seed = 6;
  std::vector<Wrench> readings;
  for (const SimulatedReading& r : Simulate(formations, identifier.sensor(), simulation)) readings.push_back(r.reading_S);
  ExpectTheSmootherIsForwardBackward(identifier, options, readings);
}

// With lag L the answer for reading t is forward-backward over readings 0..t+L; at the end the
// flushed answers use every reading there is.
TEST(TrackerTest, TheFixedLagSmootherIsForwardBackward) {
  const Identifier identifier(ThreeFormations(), {}, PlateSensor());
  TrackOptions options;
  options.switch_rate = 0.2;
  options.lag = 2;
  const std::vector<Wrench> readings = ShortSequence();
  ASSERT_EQ(readings.size(), 6u);
  ExpectTheSmootherIsForwardBackward(identifier, options, readings);
}

// 400 light-load readings of face-face, then 400 of edge-face-x+: single readings are often
// wrong, the filter names both after a short delay and holds them.
TEST(TrackerTest, DetectsAKnownSwitch) {
  const Library& library = testing::PlateLibrary();
  const Identifier identifier(library, {}, PlateSensor());
  ASSERT_EQ(identifier.name(0), "face-face");
  ASSERT_EQ(identifier.name(1), "edge-face-x+");
  std::vector<Wrench> readings = Readings(library, 0, 400, 1);
  for (const Wrench& w : Readings(library, 1, 400, 2)) readings.push_back(w);
  Tracker tracker(identifier);
  std::size_t filtered_wrong = 0, single_wrong = 0;
  std::optional<std::size_t> detected;
  for (std::size_t t = 0; t < readings.size(); ++t) {
    const TrackResult& result = *tracker.Update(readings[t]);
    const std::size_t truth = t < 400 ? 0 : 1;
    if (t >= 400 && !detected && result.ranked.front() == 1) detected = t - 400;
    if (t % 400 >= 50) {  // settled
      filtered_wrong += result.ranked.front() != truth;
      single_wrong += result.single->ranked.front().hypothesis != truth;
    }
  }
  ASSERT_TRUE(detected.has_value());
  EXPECT_LE(*detected, 20u);
  EXPECT_LT(filtered_wrong, single_wrong / 4);
  EXPECT_GT(single_wrong, 50u);  // the readings are hard on their own
}

TEST(TrackerTest, ResetStartsANewSequence) {
  const Identifier identifier(ThreeFormations(), {}, PlateSensor());
  Tracker tracker(identifier);
  const std::vector<Wrench> readings = ShortSequence();
  std::vector<Eigen::VectorXd> first;
  for (const Wrench& w : readings) first.push_back(tracker.Update(w)->confidence);
  tracker.Reset();
  EXPECT_EQ(tracker.filtered(), Eigen::VectorXd::Constant(3, 1.0 / 3));
  for (std::size_t t = 0; t < readings.size(); ++t) {
    const TrackResult* result = tracker.Update(readings[t]);
    EXPECT_EQ(result->index, t);
    EXPECT_EQ(result->confidence, first[t]);
  }
}

TEST(TrackerTest, UpdateAllocatesNothing) {
  const Identifier identifier(testing::PlateLibrary(), {}, PlateSensor());
  TrackOptions options;
  options.lag = 5;
  Tracker tracker(identifier, options);
  const std::vector<Wrench> readings = Readings(testing::PlateLibrary(), 3, 40, 7);
  (void)tracker.Update(readings[0]);  // warm up
  g_allocations = 0;
  g_counting = true;
  for (std::size_t t = 1; t < readings.size(); ++t) (void)tracker.Update(readings[t]);
  while (tracker.Flush() != nullptr) {
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  // And with the caller's identifications: the swap moves buffers, it does not copy them.
  Workspace workspace(identifier);
  tracker.Reset();
  (void)Identify(identifier, workspace, readings[0]);
  (void)tracker.Update(workspace);
  g_allocations = 0;
  g_counting = true;
  for (std::size_t t = 1; t < readings.size(); ++t) {
    (void)Identify(identifier, workspace, readings[t], t);
    (void)tracker.Update(workspace);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  // The allocations of every Update after the first.
  auto allocations = [&](Tracker& other) {
    (void)other.Update(readings[0]);
    g_allocations = 0;
    g_counting = true;
    for (std::size_t t = 1; t < readings.size(); ++t) (void)other.Update(readings[t]);
    g_counting = false;
    return g_allocations.load();
  };
  // And unranked.
  options.rank = false;
  Tracker unranked(identifier, options);
  EXPECT_EQ(allocations(unranked), 0);
  // And with a window, which counts its mean's likelihoods in a workspace of its own.
  options.window = 8;
  Tracker windowed(identifier, options);
  EXPECT_EQ(allocations(windowed), 0);
}

TEST(TrackerTest, RefusesBadOptionsAndThePaperMethod) {
  const Identifier identifier(ThreeFormations(), {}, PlateSensor());
  auto refused = [&](TrackOptions options, const char* message) {
    return ThrowsErrorWith([&] { Tracker tracker(identifier, options); }, {message});
  };
  EXPECT_TRUE(refused(TrackOptions{0.0, 0.01, 0, 0}, "switch rate must be in (0, 1)"));
  EXPECT_TRUE(refused(TrackOptions{1.0, 0.01, 0, 0}, "switch rate"));
  EXPECT_TRUE(refused(TrackOptions{std::nan(""), 0.01, 0, 0}, "switch rate"));
  EXPECT_TRUE(refused(TrackOptions{0.01, 0.0, 0, 0}, "jump share must be in (0, 1]"));
  EXPECT_TRUE(refused(TrackOptions{0.01, 0.01, 1.0, 0}, "outlier probability must be in [0, 1)"));
  EXPECT_TRUE(refused(TrackOptions{0.01, 0.01, 0, -1}, "lag"));
  EXPECT_TRUE(refused(TrackOptions{0.01, 0.01, 0, kMaxLag + 1}, "lag"));
  EXPECT_TRUE(refused(TrackOptions{1e-300, 1e-30, 0, 0}, "too small for 3 formations"));
  IdentifyOptions paper;
  paper.method = IdentifyMethod::kPaper;
  const Identifier paper_identifier(ThreeFormations(), {}, PlateSensor(), paper);
  EXPECT_TRUE(ThrowsErrorWith([&] { Tracker tracker(paper_identifier); }, {"specific method"}));
}

// The window's sensors: the plate's (uniform and Gaussian noise, S = C), and uniform noise of the
// same bounds given in a turned and shifted sensor frame (bounds) or in C (bounds_C), so that the
// Gaussian errors of the mean are drawn in the frame the bounds are given in.
SensorModel WindowSensor(const std::string& name) {
  if (name == "uniform" || name == "gaussian") return LoadSensorModel(testing::kPlateDir + "/sensor-" + name + ".json");
  const std::string bounds = name == "turned_bounds" ? "bounds" : "bounds_C";
  return LoadSensorModel(testing::WriteTestFile(
      "sensor-" + name + ".json",
      R"({"format": "cfid-sensor/1", "rotation": [[0, -1, 0], [1, 0, 0], [0, 0, 1]], "translation": [0.5, -0.25, 2],
          ")" + bounds + R"(": [0.0445, 0.0445, 0.0445, 1.356, 1.356, 1.356]})"));
}

// The sensor with Gaussian noise of the covariance that the mean of a window of `sensor`'s
// readings has, and readings of it: for uniform noise within bounds ±b, standard deviations b/√3
// in the sensor frame; for bounds given in C, in C, so a sensor whose frame is C (readings then
// in C). A Gaussian sensor is its own.
SensorModel GaussianOfTheSameCovariance(const SensorModel& sensor) {
  if (sensor.sigma.has_value()) return sensor;
  SensorModel gaussian = sensor;
  if (!sensor.bounds_S.has_value()) gaussian.frame = SensorFrame();
  gaussian.sigma = (sensor.bounds_S.has_value() ? *sensor.bounds_S : sensor.box.half_widths()) / std::sqrt(3.0);
  return gaussian;
}

// With a window of W readings, the emission of reading t is the likelihood of the mean of the
// last m = min(t + 1, W) readings under Gaussian noise of the sensor's covariance (that of an
// Identifier built with that noise, at √m times the mean), raised to 1/m; the recursion is the
// same. Thirty readings with W = 4: the window fills, then slides (its sum recomputed at every
// fourth reading, updated in between).
class WindowedTrackerTest : public ::testing::TestWithParam<std::string> {};

TEST_P(WindowedTrackerTest, AWindowEmitsTheTemperedGaussianLikelihoodOfItsMean) {
  const SensorModel sensor = WindowSensor(GetParam());
  const Identifier identifier(ThreeFormations(), {}, sensor);
  const SensorModel gaussian = GaussianOfTheSameCovariance(sensor);
  ASSERT_LE((NoiseCovariance(gaussian) - NoiseCovariance(sensor)).norm(), 1e-12 * NoiseCovariance(sensor).norm());
  const Identifier model(ThreeFormations(), {}, gaussian);
  // The same cones in the same metric: the same solid angles (to rounding; a difference here,
  // not in the kernel, would explain a failure below).
  ASSERT_EQ(model.cone_count(), identifier.cone_count());
  for (std::size_t c = 0; c < model.cone_count(); ++c) {
    const double fraction = identifier.cone_solid_angle(c).fraction;
    ASSERT_NEAR(model.cone_solid_angle(c).fraction, fraction, 1e-12 * fraction) << identifier.cone_name(c);
  }
  TrackOptions options;
  options.switch_rate = 0.2;
  options.jump_share = 0.3;
  options.window = 4;
  Tracker tracker(identifier, options);
  const Eigen::MatrixXd T = DenseTransitions(identifier.neighbours(), options);
  std::vector<Wrench> readings = ShortSequence(sensor);
  for (const Wrench& w : Readings(ThreeFormations(), 1, 6, 20, 0.5, 5, sensor)) readings.push_back(w);
  // Then readings no contact can produce (a load pulling where the contacts push): windows that
  // no cone explains at all take the closed form's confidences, as a single reading does.
  for (int k = 0; k < 5; ++k) readings.push_back(-readings[2]);
  Workspace single(identifier), window(model);
  Eigen::VectorXd expected = Eigen::VectorXd::Constant(3, 1.0 / 3);
  int unexplained = 0;
  for (std::size_t t = 0; t < readings.size(); ++t) {
    const std::size_t m = std::min<std::size_t>(t + 1, 4);
    Wrench sum = Wrench::Zero();
    for (std::size_t k = t + 1 - m; k <= t; ++k) sum += readings[k];
    // The model's readings are in its own frame (C for bounds given in C).
    const Wrench scaled = sum / std::sqrt(static_cast<double>(m));
    const bool in_c = !sensor.bounds_S.has_value() && !sensor.sigma.has_value();
    const IdentifyResult& mean = Identify(model, window, in_c ? sensor.frame.ToC(scaled) : scaled, t);
    double largest = -std::numeric_limits<double>::infinity(), top = 0;
    for (const HypothesisResult& r : mean.ranked) {
      largest = std::max(largest, *r.log_likelihood);
      top = std::max(top, *r.confidence);
    }
    const bool explained = largest > -std::numeric_limits<double>::infinity();
    unexplained += !explained;
    Eigen::VectorXd e(3);
    for (const HypothesisResult& r : mean.ranked) {
      const double tempered = explained ? std::exp((*r.log_likelihood - largest) / static_cast<double>(m))
                                        : std::pow(*r.confidence / top, 1 / static_cast<double>(m));
      e[static_cast<Eigen::Index>(r.hypothesis)] =
          (1 - options.outlier_probability) * tempered + options.outlier_probability;
    }
    expected = (t == 0 ? expected : Eigen::VectorXd(T.transpose() * expected)).cwiseProduct(e);
    expected /= expected.sum();
    const TrackResult* result = tracker.Update(readings[t]);
    ASSERT_NE(result, nullptr);
    for (int x = 0; x < 3; ++x) {
      EXPECT_NEAR(result->confidence[x], expected[x], 1e-12) << "reading " << t << ", formation " << x;
    }
    // The single-reading answer is still the reading's own, under the sensor's own noise.
    const IdentifyResult& own = Identify(identifier, single, readings[t], t);
    EXPECT_EQ(result->single->ranked.front().hypothesis, own.ranked.front().hypothesis);
    EXPECT_EQ(result->single->ranked.front().confidence, own.ranked.front().confidence);
  }
  EXPECT_GE(unexplained, 2);
  EXPECT_LT(unexplained, 5);  // the first of them still averaged with readings that are explained
  // Reset empties the window: the sequence again gives the same answers.
  tracker.Reset();
  Tracker fresh(identifier, options);
  for (const Wrench& w : readings) EXPECT_EQ(tracker.Update(w)->confidence, fresh.Update(w)->confidence);
}

// The identifier refuses √m times a window's mean beyond kMaxReadingBoxes error boxes, which
// readings each within the limit can reach: the filter's state is then unchanged, and a caller's
// identification stays the caller's (Update(Workspace&)).
TEST(TrackerTest, ARefusedWindowLeavesTheStateAndTheCallersIdentification) {
  const Identifier identifier(ThreeFormations(), {}, PlateSensor());
  TrackOptions options;
  options.window = 4;
  Tracker tracker(identifier, options);
  const double limit = kMaxReadingBoxes * PlateSensor().box.half_widths()[2];
  // Within limit / sqrt(4): the window's mean scaled by sqrt(m) stays in range as the ring fills
  // and slides.
  Wrench large = Wrench::Zero();
  large[2] = -0.49 * limit;
  for (int t = 0; t < 6; ++t) (void)tracker.Update(large);
  // The identifier takes this one alone; the window could not.
  Wrench huge = Wrench::Zero();
  huge[2] = -0.9 * limit;
  identifier.CheckReading(huge);
  EXPECT_TRUE(ThrowsErrorWith([&] { tracker.CheckReading(huge); }, {"fz is out of range for a window of 4 readings"}));
  const Eigen::VectorXd before = tracker.filtered();
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)tracker.Update(huge); }, {"out of range for a window of 4"}));
  EXPECT_EQ(tracker.filtered(), before);
  Workspace workspace(identifier);
  (void)Identify(identifier, workspace, huge, 6);
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)tracker.Update(workspace); }, {"out of range for a window of 4"}));
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)tracker.Update(workspace); }, {"out of range"}));  // still identified
  EXPECT_EQ(tracker.filtered(), before);
  // A reading the window can take is then the seventh.
  EXPECT_EQ(tracker.Update(ShortSequence()[0])->index, 6u);
  // Without a window the bound is the identifier's own.
  Tracker plain(identifier);
  plain.CheckReading(huge);
  huge[2] = -1.1 * limit;
  EXPECT_TRUE(ThrowsErrorWith([&] { plain.CheckReading(huge); }, {"fz is out of range (", "1e+12 error-box"}));
}

INSTANTIATE_TEST_SUITE_P(Sensors, WindowedTrackerTest,
                         ::testing::Values("uniform", "gaussian", "turned_bounds", "turned_bounds_C"));

// A reading that no cone explains (no sample of the noise set reaches any cone) has no
// likelihoods: its emission is the closed form that its single-reading confidences come from,
// scaled so that the largest is 1, and the tracked case is the single reading's `none`.
TEST(TrackerTest, AReadingNoConeExplainsEmitsItsClosedForm) {
  const Identifier identifier(ThreeFormations(), {}, PlateSensor());
  Tracker tracker(identifier);
  const Wrench pull = -ShortSequence()[2];  // a load where the contacts can only push
  const TrackResult* result = tracker.Update(pull);
  ASSERT_NE(result, nullptr);
  double top = 0;
  for (const HypothesisResult& r : result->single->ranked) {
    ASSERT_EQ(*r.log_likelihood, -std::numeric_limits<double>::infinity());
    top = std::max(top, *r.confidence);
  }
  const double delta = tracker.options().outlier_probability;
  Eigen::VectorXd expected(3);
  for (const HypothesisResult& r : result->single->ranked) {
    expected[static_cast<Eigen::Index>(r.hypothesis)] = (1 - delta) * *r.confidence / top + delta;
  }
  expected /= expected.sum();  // from the uniform start
  for (int x = 0; x < 3; ++x) EXPECT_NEAR(result->confidence[x], expected[x], 1e-12) << "formation " << x;
  EXPECT_GT(expected.maxCoeff() - expected.minCoeff(), 1e-3);  // the closed form tells them apart
  EXPECT_EQ(result->single->identify_case, IdentifyCase::kNone);
  EXPECT_EQ(result->identify_case, IdentifyCase::kNone);
}

TEST(TrackerTest, RefusesAWindowOutOfRange) {
  const Identifier identifier(ThreeFormations(), {}, PlateSensor());
  TrackOptions options;
  for (const int window : {0, -1, kMaxWindow + 1}) {
    options.window = window;
    EXPECT_TRUE(ThrowsErrorWith([&] { Tracker tracker(identifier, options); }, {"window must be a whole number"}));
  }
  options.window = kMaxWindow;
  EXPECT_NO_THROW(Tracker(identifier, options));
}

// The per-reading emission pays a nested formation's Occam factor on every reading, so a load
// that sits near a nested cone for a whole dwell is named the nested formation; the window pays
// it once per window. A simulated plate sequence (light loads drifting within dwells of about 500
// readings, Gaussian noise): the window of 10 makes at most half the per-reading tracker's
// errors on the settled readings (about a third, measured).
TEST(TrackerTest, AWindowNamesPersistentLoadsBetter) {
  const SensorModel sensor = LoadSensorModel(testing::kPlateDir + "/sensor-gaussian.json");
  const Identifier identifier(testing::PlateLibrary(), {}, sensor);
  TrajectoryOptions trajectory;
  trajectory.simulation.trials = 6000;
  trajectory.simulation.seed = 3;
  trajectory.simulation.min_normal_force = 0.5;
  trajectory.simulation.max_normal_force = 5;
  const std::vector<SimulatedReading> sequence =
      SimulateTrajectory(testing::PlateHypotheses(), identifier.neighbours(), sensor, trajectory);
  auto settled_errors = [&](int window) {
    TrackOptions options;
    options.window = window;
    Tracker tracker(identifier, options);
    std::size_t errors = 0, settled = 0, since_switch = 0;
    for (std::size_t t = 0; t < sequence.size(); ++t) {
      since_switch = t > 0 && sequence[t].formation != sequence[t - 1].formation ? 0 : since_switch + 1;
      const TrackResult& result = *tracker.Update(sequence[t].reading_S);
      if (since_switch >= 50) {
        ++settled;
        errors += result.best != sequence[t].formation;
      }
    }
    EXPECT_GT(settled, 4000u);
    return errors;
  };
  const std::size_t per_reading = settled_errors(1), windowed = settled_errors(10);
  EXPECT_GT(per_reading, 1000u);  // the sequence is hard for the per-reading emission
  EXPECT_LT(windowed, per_reading / 2);
}

TEST(TrackerTest, ARefusedReadingLeavesTheStateAlone) {
  const Identifier identifier(ThreeFormations(), {}, PlateSensor());
  Tracker tracker(identifier);
  const std::vector<Wrench> readings = ShortSequence();
  (void)tracker.Update(readings[0]);
  const Eigen::VectorXd before = tracker.filtered();
  Wrench bad = readings[1];
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)tracker.Update(bad); }, {"not finite"}));
  EXPECT_EQ(tracker.filtered(), before);
  EXPECT_EQ(tracker.Update(readings[1])->index, 1u);
}


// Update(Workspace&) with the caller's identification gives Update(reading)'s answers, the
// workspace handed back identified again each time (so the swap's ring is exercised), lag 3.
TEST(TrackerTest, AnIdentifiedWorkspaceGivesTheAnswersOfItsReading) {
  const Library& library = testing::PlateLibrary();
  const Identifier identifier(library, {}, PlateSensor());
  TrackOptions options;
  options.lag = 3;
  Tracker by_reading(identifier, options), by_workspace(identifier, options);
  Workspace workspace(identifier);
  std::vector<Wrench> readings = Readings(library, 3, 30, 7);
  for (const Wrench& w : Readings(library, 1, 30, 8)) readings.push_back(w);
  auto expect_same = [&](const TrackResult* a, const TrackResult* b) {
    ASSERT_EQ(a == nullptr, b == nullptr);
    if (a == nullptr) return;
    EXPECT_EQ(a->index, b->index);
    EXPECT_EQ(a->identify_case, b->identify_case);
    EXPECT_EQ(a->confidence, b->confidence);
    EXPECT_EQ(a->ranked, b->ranked);
    ASSERT_EQ(a->feature_sets.size(), b->feature_sets.size());
    for (std::size_t k = 0; k < a->feature_sets.size(); ++k) {
      EXPECT_EQ(a->feature_sets[k].feature_set, b->feature_sets[k].feature_set);
      EXPECT_EQ(a->feature_sets[k].confidence, b->feature_sets[k].confidence);
    }
    EXPECT_EQ(a->also_consistent, b->also_consistent);
    EXPECT_EQ(a->single->ranked.front().hypothesis, b->single->ranked.front().hypothesis);
    EXPECT_EQ(a->single->ranked.front().confidence, b->single->ranked.front().confidence);
  };
  for (std::size_t t = 0; t < readings.size(); ++t) {
    (void)Identify(identifier, workspace, readings[t], t);
    expect_same(by_reading.Update(readings[t]), by_workspace.Update(workspace));
  }
  for (;;) {
    const TrackResult* a = by_reading.Flush();
    const TrackResult* b = by_workspace.Flush();
    expect_same(a, b);
    if (a == nullptr || b == nullptr) break;
  }
}

TEST(TrackerTest, AnUnrankedAnswerHasTheRankedOnesPosteriorBestAndCase) {
  const Library& library = testing::PlateLibrary();
  const Identifier identifier(library, {}, PlateSensor());
  TrackOptions options;
  options.lag = 3;
  Tracker ranked(identifier, options);
  options.rank = false;
  Tracker unranked(identifier, options);
  std::vector<Wrench> readings = Readings(library, 3, 30, 7);
  for (const Wrench& w : Readings(library, 1, 30, 8)) readings.push_back(w);
  readings.push_back(Wrench::Zero());  // within the noise of no load: case none
  std::size_t answers = 0;
  auto expect_same = [&](const TrackResult* a, const TrackResult* b) {
    ASSERT_EQ(a == nullptr, b == nullptr);
    if (a == nullptr) return;
    ++answers;
    EXPECT_EQ(a->index, b->index);
    EXPECT_EQ(a->identify_case, b->identify_case);
    EXPECT_EQ(a->confidence, b->confidence);
    EXPECT_EQ(a->best, a->ranked.front());
    EXPECT_EQ(b->best, a->best) << "reading " << a->index;
    EXPECT_EQ(b->single->ranked.front().hypothesis, a->single->ranked.front().hypothesis);
    EXPECT_TRUE(b->ranked.empty());
    EXPECT_TRUE(b->feature_sets.empty());
    EXPECT_TRUE(b->also_consistent.empty());
  };
  for (const Wrench& reading : readings) expect_same(ranked.Update(reading), unranked.Update(reading));
  for (;;) {
    const TrackResult* a = ranked.Flush();
    const TrackResult* b = unranked.Flush();
    expect_same(a, b);
    if (a == nullptr || b == nullptr) break;
  }
  EXPECT_EQ(answers, readings.size());
}

TEST(TrackerTest, RefusesAWorkspaceWithoutItsIdentification) {
  const Identifier identifier(ThreeFormations(), {}, PlateSensor());
  const Identifier other(ThreeFormations(), {}, PlateSensor());
  Tracker tracker(identifier);
  const std::vector<Wrench> readings = ShortSequence();
  const char* message = "the workspace holds no identification by this tracker's identifier";
  Workspace never(identifier);
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)tracker.Update(never); }, {message}));
  Workspace elsewhere(other);
  (void)Identify(other, elsewhere, readings[0]);
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)tracker.Update(elsewhere); }, {message}));
  EXPECT_EQ(tracker.filtered(), Eigen::VectorXd::Constant(3, 1.0 / 3));  // nothing taken
  Workspace workspace(identifier);
  (void)Identify(identifier, workspace, readings[0]);
  EXPECT_EQ(tracker.Update(workspace)->index, 0u);
  // Handed back: it holds what the tracker's slot held, not a new identification.
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)tracker.Update(workspace); }, {message}));
  (void)Identify(identifier, workspace, readings[1], 1);
  EXPECT_EQ(tracker.Update(workspace)->index, 1u);
}

// The ranking's sort (lib/online/feature_sets.hpp) against std::stable_sort with the same order,
// on the confidences it meets: many in one binade, exact ties, zero, subnormals, 1, and "none"
// (negative), from a previous order that is nearly or not at all sorted.
TEST(TrackerTest, SortByConfidenceIsTheComparisonSort) {
  struct Key {
    double confidence;
    std::uint64_t order;
  };
  const auto before = [](const Key& a, const Key& b) {
    return a.confidence != b.confidence ? a.confidence > b.confidence : a.order < b.order;
  };
  std::mt19937_64 random(5);
  std::vector<Key> buffer;
  std::vector<std::uint32_t> starts;
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = trial % 50 == 0 ? trial / 50 : 1 + random() % 300;  // 0..3 too
    std::vector<Key> keys(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double u = std::uniform_real_distribution<double>(0, 1)(random);
      const double values[] = {u, 0.3 + 1e-3 * u, 0.3, 0.0, 4.9e-324 * (1 + random() % 4), 1.0, -1.0, u * 1e-200};
      keys[i] = {values[random() % 8], static_cast<std::uint64_t>(random() % 7) << 32 | i};
    }
    std::vector<Key> expected = keys;
    std::stable_sort(expected.begin(), expected.end(), before);
    if (trial % 2 == 0 && n > 0) keys = expected, std::swap(keys[0], keys[n / 2]);  // nearly sorted
    internal::SortByConfidence(keys, buffer, starts, [](const Key& k) { return k.confidence; }, before);
    ASSERT_EQ(keys.size(), expected.size());
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(keys[i].order, expected[i].order) << "trial " << trial << ", place " << i;
    }
  }
}

// What one thread sees of a sequence: per reading, its single-reading answer and the tracked
// posterior (lag 3, so the last three come from Flush).
struct ThreadAnswers {
  std::vector<std::vector<std::size_t>> single_ranked;
  std::vector<std::vector<std::optional<double>>> single_confidence;
  std::vector<Eigen::VectorXd> tracked;
};

ThreadAnswers AnswerSequence(const Identifier& identifier, const std::vector<Wrench>& readings) {
  ThreadAnswers answers;
  Workspace workspace(identifier);
  TrackOptions options;
  options.lag = 3;
  Tracker tracker(identifier, options);
  for (std::size_t t = 0; t < readings.size(); ++t) {
    const IdentifyResult& single = Identify(identifier, workspace, readings[t], t);
    answers.single_ranked.emplace_back();
    answers.single_confidence.emplace_back();
    for (const HypothesisResult& r : single.ranked) {
      answers.single_ranked.back().push_back(r.hypothesis);
      answers.single_confidence.back().push_back(r.confidence);
    }
    if (const TrackResult* result = tracker.Update(readings[t])) answers.tracked.push_back(result->confidence);
  }
  while (const TrackResult* result = tracker.Flush()) answers.tracked.push_back(result->confidence);
  return answers;
}

// The Identifier is shared read-only (identify.hpp: one Workspace per thread, tracker.hpp: one
// Tracker per thread); scripts/sanitize.sh runs this under ThreadSanitizer.
TEST(TrackerTest, ThreadsWithTheirOwnWorkspacesAndTrackersMatchTheSerialAnswers) {
  const Library& library = testing::PlateLibrary();
  const Identifier identifier(library, {}, PlateSensor());
  std::vector<Wrench> readings = Readings(library, 0, 40, 1);
  for (const Wrench& w : Readings(library, 1, 40, 2)) readings.push_back(w);
  const ThreadAnswers serial = AnswerSequence(identifier, readings);
  ASSERT_EQ(serial.tracked.size(), readings.size());
  constexpr int kThreads = 4;
  std::vector<ThreadAnswers> threaded(kThreads);
  std::vector<std::thread> threads;
  for (int k = 0; k < kThreads; ++k) {
    threads.emplace_back([&, k] { threaded[k] = AnswerSequence(identifier, readings); });
  }
  for (std::thread& thread : threads) thread.join();
  for (const ThreadAnswers& answers : threaded) {
    EXPECT_EQ(answers.single_ranked, serial.single_ranked);
    EXPECT_EQ(answers.single_confidence, serial.single_confidence);
    EXPECT_EQ(answers.tracked, serial.tracked);
  }
}

}  // namespace
}  // namespace cfid
