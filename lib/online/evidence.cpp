#include "cfid/online/evidence.hpp"

#include <algorithm>
#include <cmath>

#include "cfid/common/error.hpp"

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

std::vector<MixtureTerm> LoadMixture(const LoadPrior& prior, std::size_t own,
                                     const std::vector<std::size_t>& contacts,
                                     const std::vector<std::size_t>& dominant,
                                     const std::vector<std::pair<std::size_t, int>>& nested) {
  const double eta1 = prior.single_contact, eta2 = prior.dominant_contact, q = prior.unloaded;
  CFID_DEMAND(eta1 >= 0 && eta2 >= 0 && eta1 + eta2 < 1 && q >= 0 && q < 1);
  CFID_DEMAND(!contacts.empty());
  const int n = static_cast<int>(contacts.size());
  if (n == 1) return {MixtureTerm{own, 1.0}};
  CFID_DEMAND(dominant.size() == contacts.size());
  std::vector<MixtureTerm> terms;
  auto add = [&](std::size_t component, double weight) {
    for (MixtureTerm& t : terms) {
      if (t.component == component) {
        t.weight += weight;
        return;
      }
    }
    terms.push_back(MixtureTerm{component, weight});
  };
  for (std::size_t c : contacts) add(c, eta1 / n);
  for (std::size_t c : dominant) add(c, eta2 / n);
  const double rest = 1 - eta1 - eta2;
  const double some_loaded = 1 - std::pow(q, n);
  std::vector<double> nested_weights;
  double nested_sum = 0;
  for (const auto& [component, m] : nested) {
    const int u = std::max(1, n - m);
    nested_weights.push_back(rest * std::pow(q, u) * std::pow(1 - q, n - u) / some_loaded);
    nested_sum += nested_weights.back();
  }
  const double all_loaded = rest * std::pow(1 - q, n) / some_loaded;
  const double available = std::max(0.0, rest - all_loaded);
  const double scale = nested_sum > available ? available / nested_sum : 1.0;
  for (std::size_t k = 0; k < nested.size(); ++k) add(nested[k].first, scale * nested_weights[k]);
  // When the nested weights are scaled down, the own cone gets exactly its floor (a difference
  // would cancel to rounding, even below zero, as q nears 1).
  add(own, scale < 1.0 ? all_loaded : std::max(all_loaded, rest - nested_sum));
  return terms;
}

namespace {

// log Γ(x) for the x <= 4 of dimensions up to 6. Not std::lgamma: it writes the global signgam,
// a data race between threads identifying at once (found by ThreadSanitizer).
double LogGamma(double x) { return std::log(std::tgamma(x)); }

}  // namespace

double LogConeDensity(int dimension, double fraction) {
  CFID_DEMAND(dimension >= 1 && dimension <= 6 && fraction > 0);
  const double log_sphere = std::log(2.0) + 0.5 * dimension * std::log(M_PI) - LogGamma(0.5 * dimension);
  return -log_sphere - std::log(fraction);
}

double LogBallVolume(int m, double h) {
  CFID_DEMAND(m >= 0 && m <= 6 && h > 0);
  return 0.5 * m * std::log(M_PI) + m * std::log(h) - LogGamma(0.5 * m + 1);
}

double LogGaussianDensity(int m, double d) { return -0.5 * d * d - 0.5 * m * std::log(2 * M_PI); }

double LogRadialDensity(int dimension, double norm) {
  return -dimension * std::log(std::max(norm, 1.0));
}

double LogClosedFormLikelihood(double d, int dimension, double fraction, double norm) {
  return LogGaussianDensity(6 - dimension, d) + LogConeDensity(dimension, fraction) +
         LogRadialDensity(dimension, norm);
}

}  // namespace cfid
