// The Monte Carlo set F (paper section 5.2, eq. 40; SPEC §3): N samples ĝ_C + δg_C drawn from the
// sensor error statistics, reproducible from the seed alone. Errors are drawn in the sensor frame
// S when the bounds (or sigmas) were given there and mapped to C with T_f; with bounds given in C
// they are drawn in the C box directly.
//
// Statistical checks: every check of a mean or a variance allows kStandardErrors standard errors
// of its estimator, with N = kSamples = 20000 samples. For an error uniform on [-a, a]:
//   mean of e:  standard deviation a / sqrt(3),  standard error a / sqrt(3 N);
//   mean of e²: E[e²] = a²/3, Var(e²) = E[e⁴] - (a²/3)² = a⁴/5 - a⁴/9 = 4 a⁴ / 45,
//               standard error a² sqrt(4 / (45 N)).
// For a Gaussian error of standard deviation σ:
//   mean of e:  standard error σ / sqrt(N);
//   mean of e²: E[e²] = σ², Var(e²) = 2 σ⁴, standard error σ² sqrt(2 / N).
// The error's true mean is 0 (and ĝ is known), so E[e²] is estimated around it and the formulas
// above are exact. 5 standard errors is a two-sided probability of about 6e-7 per check under
// the central limit theorem, which N = 20000 makes accurate; the seeds are fixed, so a run is
// reproducible either way. The sample means and variances are checked in the frame the errors
// were drawn in; the mean in C is checked with the C variance Σ_j T_f(i,j)² Var(e_S,j).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/io/sensor.hpp"
#include "cfid/model/error_box.hpp"
#include "cfid/model/wrench.hpp"
#include "cfid/online/monte_carlo.hpp"
#include "common/random.hpp"
#include "online/sensor_error.hpp"

