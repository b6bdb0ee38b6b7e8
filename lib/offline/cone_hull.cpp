#include "offline/cone_hull.hpp"

#include <vector>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "cfid/common/error.hpp"
#include "common/qhull_run.hpp"

namespace cfid::internal {
namespace {

// A hull facet whose offset is this close to zero passes through the origin. The points are the
// origin and unit vectors, and qhull's hyperplanes are good to its roundoff (about 1e-15 here);
// a facet this close to the origin that is not one of the cone's fails the caller's check.
constexpr double kThroughOrigin = 1e-9;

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
    } else if (facet->offset >= -kThroughOrigin) {  // else a facet of the hull away from the origin
      row = normal;
    } else {
      continue;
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
    rows.push_back(Polished(coordinates(Eigen::all, on), row));
  }
  inequalities.resize(static_cast<Eigen::Index>(rows.size()), 6);
  for (std::size_t f = 0; f < rows.size(); ++f) {
    inequalities.row(static_cast<Eigen::Index>(f)) = (basis * rows[f]).normalized().transpose();
  }
}

}  // namespace cfid::internal
