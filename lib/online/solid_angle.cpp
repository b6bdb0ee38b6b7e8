#include "cfid/online/solid_angle.hpp"

#include <cmath>
#include <algorithm>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "cfid/common/error.hpp"
#include "cfid/online/membership.hpp"
#include "cfid/online/monte_carlo.hpp"
#include "common/random.hpp"

namespace cfid {
namespace {

constexpr int kMinDirections = 16;
// The gnomonic proposal needs every generator in the open hemisphere about its centre; closer
// than this to its rim, the tangent plane stretches too far, and directions are drawn uniformly.
constexpr double kMinCosine = 0.01;
// A cone whose generators all lie within 84° of the centre is narrow: the gnomonic proposal
// always does better than uniform directions there.
constexpr double kNarrowCosine = 0.1;
// A wider cone is first estimated with a 1/kPilotShare of the directions drawn uniformly; if it
// holds this share of them, uniform directions estimate it (their relative error is then below
// 7% with 4096 directions).
constexpr int kPilotShare = 4;
constexpr double kUniformEnough = 0.05;
constexpr std::uint64_t kPilotStream = 0x50494c4f54ULL;  // "PILOT"
// Iterations of the smallest-cap centre.
constexpr int kCapIterations = 200;
// The proposal's covariance, relative to that of the generators' gnomonic projections.
constexpr double kProposalShrink = 0.5;
// A direction is in the hull up to rounding; this (whitened) distance to it still counts.
constexpr double kHullTolerance = 1e-9;

}  // namespace

double UnitSphereArea(int k) {
  CFID_DEMAND(k >= 1);
  return 2 * std::pow(M_PI, 0.5 * k) / std::tgamma(0.5 * k);
}

namespace {

// Directions in the cone's hull (as readings g = -w, the kernel's convention) and their
// importance weights, each already divided by the sphere's measure.
struct Directions {
  Eigen::Matrix<double, 6, Eigen::Dynamic> readings;
  std::vector<double> weights;
};

// The centre of the smallest cap of the sphere that holds the unit columns of G, as the
// direction of the centre of their smallest enclosing ball (Badoiu and Clarkson's iteration from
// their mean), or their mean when that holds them with a larger least cosine: the direction the
// gnomonic proposal is taken about, as far as can be from the cone's farthest generator.
Eigen::VectorXd CapCentre(const Eigen::MatrixXd& G) {
  const Eigen::VectorXd mean = G.rowwise().mean();
  Eigen::VectorXd centre = mean;
  for (int i = 1; i <= kCapIterations; ++i) {
    Eigen::Index farthest = 0;
    (G.colwise() - centre).colwise().squaredNorm().maxCoeff(&farthest);
    centre += (G.col(farthest) - centre) / (i + 1);
  }
  auto least_cosine = [&](const Eigen::VectorXd& u) { return (u.normalized().transpose() * G).minCoeff(); };
  if (centre.norm() == 0 || (mean.norm() > 0 && least_cosine(mean) >= least_cosine(centre))) return mean.normalized();
  return centre.normalized();
}

// How directions are drawn.
enum class Proposal { kGnomonic, kUniform };

// The generators as unit vectors in whitened hull coordinates, and the hull's basis.
struct HullGenerators {
  Eigen::MatrixXd basis;  // 6 x k, whitened, orthonormal
  Eigen::MatrixXd unit;   // k x K
};

HullGenerators InHull(const SpanForm& span, int k, const Eigen::Matrix<double, 6, 6>& Lt) {
  const Eigen::MatrixXd Z = Lt * span.generators;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Z, Eigen::ComputeThinU);
  HullGenerators h{svd.matrixU().leftCols(k), Eigen::MatrixXd()};
  h.unit = h.basis.transpose() * Z;
  h.unit.colwise().normalize();
  return h;
}

// The least cosine between a generator and the gnomonic proposal's centre.
double LeastCosine(const SpanForm& span, int k, const Weight& metric) {
  const HullGenerators h = InHull(span, k, Eigen::LLT<Weight>(metric).matrixU());
  return (CapCentre(h.unit).transpose() * h.unit).minCoeff();
}

Directions Draw(const SpanForm& span, int k, const Weight& metric, int directions, std::uint64_t seed,
                Proposal proposal) {
  const Eigen::Matrix<double, 6, 6> Lt = Eigen::LLT<Weight>(metric).matrixU();  // ‖w‖ = ‖L^T w‖
  const HullGenerators h = InHull(span, k, Lt);
  const Eigen::MatrixXd& basis = h.basis;
  const Eigen::MatrixXd& G = h.unit;
  const Eigen::VectorXd mean = CapCentre(G);

  internal::RandomStream random(seed);
  Directions d{Eigen::Matrix<double, 6, Eigen::Dynamic>(6, directions),
               std::vector<double>(static_cast<std::size_t>(directions), 1.0)};
  const Eigen::Matrix<double, 6, 6> to_wrench = Lt.inverse();
  const double sphere = UnitSphereArea(k);
  if (proposal == Proposal::kGnomonic) {
    // Gnomonic proposal: t on the tangent plane at `mean`, u = (mean + t) / |mean + t|, whose
    // surface element is dt / (1 + |t|²)^{k/2}.
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(mean).householderQ();
    const Eigen::MatrixXd tangent = Q.rightCols(k - 1);
    Eigen::MatrixXd T(k - 1, G.cols());
    for (Eigen::Index l = 0; l < G.cols(); ++l) T.col(l) = tangent.transpose() * (G.col(l) / mean.dot(G.col(l)));
    const Eigen::VectorXd centre = T.rowwise().mean();
    const Eigen::MatrixXd spread = T.colwise() - centre;
    Eigen::MatrixXd covariance = spread * spread.transpose() / static_cast<double>(G.cols());
    // Half the generators' spread: the section is the hull of their projections, and a uniform
    // distribution over a polygon or simplex spreads less than its vertices (measured best among
    // 0.15 to 1 times, and better than Student-t proposals, on orthants and pyramids).
    covariance *= kProposalShrink;
    covariance.diagonal().array() += 1e-12 + 1e-6 * covariance.trace() / (k - 1);
    const Eigen::LLT<Eigen::MatrixXd> factor(covariance);
    CFID_DEMAND(factor.info() == Eigen::Success);
    const Eigen::MatrixXd L = factor.matrixL();
    const double log_normaliser = 0.5 * (k - 1) * std::log(2 * M_PI) + L.diagonal().array().log().sum();
    Eigen::MatrixXd xi(k - 1, directions);
    for (int s = 0; s < directions; ++s) {
      for (int i = 0; i < k - 1; ++i) xi(i, s) = random.Gaussian();
    }
    const Eigen::MatrixXd t = (L * xi).colwise() + centre;
    const Eigen::ArrayXd stretch = 1 + t.colwise().squaredNorm().transpose().array();
    const Eigen::ArrayXd log_density = -log_normaliser - 0.5 * xi.colwise().squaredNorm().transpose().array();
    const Eigen::ArrayXd weights = (-log_density - 0.5 * k * stretch.log()).exp() / sphere;
    std::copy(weights.data(), weights.data() + directions, d.weights.begin());
    Eigen::MatrixXd u = (tangent * t).colwise() + mean;
    u.array().rowwise() /= stretch.sqrt().transpose();
    d.readings = -(to_wrench * (basis * u));
  } else {
    Eigen::MatrixXd xi(k, directions);
    for (int s = 0; s < directions; ++s) {
      for (int i = 0; i < k; ++i) xi(i, s) = random.Gaussian();
    }
    xi.colwise().normalize();
    d.readings = -(to_wrench * (basis * xi));
  }
  return d;
}

void CheckArguments(const Weight& metric, int directions) {
  CFID_THROW_UNLESS(directions >= kMinDirections,
                    "the solid angle needs at least " + std::to_string(kMinDirections) +
                        " directions (got " + std::to_string(directions) + ")");
  CFID_THROW_UNLESS(Eigen::LLT<Weight>(metric).info() == Eigen::Success,
                    "the metric must be positive definite");
}

// The estimate from Σ w and Σ w² over the directions inside. A cone no direction landed in
// counts as holding the direction of least weight, so that the fraction is never 0: an upper
// bound of the order of the estimate's resolution, whose standard error is taken as the
// fraction itself (unknown to within its own size), so that the caller knows to refine it.
SolidAngle FromSums(int k, double sum, double sum_of_squares, const std::vector<double>& weights) {
  const int directions = static_cast<int>(weights.size());
  SolidAngle result;
  result.dimension = k;
  if (sum > 0) {
    result.fraction = sum / directions;
    result.standard_error =
        std::sqrt(std::max(0.0, sum_of_squares / directions - result.fraction * result.fraction) / directions);
  } else {
    result.fraction = *std::min_element(weights.begin(), weights.end()) / directions;
    result.standard_error = result.fraction;
  }
  return result;
}

}  // namespace

