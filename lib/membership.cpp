#include "cfid/membership.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "cfid/error.hpp"
#include "vector_lanes.hpp"

namespace cfid {
namespace {

// Slack of every inequality row, in error boxes: a reading exactly on a facet stays in the cone
// despite rounding (so that a formation's sub-formation on its boundary is never in it alone).
constexpr double kFacetSlackBoxes = 1e-9;
// How many inequality rows are applied between two checks for an empty block.
constexpr Eigen::Index kRowsPerExitCheck = 4;
// Relative singular-value threshold of the numerical rank (the LP route's hulls).
constexpr double kRankThreshold = 1e-9;

using internal::kLanes;
using internal::LaneMask;
using internal::Lanes;
// Groups of kLanes samples tested together per pass over the rows: 6 kGroups sample registers
// and kGroups running maxima must fit the register file, or the pass spills.
constexpr int kGroups = internal::kVectorRegisters >= 32 ? 4 : 2;
constexpr Eigen::Index kPassSamples = kLanes * kGroups;

// By reference: returning a vector type by value changes the ABI on targets without AVX-512.
void Load(const double* p, Lanes& v) { std::memcpy(&v, p, sizeof v); }

// Whether some lane of some group is <= 0 (a NaN lane is not: it has failed).
template <int G>
bool AnyNonPositive(const Lanes (&w)[G]) {
  LaneMask any = w[0] <= 0;
  for (int g = 1; g < G; ++g) any |= w[g] <= 0;
  for (int l = 0; l < kLanes; ++l) {
    if (any[l] != 0) return true;
  }
  return false;
}

// Per lane of kGroups groups of samples x: the largest excess over the tests of a BatchedFaceForm
// (the squared hull distance less τ², then every inequality row's value plus its offset), <= 0
// iff the sample passes; NaN (never <= 0) for a non-finite sample. Rows are kRowStride doubles:
// 6 coefficients, then the offset. Stops once every lane has failed. The one routine behind
// Contains (G = 1) and CountContained (G = kGroups): the same expressions on the same vector type,
// never inlined (inlined into Contains, whose lanes all hold one sample, GCC computed the squares
// in scalar and without fusing them, which changed answers at the tolerance's edge; a test checks
// that the two agree there).
template <int G>
__attribute__((noinline)) void Excess(const std::vector<double>& complement,
                                      const std::vector<double>& inequalities,
                                      double squared_tolerance, const Lanes (&samples)[G][6],
                                      Lanes (&result)[G]) {
  // Local copies: through the references the compiler would have to assume that storing a
  // maximum may change a sample, and keep both in memory.
  Lanes x[G][6];
  for (int g = 0; g < G; ++g) {
    for (int i = 0; i < 6; ++i) x[g][i] = samples[g][i];
  }
  Lanes worst[G];
  Lanes squared[G] = {};
  for (std::size_t r = 0; r < complement.size(); r += BatchedFaceForm::kRowStride) {
    const double* c = &complement[r];
    for (int g = 0; g < G; ++g) {
      const Lanes v = c[0] * x[g][0] + c[1] * x[g][1] + c[2] * x[g][2] + c[3] * x[g][3] +
                      c[4] * x[g][4] + c[5] * x[g][5];
      squared[g] += v * v;
    }
  }
  // 0 x (sum of the components) is NaN exactly for a non-finite sample: such a sample starts at
  // NaN, which no row's maximum replaces (v > NaN is false) and which is never <= 0.
  for (int g = 0; g < G; ++g) {
    const Lanes poison = 0.0 * (x[g][0] + x[g][1] + x[g][2] + x[g][3] + x[g][4] + x[g][5]);
    worst[g] = squared[g] - squared_tolerance + poison;
  }
  const std::size_t check = kRowsPerExitCheck * BatchedFaceForm::kRowStride;
  bool alive = AnyNonPositive(worst);
  for (std::size_t r = 0; alive && r < inequalities.size(); r += BatchedFaceForm::kRowStride) {
    const double* c = &inequalities[r];
    for (int g = 0; g < G; ++g) {
      const Lanes v = c[6] + c[0] * x[g][0] + c[1] * x[g][1] + c[2] * x[g][2] + c[3] * x[g][3] +
                      c[4] * x[g][4] + c[5] * x[g][5];
      worst[g] = v > worst[g] ? v : worst[g];  // not std::max: a select GCC turns into vmaxpd
    }
    if ((r + BatchedFaceForm::kRowStride) % check == 0) alive = AnyNonPositive(worst);
  }
  for (int g = 0; g < G; ++g) result[g] = worst[g];
}

}  // namespace

WeightedHull::WeightedHull(const GeneratorMatrix& generators, const Weight& Q, int dimension) {
  const Eigen::LLT<Weight> llt(Q);
  CFID_THROW_UNLESS(llt.info() == Eigen::Success, "Q must be positive definite");
  const Eigen::Matrix<double, 6, 6> Lt = llt.matrixU();  // ‖w‖_Q = ‖L^T w‖
  // In whitened coordinates z = L^T w the Q-orthogonal projection is the Euclidean one onto the
  // column space of L^T H, spanned by its leading left singular vectors.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Lt * generators, Eigen::ComputeFullU);
  if (dimension < 0) {
    const Eigen::VectorXd& s = svd.singularValues();
    dimension = 0;
    while (dimension < s.size() && s[dimension] > kRankThreshold * s[0]) ++dimension;
  }
  CFID_DEMAND(dimension >= 0 && dimension <= 6);
  const Eigen::MatrixXd U = svd.matrixU();
  const Eigen::MatrixXd range = U.leftCols(dimension);
  projector_ = Lt.inverse() * range * range.transpose() * Lt;
  complement_ = U.rightCols(6 - dimension).transpose() * Lt;
}

BatchedFaceForm::BatchedFaceForm(const FaceForm& face, const WeightedHull& hull,
                                 const Wrench& half_widths, double tolerance)
    : squared_tolerance_(tolerance * tolerance) {
  CFID_THROW_UNLESS(std::isfinite(tolerance) && tolerance >= 0,
                    "the membership tolerance must be finite and >= 0");
  CFID_DEMAND(hull.dimension() == face.dimension());
  for (Eigen::Index r = 0; r < hull.complement().rows(); ++r) {
    for (int j = 0; j < 6; ++j) complement_.push_back(hull.complement()(r, j));
    complement_.resize(complement_.size() + kRowStride - 6, 0.0);
  }
  // -g in K after projection: A P (-g) <= 0, as row . g - slack <= 0.
  const RowMatrix rows = -(face.inequalities() * hull.projector());
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    for (int j = 0; j < 6; ++j) inequalities_.push_back(rows(r, j));
    inequalities_.push_back(-kFacetSlackBoxes * rows.row(r).cwiseAbs().dot(half_widths.transpose()));
    inequalities_.resize(inequalities_.size() + kRowStride - 7, 0.0);
  }
}

