#include "cfid/evidence.hpp"

#include <algorithm>
#include <cmath>

#include "cfid/error.hpp"

namespace cfid {

double ChiSquareUpperTail(int dof, double x) {
  CFID_DEMAND(dof >= 1 && dof <= 6);
  if (!(x > 0)) return 1.0;
  const double half = x / 2;
  if (half > 1000) return 0.0;  // below 1e-430: and e^{-h} h^k would be 0 * inf
  // Q(dof/2, x/2): for even dof e^{-h} sum_{j < dof/2} h^j / j!; for odd dof erfc(sqrt(h)) plus
  // e^{-h} sum_{j < (dof-1)/2} h^{j+1/2} / Γ(j + 3/2).
  double sum = 0;
  if (dof % 2 == 0) {
    double term = 1;
    for (int j = 0; j < dof / 2; ++j) {
      sum += term;
      term *= half / (j + 1);
    }
    return std::exp(-half) * sum;
  }
  double term = std::sqrt(half) / std::tgamma(1.5);
  for (int j = 0; j < (dof - 1) / 2; ++j) {
    sum += term;
    term *= half / (j + 1.5);
  }
  return std::erfc(std::sqrt(half)) + std::exp(-half) * sum;
}

int ResidualDegreesOfFreedom(int dimension) {
  CFID_DEMAND(dimension >= 0 && dimension <= 6);
  return std::max(1, 6 - dimension);
}

double DimensionPenalty(double s) {
  return std::max(0.0, std::log(s / std::sqrt(2 * M_PI)));
}

double LogEvidence(double d, int dimension, double penalty) {
  return -0.5 * d * d - penalty * dimension;
}

}  // namespace cfid