SolidAngle EstimateSolidAngle(const SpanForm& span, const FaceForm& face, const Weight& metric,
                              int directions, std::uint64_t seed) {
  CheckArguments(metric, directions);
  const int k = face.dimension();
  if (k == 1) return SolidAngle{1, 0.5, 0.0};  // a ray: one of the two points of S^0
  const WeightedHull hull(span.generators, metric, k);
  const BatchedFaceForm kernel(face, hull, Wrench::Zero(), kHullTolerance);
  auto estimate = [&](int count, std::uint64_t stream, Proposal proposal) {
    const Directions d = Draw(span, k, metric, count, stream, proposal);
    const BatchedFaceForm::WeightedCount inside =
        kernel.SumContained(MonteCarloSet::FromSamples(d.readings), d.weights.data());
    return FromSums(k, inside.sum, inside.sum_of_squares, d.weights);
  };
  // A narrow cone: the gnomonic proposal. A wide one: uniform directions if a pilot finds it
  // often enough (then they estimate it better), else the gnomonic proposal if the cone lies
  // in an open hemisphere.
  const double least_cosine = LeastCosine(span, k, metric);
  if (least_cosine > kNarrowCosine) return estimate(directions, seed, Proposal::kGnomonic);
  const SolidAngle pilot = estimate(directions / kPilotShare, seed ^ kPilotStream, Proposal::kUniform);
  const bool uniform = least_cosine <= kMinCosine || pilot.fraction >= kUniformEnough;
  return estimate(directions, seed, uniform ? Proposal::kUniform : Proposal::kGnomonic);
}

}  // namespace cfid
