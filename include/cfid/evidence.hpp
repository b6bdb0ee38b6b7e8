#pragma once
/// @file
/// The dimension-aware method's statistics (docs/identification.md, "The specific method"): a
/// goodness of fit with the degrees of freedom a cone leaves free, and the evidence for a
/// formation with a cost per cone dimension, so that of nested formations that fit a reading
/// equally well the most specific (lowest-dimensional) one wins.

namespace cfid {

/// `P(X >= x)` for X chi-square distributed with `dof` degrees of freedom, 1 <= dof <= 6, in
/// closed form (series of e^{-x/2} and erfc). 1 for x <= 0.
[[nodiscard]] double ChiSquareUpperTail(int dof, double x);

/// The degrees of freedom of a reading's whitened residual to a cone of dimension `dimension`
/// (0..6): `6 - dimension`, and 1 for a full-dimensional cone (a reading outside it is off by
/// the distance to its nearest facet, one direction).
[[nodiscard]] int ResidualDegreesOfFreedom(int dimension);

/// λ, the log-evidence cost of one cone dimension for a reading of whitened norm `s`:
/// `max(0, log(s / sqrt(2π)))`. A flat prior on the contact wrench over a ball of radius s (in
/// noise standard deviations) spread over a k-dimensional cone costs `k log s` in log evidence,
/// and the Gaussian integral over those k directions gives back `(k/2) log 2π`.
[[nodiscard]] double DimensionPenalty(double s);

/// The log evidence, up to a constant common to all formations, of a formation whose cone has
/// dimension `dimension` and lies at whitened distance `d` from the reading:
/// `-d²/2 - λ dimension` (Laplace's approximation; docs/identification.md).
[[nodiscard]] double LogEvidence(double d, int dimension, double penalty);

}  // namespace cfid
