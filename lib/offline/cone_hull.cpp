#include "offline/cone_hull.hpp"

#include <algorithm>
#include <numeric>
#include <vector>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "cfid/common/error.hpp"
#include "common/qhull_run.hpp"

namespace cfid::internal {
namespace {

// Without a section, a hull facet whose offset is this close to zero may pass through the origin
// (qhull's offsets of merged facets that do are off by up to about 1e-9 here); it is one of the
// cone's if the hyperplane through the origin recomputed from its generators holds every
// generator to kSupport. Facets of the hull farther from the origin are not the cone's.
constexpr double kThroughOrigin = 1e-6;
constexpr double kSupport = 1e-9;

// Rows within this of each other are one facet that qhull left in pieces, recomputed from each
// piece's generators. The facets of a cone that meet at the smallest angles seen here (about 1e-9,
// on symmetric pyramids) stay apart.
constexpr double kSameFacet = 1e-11;

// The least cosine between the section's axis and a unit generator for the section to be taken:
// the generators' points on it then lie within a distance of 1/kSectionMargin of the axis.
constexpr double kSectionMargin = 1e-3;

// The unit normal of the hyperplane through the origin that holds the columns of `on` (a facet's
// points, which span one dimension less than their rows to rounding), on the side of
// `approximate`.
Eigen::VectorXd Polished(const Eigen::MatrixXd& on, const Eigen::VectorXd& approximate) {
  if (on.cols() + 1 < on.rows()) return approximate.normalized();  // too few points to say more
  // The last column of Q in a rank-revealing QR of the points is orthogonal to their span.
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(on);
  const Eigen::MatrixXd q = qr.householderQ();
  Eigen::VectorXd normal = q.col(on.rows() - 1);
  return normal.dot(approximate) < 0 ? Eigen::VectorXd(-normal) : normal;
}

}  // namespace

void FloatingConeFacets(const GeneratorMatrix& generators, double rank_tolerance, RowMatrix& inequalities,
                        RowMatrix& equalities) {
  CFID_DEMAND(generators.cols() > 0);
  // Unit vectors formed from integers beyond double's range are not finite, or zero.
  CFID_THROW_UNLESS(generators.allFinite(), "the floating-point conversion needs finite generators");
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(generators, Eigen::ComputeFullU);
  svd.setThreshold(rank_tolerance);
  const auto rank = static_cast<Eigen::Index>(svd.rank());
  CFID_THROW_UNLESS(rank > 0, "the floating-point conversion needs nonzero generators");
  const Eigen::MatrixXd basis = svd.matrixU().leftCols(rank);  // orthonormal, the linear hull
  equalities = svd.matrixU().rightCols(6 - rank).transpose();
  const Eigen::MatrixXd coordinates = basis.transpose() * generators;

  if (rank == 1) {
    // A ray, or a line when the generators point both ways (then no inequality).
    const bool any_positive = (coordinates.array() > 0).any();
    const bool any_negative = (coordinates.array() < 0).any();
    inequalities.resize(any_positive && any_negative ? 0 : 1, 6);
    if (inequalities.rows() == 1) inequalities.row(0) = (any_positive ? -1.0 : 1.0) * basis.col(0).transpose();
    return;
  }

  // A pointed cone is the cone over the polytope in which it meets a hyperplane a . c = 1 that
  // every generator crosses: its facets are that polytope's, a hull of one dimension less and of
  // points in general enough position. Taking the origin as a point instead (a cone holding a line
  // has no such hyperplane) makes it a vertex of every facet, a hull several times slower.
  const Eigen::VectorXd axis = coordinates.colwise().normalized().rowwise().sum().normalized();
  const bool sectioned = rank >= 3 && (axis.transpose() * coordinates).minCoeff() >= kSectionMargin;
  Eigen::MatrixXd section_basis;  // orthonormal, the complement of the axis
  std::vector<coordT> points;
  if (sectioned) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(axis);
    section_basis = (qr.householderQ() * Eigen::MatrixXd::Identity(rank, rank)).rightCols(rank - 1);
    for (Eigen::Index k = 0; k < coordinates.cols(); ++k) {
      const Eigen::VectorXd p = section_basis.transpose() * (coordinates.col(k) / axis.dot(coordinates.col(k)));
      points.insert(points.end(), p.data(), p.data() + p.size());
    }
  } else {
    points.assign(static_cast<std::size_t>(rank), 0.0);  // the origin, then the generators
    for (Eigen::Index k = 0; k < coordinates.cols(); ++k) {
      points.insert(points.end(), coordinates.col(k).data(), coordinates.col(k).data() + rank);
    }
  }
  const int dimension = static_cast<int>(sectioned ? rank - 1 : rank);
  QhullRun run;
  // qhull's defaults merge the coplanar pieces of a facet into one (pre-merging with a centrum
  // test in up to 4 dimensions, exact pre-merges beyond).
  const int status = run.Run(dimension, points, "qhull");
  CFID_THROW_UNLESS(status == qh_ERRnone,
                    "qhull's floating-point conversion failed (" + run.ErrorLine() + "); use exact arithmetic");
  qhT* qh = run.qh();  // the name qhull's iteration macros expect
  std::vector<Eigen::VectorXd> rows;  // in the hull's coordinates
  facetT* facet = nullptr;
  FORALLfacets {
    const Eigen::Map<const Eigen::VectorXd> normal(facet->normal, dimension);
    Eigen::VectorXd row;
    if (sectioned) {
      // n . p + offset <= 0 on the section a . c = 1 is (B n + offset a) . c <= 0 on the cone.
      row = section_basis * normal + facet->offset * axis;
    } else if (facet->offset >= -kThroughOrigin) {
      row = normal;
    } else {
      continue;  // a facet of the hull away from the origin
    }
    // qhull's hyperplane of a facet it merged, or of a piece of one, is good only to about 1e-9
    // here; the normal of the generators it holds is good to their conditioning.
    std::vector<Eigen::Index> on;
    vertexT* vertex = nullptr;
    vertexT** vertexp = nullptr;
    FOREACHvertex_(facet->vertices) {
      const int id = qh_pointid(qh, vertex->point) - (sectioned ? 0 : 1);  // the origin is point 0
      if (id >= 0) on.push_back(id);
    }
    row = Polished(coordinates(Eigen::all, on), row);
    if (!sectioned && (row.transpose() * coordinates).maxCoeff() > kSupport) continue;
    rows.push_back(std::move(row));
  }
  // Pieces of one facet: sorted by their first coordinate, a row is compared only with those
  // that follow it within kSameFacet there.
  std::vector<std::size_t> order(rows.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&rows](std::size_t a, std::size_t b) { return rows[a][0] < rows[b][0]; });
  std::vector<bool> copy(rows.size(), false);
  for (std::size_t i = 0; i < order.size(); ++i) {
    for (std::size_t j = i + 1; j < order.size() && rows[order[j]][0] - rows[order[i]][0] < kSameFacet; ++j) {
      if ((rows[order[i]] - rows[order[j]]).norm() < kSameFacet) copy[std::max(order[i], order[j])] = true;
    }
  }
  inequalities.resize(static_cast<Eigen::Index>(std::count(copy.begin(), copy.end(), false)), 6);
  Eigen::Index next = 0;
  for (std::size_t f = 0; f < rows.size(); ++f) {
    if (!copy[f]) inequalities.row(next++) = (basis * rows[f]).transpose();
  }
}

}  // namespace cfid::internal
