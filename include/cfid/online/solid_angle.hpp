#pragma once
/// @file
/// The size of a cone: the share of the unit sphere of its linear hull that it covers, in a
/// given metric (its solid angle within its hull). The identifier's prior spreads a formation's
/// contact wrenches evenly over the directions of its cone, so that of two cones one inside the
/// other the smaller one has the larger density (docs/identification.md).

#include <cstdint>

#include "cfid/model/cone.hpp"
#include "cfid/online/distance.hpp"

namespace cfid {

/// A cone's solid angle within its linear hull, as a share of the hull's unit sphere.
struct SolidAngle {
  /// The dimension k of the cone's linear hull.
  int dimension = 0;
  /// `Ω / |S^{k-1}|`, in (0, 1]: 2^-k for an orthant, α / 2π for a planar wedge of angle α, 1/2
  /// for a ray (k = 1, the sphere S^0 being two points).
  double fraction = 0;
  /// The Monte Carlo standard error of `fraction` (0 when it is exact; `fraction` itself when
  /// no direction landed in the cone).
  double standard_error = 0;
};

/// The surface measure `|S^{k-1}| = 2 π^{k/2} / Γ(k/2)` of the unit sphere of R^k (2 for k = 1).
[[nodiscard]] double UnitSphereArea(int k);

/// Estimates the solid angle of `K = { H c : c >= 0 }` within its linear hull, in the metric
/// `‖w‖² = w^T metric w`, from `directions` directions drawn from a seeded proposal and tested
/// by the batched face-form kernel (BatchedFaceForm::SumContained).
///
/// In whitened coordinates `z = L^T w` (`L L^T = metric`), restricted to the hull: a cone whose
/// generators all lie within 84.3° (cos 0.1) of a direction μ (the centre of the smallest cap
/// that holds them) is sampled by its gnomonic projection (directions `μ + t`, t Gaussian on the
/// tangent plane with the mean and half the covariance of the generators' projections), each
/// weighted by its exact density, so that a narrow cone costs as little as a wide one. A wider
/// cone is first estimated from a quarter of the directions drawn uniformly on the sphere; if
/// they find it in 5% of the sphere or more, or if it reaches beyond 89.4° (cos 0.01) of μ,
/// uniform directions estimate it, else the gnomonic proposal does. The estimate is unbiased,
/// and never 0: a cone that no direction lands in counts as holding the direction of least
/// weight, with a standard error equal to that fraction.
/// @param face K's face form (its dimension is the hull's)
/// @param metric symmetric positive definite
/// @param directions the sample size, >= 16
/// @throws cfid::Error if `directions` is below 16 or `metric` is not positive definite.
[[nodiscard]] SolidAngle EstimateSolidAngle(const SpanForm& span, const FaceForm& face,
                                            const Weight& metric, int directions,
                                            std::uint64_t seed);

}  // namespace cfid