namespace cfid {
namespace {

// Floating-point slack of the box checks: the samples are ĝ_C + T_f e_S with components of
// order 10, and mapping back with T_f^{-1} rounds at a few ulps of that.
constexpr double kTolerance = 1e-12;
// The statistical checks' acceptance, in standard errors of the estimator (see the file comment).
constexpr double kStandardErrors = 5.0;
constexpr Eigen::Index kSamples = 20000;

using Matrix6 = Eigen::Matrix<double, 6, 6>;

// A sensor rotated about a skew axis and offset from C, so that T_f mixes every force component
// into every moment component.
SensorFrame RotatedTranslatedFrame() {
  const Matrix3 R = Eigen::AngleAxisd(0.7, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  return SensorFrame(R, Vector3(3.0, -2.0, 5.0));
}

Wrench SensorBounds() { return (Wrench() << 0.5, 0.4, 0.3, 0.02, 0.03, 0.04).finished(); }
Wrench CBounds() { return (Wrench() << 0.0445, 0.0563, 0.0458, 1.3609, 1.7165, 1.7192).finished(); }
Wrench Sigmas() { return (Wrench() << 0.1, 0.2, 0.05, 0.004, 0.002, 0.006).finished(); }
Wrench Reading() { return (Wrench() << -2.3763, -0.9345, -38.9998, 2.3798, 11.4358, 8.1665).finished(); }

Matrix6 DefaultQ(const ErrorBox& box) {
  return box.half_widths().cwiseAbs2().cwiseInverse().asDiagonal();
}

// Bounds in the sensor frame: uniform errors in S, mapped to C.
SensorModel SensorBoundsModel() {
  const SensorFrame frame = RotatedTranslatedFrame();
  const ErrorBox box = ErrorBox::FromSensorBounds(frame, SensorBounds());
  // Fields in declaration order: frame, box, bounds_S, sigma, Q.
  return SensorModel{frame, box, SensorBounds(), std::nullopt, DefaultQ(box)};
}

// Bounds given directly in C (the paper's Table 2): uniform errors in the C box.
SensorModel CBoundsModel() {
  const SensorFrame frame = RotatedTranslatedFrame();
  const ErrorBox box = ErrorBox::FromCBounds(CBounds());
  return SensorModel{frame, box, std::nullopt, std::nullopt, DefaultQ(box)};
}

// Sensor-frame bounds and Gaussian sigmas: Gaussian errors in S, mapped to C.
SensorModel GaussianModel() {
  SensorModel model = SensorBoundsModel();
  model.sigma = Sigmas();
  return model;
}

// Whether two drawn sets hold bit-identical samples.
bool BitIdentical(const MonteCarloSet& a, const MonteCarloSet& b) {
  if (a.size() != b.size()) return false;
  for (int i = 0; i < 6; ++i) {
    const auto bytes = static_cast<std::size_t>(a.size()) * sizeof(double);
    if (std::memcmp(a.component(i), b.component(i), bytes) != 0) return false;
  }
  return true;
}

// How many sample positions k have a sample equal in every component in both sets.
Eigen::Index EqualSamples(const MonteCarloSet& a, const MonteCarloSet& b) {
  Eigen::Index equal = 0;
  for (Eigen::Index k = 0; k < std::min(a.size(), b.size()); ++k) {
    if (a.sample(k) == b.sample(k)) ++equal;
  }
  return equal;
}

// Mean of e and of e² (component-wise) of the errors `error(k)`, k < set.size().
template <typename ErrorOf>
void Moments(const MonteCarloSet& set, ErrorOf error, Wrench& mean, Wrench& mean_square) {
  mean.setZero();
  mean_square.setZero();
  for (Eigen::Index k = 0; k < set.size(); ++k) {
    const Wrench e = error(set.sample(k));
    mean += e;
    mean_square += e.cwiseAbs2();
  }
  mean /= static_cast<double>(set.size());
  mean_square /= static_cast<double>(set.size());
}

TEST(MonteCarloSetTest, SameSeedGivesSameSamples) {
  for (const SensorModel& model : {SensorBoundsModel(), CBoundsModel(), GaussianModel()}) {
    MonteCarloSet a(1000);
    MonteCarloSet b(1000);
    a.Draw(model, Reading(), 1000, 42);
    b.Draw(model, Reading(), 1000, 42);
    ASSERT_EQ(a.size(), 1000);
    EXPECT_TRUE(BitIdentical(a, b));
    // Draw reuses the storage: a second draw into a used set, after a different seed, repeats.
    a.Draw(model, Reading(), 1000, 7);
    a.Draw(model, Reading(), 1000, 42);
    EXPECT_TRUE(BitIdentical(a, b));
  }
}

// The block-tempered engine is std::mt19937_64, output for output, whether read one at a time or
// in blocks of any length (across the 312-word state's regenerations, at every offset).
TEST(MersenneTwister64Test, IsTheStandardEngine) {
  for (std::uint64_t seed : {0ULL, 1ULL, 5489ULL, 0x9e3779b97f4a7c15ULL, ~0ULL}) {
    std::mt19937_64 standard(seed);
    internal::MersenneTwister64 engine(seed);
    std::vector<std::uint64_t> block;
    for (std::size_t n = 1; n < 700; n = n * 3 + 1) {
      EXPECT_EQ(engine(), standard()) << "seed " << seed;
      block.resize(n);
      engine.Fill(block.data(), n);
      for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(block[k], standard()) << "seed " << seed << ", block " << n;
    }
  }
  // The standard's own check: the 10000th output of the default-seeded engine.
  internal::MersenneTwister64 engine(5489);
  std::vector<std::uint64_t> outputs(10000);
  engine.Fill(outputs.data(), outputs.size());
  EXPECT_EQ(outputs.back(), 9981545732273789042ULL);
}

TEST(RandomStreamTest, BulkUniformsAreTheOneAtATimeStream) {
  internal::RandomStream one(3), bulk(3);
  std::vector<double> values(1000);
  bulk.UniformSymmetric(values.data(), values.size());
  for (double v : values) EXPECT_EQ(v, one.UniformSymmetric());
  EXPECT_EQ(bulk.Uniform(), one.Uniform());  // and the streams go on together
}

// The Monte Carlo set's bulk draw is DrawSensorError called once per sample, bit for bit, for
// each of the three error models.
TEST(MonteCarloSetTest, BulkDrawIsTheOneAtATimeDraw) {
  for (const SensorModel& model : {SensorBoundsModel(), CBoundsModel(), GaussianModel()}) {
    const ForceTransform T_f = model.frame.force_transform();
    internal::RandomStream one(11), bulk(11);
    Eigen::Matrix<double, 6, Eigen::Dynamic> errors(6, 300);
    internal::DrawSensorErrors(model, T_f, bulk, errors.data(), errors.cols());
    for (Eigen::Index k = 0; k < errors.cols(); ++k) {
      const Wrench expected = internal::DrawSensorError(model, T_f, one);
      ASSERT_EQ(Wrench(errors.col(k)), expected) << "sample " << k;
    }
    MonteCarloSet set(1000);
    set.Draw(model, Reading(), 1000, 42);
    internal::RandomStream stream(42);
    const Wrench g_C = model.frame.ToC(Reading());
    for (Eigen::Index k = 0; k < set.size(); ++k) {
      ASSERT_EQ(set.sample(k), Wrench(g_C + internal::DrawSensorError(model, T_f, stream))) << "sample " << k;
    }
  }
}

// The bounding box and the finiteness, against a plain scan, for sizes around the vector width
// and a non-finite value at every position class (first, inside a vector block, in the tail).
TEST(MonteCarloSetTest, BoundsAreTheSamplesSmallestAndLargest) {
  for (Eigen::Index n : {1, 2, 3, 7, 8, 9, 15, 16, 17, 33, 100}) {
    Eigen::Matrix<double, 6, Eigen::Dynamic> samples(6, n);
    for (Eigen::Index k = 0; k < n; ++k) {
      for (int i = 0; i < 6; ++i) samples(i, k) = std::sin(static_cast<double>(7 * k + 13 * i + 1)) * (i + 1);
    }
    const MonteCarloSet set = MonteCarloSet::FromSamples(samples);
    EXPECT_TRUE(set.finite());
    EXPECT_EQ(set.lower(), Wrench(samples.rowwise().minCoeff())) << n;
    EXPECT_EQ(set.upper(), Wrench(samples.rowwise().maxCoeff())) << n;
    for (Eigen::Index at : {Eigen::Index{0}, n / 2, n - 1}) {
      for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                         -std::numeric_limits<double>::infinity()}) {
        Eigen::Matrix<double, 6, Eigen::Dynamic> with_bad = samples;
        with_bad(static_cast<int>(at % 6), at) = bad;
        EXPECT_FALSE(MonteCarloSet::FromSamples(with_bad).finite()) << n << " " << at << " " << bad;
      }
    }
  }
}

TEST(MonteCarloSetTest, SampleAndComponentAgree) {
  MonteCarloSet set(100);
  set.Draw(SensorBoundsModel(), Reading(), 50, 1);
  ASSERT_EQ(set.size(), 50);
  for (Eigen::Index k = 0; k < set.size(); ++k) {
    for (int i = 0; i < 6; ++i) EXPECT_EQ(set.sample(k)[i], set.component(i)[k]);
  }
}

TEST(MonteCarloSetTest, DifferentSeedsGiveDifferentSamples) {
  for (const SensorModel& model : {SensorBoundsModel(), CBoundsModel(), GaussianModel()}) {
    MonteCarloSet a(1000);
    MonteCarloSet b(1000);
    a.Draw(model, Reading(), 1000, 1);
    b.Draw(model, Reading(), 1000, 2);
    EXPECT_EQ(EqualSamples(a, b), 0);
  }
}

TEST(MonteCarloSetTest, ReadingSeedIsReproducibleAndSeparatesReadings) {
  EXPECT_EQ(ReadingSeed(5, 3), ReadingSeed(5, 3));
  EXPECT_NE(ReadingSeed(5, 0), ReadingSeed(5, 1));
  EXPECT_NE(ReadingSeed(5, 0), ReadingSeed(6, 0));
  // Nearby (seed, index) pairs must not collide, e.g. by a plain seed + index.
  EXPECT_NE(ReadingSeed(5, 1), ReadingSeed(6, 0));
  EXPECT_NE(ReadingSeed(0, 0), ReadingSeed(1, 1));
  EXPECT_NE(ReadingSeed(5, 0), 5u);

  const SensorModel model = SensorBoundsModel();
  MonteCarloSet first(1000);
  MonteCarloSet second(1000);
  MonteCarloSet other_seed(1000);
  first.Draw(model, Reading(), 1000, ReadingSeed(5, 0));
  second.Draw(model, Reading(), 1000, ReadingSeed(5, 1));
  other_seed.Draw(model, Reading(), 1000, ReadingSeed(6, 0));
  EXPECT_EQ(EqualSamples(first, second), 0);
  EXPECT_EQ(EqualSamples(first, other_seed), 0);
  MonteCarloSet again(1000);
  again.Draw(model, Reading(), 1000, ReadingSeed(5, 1));
  EXPECT_TRUE(BitIdentical(second, again));
}

// Bounds in S (SensorModel::bounds_S set) on a rotated, translated sensor: every sample's error,
// mapped back to S, lies in the sensor box |T_f^{-1}(x - ĝ_C)| <= δg_S, and the errors fill it.
TEST(MonteCarloSetTest, SensorBoundsKeepErrorsInTheSensorBox) {
  const SensorModel model = SensorBoundsModel();
  const Wrench g_hat_C = model.frame.ToC(Reading());
  const Wrench bounds = SensorBounds();
  MonteCarloSet set(kSamples);
  set.Draw(model, Reading(), kSamples, 2024);
  Wrench largest = Wrench::Zero();  // largest |e_S| / δg_S seen
  for (Eigen::Index k = 0; k < set.size(); ++k) {
    const Wrench e_S = model.frame.ToSensor(set.sample(k) - g_hat_C);
    for (int i = 0; i < 6; ++i) {
      ASSERT_LE(std::abs(e_S[i]), bounds[i] + kTolerance) << "sample " << k << " component " << i;
      largest[i] = std::max(largest[i], std::abs(e_S[i]) / bounds[i]);
    }
    // Then also inside the (larger) C box |T_f| δg_S, which the identifier's LPs use.
    ASSERT_LE(((set.sample(k) - g_hat_C).cwiseAbs() - model.box.half_widths()).maxCoeff(),
              kTolerance)
        << "sample " << k;
  }
  // Uniform on the box: with N = 20000 the largest of N values of |u| (u uniform on (-1, 1))
  // is below 0.999 with probability 0.999^20000 ≈ 2e-9.
  for (int i = 0; i < 6; ++i) EXPECT_GT(largest[i], 0.999) << "component " << i;
}

// The S-frame check above discriminates: the C box |T_f| δg_S is only an outer bound of the
// mapped sensor box (on this rotated, translated sensor its volume is many times larger), so the
// same box drawn in C instead (bounds_S empty) puts most samples outside the S box.
TEST(MonteCarloSetTest, SensorBoundsAreNotDrawnInTheCBox) {
  SensorModel in_C = SensorBoundsModel();
  in_C.bounds_S.reset();  // same C box |T_f| δg_S, but drawn in C
  const Wrench g_hat_C = in_C.frame.ToC(Reading());
  MonteCarloSet set(kSamples);
  set.Draw(in_C, Reading(), kSamples, 2024);
  Eigen::Index outside_S_box = 0;
  for (Eigen::Index k = 0; k < set.size(); ++k) {
    const Wrench e_S = in_C.frame.ToSensor(set.sample(k) - g_hat_C);
    if ((e_S.cwiseAbs() - SensorBounds()).maxCoeff() > kTolerance) ++outside_S_box;
  }
  EXPECT_GT(outside_S_box, kSamples / 2);
}

// Bounds given in C (bounds_S empty): every sample lies in the C box and the errors fill it.
TEST(MonteCarloSetTest, CBoundsKeepSamplesInTheCBox) {
  const SensorModel model = CBoundsModel();
  const Wrench g_hat_C = model.frame.ToC(Reading());
  const Wrench bounds = CBounds();
  MonteCarloSet set(kSamples);
  set.Draw(model, Reading(), kSamples, 99);
  Wrench largest = Wrench::Zero();
  for (Eigen::Index k = 0; k < set.size(); ++k) {
    const Wrench e_C = set.sample(k) - g_hat_C;
    for (int i = 0; i < 6; ++i) {
      ASSERT_LE(std::abs(e_C[i]), bounds[i] + kTolerance) << "sample " << k << " component " << i;
      largest[i] = std::max(largest[i], std::abs(e_C[i]) / bounds[i]);
    }
  }
  for (int i = 0; i < 6; ++i) EXPECT_GT(largest[i], 0.999) << "component " << i;
}

// Uniform errors in S: mean 0 and E[e_S²] = δg_S²/3 in S; sample mean ĝ_C in C.
TEST(MonteCarloSetTest, SensorBoundsGiveUniformMomentsInS) {
  const SensorModel model = SensorBoundsModel();
  const Wrench g_hat_C = model.frame.ToC(Reading());
  const Wrench a = SensorBounds();
  MonteCarloSet set(kSamples);
  set.Draw(model, Reading(), kSamples, 31337);
  const double n = static_cast<double>(kSamples);

  Wrench mean_S, mean_square_S;
  Moments(set, [&](const Wrench& x) { return model.frame.ToSensor(x - g_hat_C); }, mean_S,
          mean_square_S);
  for (int i = 0; i < 6; ++i) {
    SCOPED_TRACE("component " + std::to_string(i));
    EXPECT_NEAR(mean_S[i], 0.0, kStandardErrors * a[i] / std::sqrt(3 * n));
    EXPECT_NEAR(mean_square_S[i], a[i] * a[i] / 3,
                kStandardErrors * a[i] * a[i] * std::sqrt(4 / (45 * n)));
  }

  // The mean in C: e_C = T_f e_S has Var(e_C,i) = Σ_j T_f(i,j)² a_j²/3.
  const ForceTransform T_f = model.frame.force_transform();
  const Wrench variance_C = T_f.cwiseAbs2() * (a.cwiseAbs2() / 3);
  Wrench mean_C, mean_square_C;
  Moments(set, [&](const Wrench& x) { return Wrench(x - g_hat_C); }, mean_C, mean_square_C);
  for (int i = 0; i < 6; ++i) {
    SCOPED_TRACE("component " + std::to_string(i));
    EXPECT_NEAR(mean_C[i], 0.0, kStandardErrors * std::sqrt(variance_C[i] / n));
  }
}

// Uniform errors in the C box: mean ĝ_C and E[e_C²] = δg_C²/3.
TEST(MonteCarloSetTest, CBoundsGiveUniformMomentsInC) {
  const SensorModel model = CBoundsModel();
  const Wrench g_hat_C = model.frame.ToC(Reading());
  const Wrench a = CBounds();
  MonteCarloSet set(kSamples);
  set.Draw(model, Reading(), kSamples, 8);
  const double n = static_cast<double>(kSamples);
  Wrench mean, mean_square;
  Moments(set, [&](const Wrench& x) { return Wrench(x - g_hat_C); }, mean, mean_square);
  for (int i = 0; i < 6; ++i) {
    SCOPED_TRACE("component " + std::to_string(i));
    EXPECT_NEAR(mean[i], 0.0, kStandardErrors * a[i] / std::sqrt(3 * n));
    EXPECT_NEAR(mean_square[i], a[i] * a[i] / 3,
                kStandardErrors * a[i] * a[i] * std::sqrt(4 / (45 * n)));
  }
}

// Gaussian errors in S (sigma set): mean 0 and standard deviation sigma, component-wise.
TEST(MonteCarloSetTest, SigmaGivesGaussianErrorsInS) {
  const SensorModel model = GaussianModel();
  const Wrench g_hat_C = model.frame.ToC(Reading());
  const Wrench sigma = Sigmas();
  MonteCarloSet set(kSamples);
  set.Draw(model, Reading(), kSamples, 123);
  const double n = static_cast<double>(kSamples);
  Wrench mean, mean_square;
  Moments(set, [&](const Wrench& x) { return model.frame.ToSensor(x - g_hat_C); }, mean,
          mean_square);
  for (int i = 0; i < 6; ++i) {
    SCOPED_TRACE("component " + std::to_string(i));
    EXPECT_NEAR(mean[i], 0.0, kStandardErrors * sigma[i] / std::sqrt(n));
    EXPECT_NEAR(mean_square[i], sigma[i] * sigma[i],
                kStandardErrors * sigma[i] * sigma[i] * std::sqrt(2 / n));
  }
  // Gaussian, not uniform: the kurtosis E[e⁴]/E[e²]² is 3 for a Gaussian and 1.8 for a uniform;
  // the sample kurtosis of a Gaussian has standard error sqrt(24 / N) ≈ 0.035 at N = 20000.
  Wrench fourth = Wrench::Zero();
  for (Eigen::Index k = 0; k < set.size(); ++k) {
    fourth += model.frame.ToSensor(set.sample(k) - g_hat_C).array().pow(4).matrix();
  }
  fourth /= n;
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(fourth[i] / (mean_square[i] * mean_square[i]), 3.0,
                kStandardErrors * std::sqrt(24 / n))
        << "component " << i;
  }
}

