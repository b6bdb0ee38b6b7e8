#pragma once
/// @file
/// The specific method's model (docs/identification.md, "The model"): the prior over a
/// formation's contact wrenches as a mixture over the cones that carry its load, the density
/// of a wrench spread evenly over a cone's directions, and the goodness of fit of a reading.

#include <cstddef>
#include <utility>
#include <vector>

namespace cfid {

/// `P(X >= x)` for X chi-square distributed with `dof` degrees of freedom, 1 <= dof <= 6, in
/// closed form (series of e^{-x/2} and erfc). 1 for x <= 0.
[[nodiscard]] double ChiSquareUpperTail(int dof, double x);

/// The degrees of freedom of a reading's whitened residual to a cone of dimension `dimension`
/// (0..6): `6 - dimension`, and 1 for a full-dimensional cone (a reading outside it is off by
/// the distance to its nearest facet, one direction).
[[nodiscard]] int ResidualDegreesOfFreedom(int dimension);

/// How a formation's load is shared among its contacts, a priori.
struct LoadPrior {
  /// η₁: the probability that one contact, any of the formation's n equally, carries all of it.
  double single_contact = 0;
  /// η₂: the probability that one contact, any of the n equally, carries most of it, the others
  /// together at most the library's dominant share of its normal force (its dominant-contact
  /// cone, MakeDominantSpanForm).
  double dominant_contact = 0;
  /// q: otherwise, the probability that each contact, independently, carries none (at least one
  /// carries some).
  double unloaded = 0;
};

/// One cone of a formation's prior mixture and its weight.
struct MixtureTerm {
  std::size_t component = 0;
  double weight = 0;
};

/// The prior of a formation with n = `contacts.size()` contacts as a mixture of the cones that
/// carry its load. With n = 1, the formation's own cone `own` alone. Otherwise each contact
/// alone (`contacts[j]`, the cone of contact j) with weight η₁ / n; each contact's
/// dominant-contact cone (`dominant[j]`) with η₂ / n; each formation strictly inside it
/// (`nested`: its cone and its number of contacts m) with
/// `(1 - η₁ - η₂) q^u (1 - q)^(n-u) / (1 - q^n)`, u = max(1, n - m) the contacts it leaves
/// unloaded; the own cone with the rest. If the nested weights would leave the own cone less than
/// `(1 - η₁ - η₂)(1 - q)^n / (1 - q^n)` (all contacts loaded), they are scaled down to leave it
/// that. Terms on the same cone are merged; the weights sum to 1.
/// @pre 0 <= η₁, 0 <= η₂, η₁ + η₂ < 1, 0 <= q < 1, `contacts` non-empty, `dominant` parallel
///   to it when n >= 2.
[[nodiscard]] std::vector<MixtureTerm> LoadMixture(const LoadPrior& prior, std::size_t own,
                                                   const std::vector<std::size_t>& contacts,
                                                   const std::vector<std::size_t>& dominant,
                                                   const std::vector<std::pair<std::size_t, int>>& nested);

/// The log of the density of a wrench spread evenly over the directions of a cone of dimension
/// k whose SolidAngle is `fraction` of its hull's unit sphere: `-log |S^{k-1}| - log fraction`
/// (the radial part is LogRadialDensity's).
/// @pre 1 <= dimension <= 6, fraction > 0.
[[nodiscard]] double LogConeDensity(int dimension, double fraction);

/// `log V_m(h)`, the log volume of the m-ball of radius h (0 for m = 0): under bounded noise,
/// the ball within a cone's hull whose uniform points measure the slice of the error box
/// (HullSlice, radius √18 in whitened units).
/// @pre 0 <= m <= 6, h > 0.
[[nodiscard]] double LogBallVolume(int m, double h);

/// `log` of the standard Gaussian density in m dimensions at distance d:
/// `-d²/2 - (m/2) log 2π`.
[[nodiscard]] double LogGaussianDensity(int m, double d);

/// The log density of the scale-invariant radial prior on a k-dimensional cone at whitened norm
/// r, up to a constant common to all cones: `-k log max(r, 1)` (the density `1/r` of log r,
/// spread over the `r^(k-1)` of the sphere of radius r; below one noise standard deviation a
/// reading carries no scale).
[[nodiscard]] double LogRadialDensity(int dimension, double norm);

/// The closed form that stands in for a cone's likelihood when the Monte Carlo set meets no cone
/// (case `none`): Gaussian noise at whitened distance d from a cone of dimension k, with the
/// density spread as LogConeDensity and LogRadialDensity say:
/// `LogGaussianDensity(6 - k, d) + LogConeDensity(k, fraction) + LogRadialDensity(k, r)`.
[[nodiscard]] double LogClosedFormLikelihood(double d, int dimension, double fraction, double norm);

}  // namespace cfid
