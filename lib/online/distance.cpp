#include "cfid/online/distance.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "cfid/common/error.hpp"

namespace cfid {

DistanceWorkspace::DistanceWorkspace(Eigen::Index max_generators, Eigen::Index max_face_rows)
    : nnls(std::max(max_generators, max_face_rows + 12)), ldp(7, max_face_rows + 12) {}

WeightedCone::WeightedCone(const SpanForm& span, const FaceForm* face, const Weight& Q) {
  CFID_THROW_UNLESS((Q - Q.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * Q.cwiseAbs().maxCoeff(),
                    "Q must be symmetric");
  const Eigen::LLT<Weight> llt(Q);
  CFID_THROW_UNLESS(llt.info() == Eigen::Success, "Q must be positive definite");
  Lt_ = llt.matrixU();
  Lt_inverse_ = Lt_.inverse();
  whitened_generators_ = Lt_ * span.generators;
  has_face_form_ = face != nullptr;
  if (face != nullptr) {
    // -g in K  <=>  A (-g) <= 0 and E g = 0  <=>  A g >= 0, E g >= 0, -E g >= 0.
    const Eigen::Index a = face->inequalities().rows();
    const Eigen::Index e = face->equalities().rows();
    face_rows_.resize(a + 2 * e, 6);
    face_rows_ << face->inequalities(), face->equalities(), -face->equalities();
    whitened_face_rows_ = face_rows_ * Lt_inverse_;
  }
}

double WeightedCone::Distance(const Wrench& g_hat_C, DistanceWorkspace& workspace) const {
  // -g = H c, so ĝ - g = ĝ + H c and d = ‖L^T ĝ + (L^T H) c‖ = ‖M c - b‖ with b = -L^T ĝ.
  const Wrench b = -(Lt_ * g_hat_C);
  return workspace.nnls.compute(whitened_generators_, b).residual_norm();
}

std::optional<double> WeightedCone::FaceDistance(const Wrench& g_hat_C, const ErrorBox* box,
                                                 DistanceWorkspace& workspace) const {
  CFID_DEMAND(has_face_form());
  // With g = ĝ + L^-T z: a row f . g >= 0 becomes (f L^-T) z >= -f . ĝ, and the box
  // |g_i - ĝ_i| <= δ_i becomes ±(L^-T)_i z >= -δ_i. LDP: min ‖z‖ s.t. G z >= h.
  // Its dual is the NNLS min ‖[G^T; h^T] u - e_7‖ over u >= 0: with residual r, the LDP is
  // infeasible iff r = 0, and otherwise z = -r_{1..6} / r_7.
  const Eigen::Index rows = face_rows_.rows();
  const Eigen::Index m = rows + (box != nullptr ? 12 : 0);
  auto G = workspace.ldp.leftCols(m);
  G.topLeftCorner(6, rows) = whitened_face_rows_.transpose();
  G.block(6, 0, 1, rows) = -(face_rows_ * g_hat_C).transpose();
  if (box != nullptr) {
    for (int i = 0; i < 6; ++i) {
      G.block<6, 1>(0, rows + 2 * i) = Lt_inverse_.row(i).transpose();
      G.block<6, 1>(0, rows + 2 * i + 1) = -Lt_inverse_.row(i).transpose();
      G(6, rows + 2 * i) = G(6, rows + 2 * i + 1) = -box->half_widths()[i];
    }
  }
  Eigen::Matrix<double, 7, 1> e7 = Eigen::Matrix<double, 7, 1>::Unit(6);
  const NonNegativeLeastSquares& nnls = workspace.nnls.compute(G, e7);
  const auto r = nnls.residual();
  // The dual residual is at most 1 (u = 0); it vanishes (to rounding) exactly when infeasible.
  // When feasible, r_7 = -1 / (1 + d²): this threshold (above the rounding of an infeasible
  // residual) separates the two for distances d up to about 1e5, and z = -r / r_7 loses accuracy
  // like d² eps, so FaceDistance is meant for nearby cones; Identify uses it only to decide
  // whether the box meets the cone and then for d <= the box's Q-diameter (sqrt 6 by default).
  constexpr double kInfeasible = 1e-10;
  if (std::abs(r[6]) <= kInfeasible) return std::nullopt;
  return (r.head<6>() / r[6]).norm();
}

}  // namespace cfid