// Gaussian errors are independent between components: the S-frame correlation of two
// components has standard error 1/sqrt(N).
TEST(MonteCarloSetTest, SigmaErrorsAreUncorrelatedInS) {
  const SensorModel model = GaussianModel();
  const Wrench g_hat_C = model.frame.ToC(Reading());
  const Wrench sigma = Sigmas();
  MonteCarloSet set(kSamples);
  set.Draw(model, Reading(), kSamples, 5);
  Matrix6 products = Matrix6::Zero();
  for (Eigen::Index k = 0; k < set.size(); ++k) {
    const Wrench e = model.frame.ToSensor(set.sample(k) - g_hat_C).cwiseQuotient(sigma);
    products += e * e.transpose();
  }
  products /= static_cast<double>(kSamples);
  for (int i = 0; i < 6; ++i) {
    for (int j = i + 1; j < 6; ++j) {
      EXPECT_NEAR(products(i, j), 0.0, kStandardErrors / std::sqrt(static_cast<double>(kSamples)))
          << "components " << i << ", " << j;
    }
  }
}

TEST(MonteCarloSetTest, DrawRejectsCountOutOfRange) {
  const SensorModel model = SensorBoundsModel();
  MonteCarloSet set(10);
  EXPECT_THROW(set.Draw(model, Reading(), 11, 0), Error);
  EXPECT_THROW(set.Draw(model, Reading(), 0, 0), Error);
  EXPECT_THROW(set.Draw(model, Reading(), -1, 0), Error);
  MonteCarloSet empty;
  EXPECT_THROW(empty.Draw(model, Reading(), 1, 0), Error);
  // The bounds themselves are accepted.
  EXPECT_NO_THROW(set.Draw(model, Reading(), 10, 0));
  EXPECT_EQ(set.size(), 10);
  EXPECT_NO_THROW(set.Draw(model, Reading(), 1, 0));
  EXPECT_EQ(set.size(), 1);
}

}  // namespace
}  // namespace cfid