bool BatchedFaceForm::Contains(const Wrench& g) const {
  Lanes x[1][6];
  for (int i = 0; i < 6; ++i) x[0][i] = g[i] - Lanes{};
  Lanes worst[1];
  Excess<1>(complement_, inequalities_, squared_tolerance_, x, worst);
  return worst[0][0] <= 0;
}

Eigen::Index BatchedFaceForm::CountContained(const MonteCarloSet& F) const {
  const double* component[6];
  for (int i = 0; i < 6; ++i) component[i] = F.component(i);
  Eigen::Index count = 0;
  for (Eigen::Index start = 0; start < F.size(); start += kPassSamples) {
    const Eigen::Index n = std::min(kPassSamples, F.size() - start);
    Lanes x[kGroups][6];
    if (n == kPassSamples) {
      for (int g = 0; g < kGroups; ++g) {
        for (int i = 0; i < 6; ++i) Load(component[i] + start + g * kLanes, x[g][i]);
      }
    } else {  // the last, partial pass: the missing lanes repeat the last sample, and do not count
      for (int g = 0; g < kGroups; ++g) {
        for (int l = 0; l < kLanes; ++l) {
          const Eigen::Index k = start + std::min<Eigen::Index>(g * kLanes + l, n - 1);
          for (int i = 0; i < 6; ++i) x[g][i][l] = component[i][k];
        }
      }
    }
    Lanes worst[kGroups];
    Excess<kGroups>(complement_, inequalities_, squared_tolerance_, x, worst);
    for (int g = 0; g < kGroups; ++g) {
      for (int l = 0; l < kLanes && g * kLanes + l < n; ++l) count += worst[g][l] <= 0;
    }
  }
  return count;
}

}  // namespace cfid