namespace cfid {
namespace {

// NoiseCovariance (sensor.hpp), which the specific method whitens by, is the covariance of the
// errors Draw actually adds, for every noise model: each entry within 5 standard errors of the
// sample covariance over 200,000 errors (the standard error of a covariance estimate is at most
// sqrt(Σ_ii Σ_jj (1 + ρ²) / N) <= sqrt(2 Σ_ii Σ_jj / N)).
TEST(MonteCarloSetTest, NoiseCovarianceIsTheCovarianceOfTheDrawnErrors) {
  constexpr Eigen::Index kMany = 200000;
  for (const SensorModel& model : {SensorBoundsModel(), CBoundsModel(), GaussianModel()}) {
    const Matrix6 expected = NoiseCovariance(model);
    MonteCarloSet set(kMany);
    set.Draw(model, Reading(), kMany, 99);
    const Wrench g_C = model.frame.ToC(Reading());
    Matrix6 sample = Matrix6::Zero();
    for (Eigen::Index k = 0; k < kMany; ++k) {
      const Wrench e = set.sample(k) - g_C;
      sample += e * e.transpose();
    }
    sample /= static_cast<double>(kMany);
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        const double se = std::sqrt(2 * expected(i, i) * expected(j, j) / kMany);
        EXPECT_NEAR(sample(i, j), expected(i, j), kStandardErrors * se) << i << "," << j;
      }
    }
  }
}

}  // namespace
}  // namespace cfid
