#include "cfid/online/distance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>

#include "cfid/common/error.hpp"

namespace cfid {

DistanceWorkspace::DistanceWorkspace(Eigen::Index max_generators, Eigen::Index max_face_rows)
    : nnls(std::max(max_generators, max_face_rows + 12)), ldp(7, max_face_rows + 12) {}

namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;

constexpr double kRounding = 1e-14;   // a violation or multiplier below this relative size is rounding
constexpr double kDependent = 1e-10;  // a direction this small relative to its row: in the active span

// The LDP's working set in the dual method of Goldfarb and Idnani (1983) with the identity
// Hessian: constraints a_j . z >= h_j (columns [a_j; h_j] of G) held active, z = Σ λ_j a_j with
// every λ_j >= 0. At most 6: the active a_j stay independent.
class ActiveSet {
 public:
  explicit ActiveSet(const Eigen::Ref<const Eigen::MatrixXd>& G) : G_(G) {}

  int size() const { return count_; }
  double& multiplier(int k) { return multiplier_[k]; }

  void Add(Eigen::Index j, double multiplier) {
    index_[count_] = j;
    multiplier_[count_++] = multiplier;
  }
  void Remove(int k) {
    --count_;
    index_[k] = index_[count_];
    multiplier_[k] = multiplier_[count_];
  }

  // For a = a_p: r = N^+ a, the multipliers' rate of change, and dz = a - N r, its part
  // orthogonal to the active normals N (Householder QR of N: backward stable).
  void Directions(const Vector6& a, std::array<double, 6>& r, Vector6& dz) const {
    if (count_ == 0) {
      dz = a;
      return;
    }
    Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6> N(6, count_);
    for (int k = 0; k < count_; ++k) N.col(k) = G_.block<6, 1>(0, index_[k]);
    const Eigen::HouseholderQR<Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6>> qr(N);
    Vector6 y = qr.householderQ().adjoint() * a;
    const auto& R = qr.matrixQR();
    for (int i = count_ - 1; i >= 0; --i) {  // R r = (Q^T a)_1
      double sum = y[i];
      for (int k = i + 1; k < count_; ++k) sum -= R(i, k) * r[k];
      r[i] = sum / R(i, i);
    }
    for (int i = 0; i < count_; ++i) y[i] = 0;
    dz = qr.householderQ() * y;
  }

  // The least-norm z with a_j . z = h_j on the active set and its multipliers (z = N λ): with
  // N = Q R, N^T z = h_S is R^T Q^T z = h_S, so z = Q R^-T h_S and λ = R^-1 R^-T h_S. Computed
  // afresh after each added constraint, so that rounding in the steps does not accumulate, and
  // for the answer in long double from data formed in long double: its error is about eps times
  // the active rows' condition, which reaches 1e8 on pyramids of mu = 1e-6, so that even the
  // rounding of the whitened rows and of h to double moved d by 3e-9 there.
  // `columns(j, a, h)` gives constraint j in Scalar. Returns whether the state is one the method
  // can go on from: active rows independent and multipliers non-negative to rounding.
  template <typename Scalar, typename Columns>
  bool LeastNormPoint(const Columns& columns, Vector6& z) {
    using Rows = Eigen::Matrix<Scalar, 6, Eigen::Dynamic, 0, 6, 6>;
    Rows N(6, count_);
    std::array<Scalar, 6> h{};
    Eigen::Matrix<Scalar, 6, 1> a;
    for (int k = 0; k < count_; ++k) {
      columns(index_[k], a, h[k]);
      N.col(k) = a;
    }
    const Eigen::HouseholderQR<Rows> qr(N);
    const auto& R = qr.matrixQR();
    const Scalar largest_pivot = R.diagonal().cwiseAbs().maxCoeff();
    if (!(R.diagonal().cwiseAbs().minCoeff() > kDependent * largest_pivot)) return false;
    Eigen::Matrix<Scalar, 6, 1> y = Eigen::Matrix<Scalar, 6, 1>::Zero();
    for (int i = 0; i < count_; ++i) {  // R^T y = h_S
      Scalar sum = h[i];
      for (int k = 0; k < i; ++k) sum -= R(k, i) * y[k];
      y[i] = sum / R(i, i);
    }
    z = (qr.householderQ() * y).template cast<double>();
    std::array<Scalar, 6> w{};
    for (int i = count_ - 1; i >= 0; --i) {  // R λ = y
      Scalar sum = y[i];
      for (int k = i + 1; k < count_; ++k) sum -= R(i, k) * w[k];
      w[i] = sum / R(i, i);
    }
    // The method keeps λ >= 0; a slightly negative one here is rounding, and would reverse the
    // next step.
    const double largest = std::abs(static_cast<double>(*std::max_element(
        w.begin(), w.begin() + count_, [](Scalar a, Scalar b) { return std::abs(a) < std::abs(b); })));
    bool non_negative = true;
    for (int i = 0; i < count_; ++i) {
      non_negative = non_negative && static_cast<double>(w[i]) >= -kRounding * largest;
      multiplier_[i] = std::max(static_cast<double>(w[i]), 0.0);
    }
    return non_negative;
  }

  void Clear() { count_ = 0; }

 private:
  const Eigen::Ref<const Eigen::MatrixXd>& G_;
  std::array<Eigen::Index, 6> index_{};
  std::array<double, 6> multiplier_{};
  int count_ = 0;
};

// Polishing, as OSQP polishes its ADMM iterate, but to a certificate: the LDP min ‖z‖ s.t.
// a_j . z >= h_j solved again by Goldfarb and Idnani's dual active-set method, which adds the
// most violated constraint, dropping active ones whose multipliers would turn negative, and ends
// at the KKT point (feasible, z = Σ λ_j a_j over the active set with λ >= 0): the optimum,
// computed from a QR factorisation of the active rows to about eps times their condition. The
// NNLS dual's z = -r / r_7 loses about the square of it on nearly parallel facets (a pyramid of
// mu = 1e-6 cost up to 3e-3 of d; found by the NNLS agreement campaign), and a slab that thin
// has both of its nearly opposite facets active, a pair the dual cannot hold (their columns are
// nearly dependent in R^7). Returns nullopt if the steps run out or find the constraints
// inconsistent (then the dual's answer stands: it decides feasibility).
template <typename ExtendedColumns>
std::optional<Vector6> PolishLeastDistance(const Eigen::Ref<const Eigen::MatrixXd>& G,
                                           const Eigen::Ref<const Eigen::VectorXd>& u,
                                           const ExtendedColumns& extended_columns) {
  const auto columns = [&G](Eigen::Index j, Vector6& a, double& h) {
    a = G.block<6, 1>(0, j);
    h = G(6, j);
  };
  // The method's objective grows with every step, so it ends in finitely many (a few beyond the
  // warm start, usually none); the cap guards against rounding making it cycle.
  constexpr int kMaxSteps = 64;
  ActiveSet active(G);
  Vector6 z = Vector6::Zero();
  // Warm start: the dual's positive multipliers name the active set, whose least-norm point is
  // the method's state if its multipliers are non-negative (then one scan usually ends it).
  if ((u.array() > 0).count() <= 6) {
    for (Eigen::Index j = 0; j < u.size(); ++j) {
      if (u[j] > 0) active.Add(j, 0);
    }
    if (active.size() > 0 && !active.LeastNormPoint<double>(columns, z)) {
      active.Clear();
      z.setZero();
    }
  }
  std::array<double, 6> r{};
  Vector6 dz;
  int steps = 0;
  bool refined = false;
  for (;;) {
    Eigen::Index p = -1;
    double worst = 1;
    const double z_norm = z.norm();
    for (Eigen::Index j = 0; j < G.cols(); ++j) {
      const auto a = G.block<6, 1>(0, j);
      const double deficit = G(6, j) - a.dot(z);
      if (deficit <= 0) continue;  // satisfied: most rows, so the scale is only formed for the rest
      const double violation = deficit / (kRounding * (a.norm() * z_norm + std::abs(G(6, j))) + 1e-300);
      if (violation > worst) {
        worst = violation;
        p = j;
      }
    }
    if (p < 0) {
      // Feasible: the answer once recomputed in long double, unless that moves z out of a
      // constraint that was within rounding of it (then the steps go on from the better z).
      if (refined || active.size() == 0) return z;
      active.LeastNormPoint<long double>(extended_columns, z);
      refined = true;
      continue;
    }
    refined = false;
    const Vector6 a_p = G.block<6, 1>(0, p);
    double multiplier_p = 0;
    for (;;) {
      if (++steps > kMaxSteps) return std::nullopt;
      active.Directions(a_p, r, dz);
      // The largest step before an active multiplier reaches zero, and which one.
      double t_drop = std::numeric_limits<double>::infinity();
      int drop = -1;
      for (int k = 0; k < active.size(); ++k) {
        if (r[k] > 0 && active.multiplier(k) / r[k] < t_drop) {
          t_drop = active.multiplier(k) / r[k];
          drop = k;
        }
      }
      const bool dependent = dz.norm() <= kDependent * a_p.norm();
      if (dependent && drop < 0) return std::nullopt;  // the constraints are inconsistent
      const double t_full = dependent ? std::numeric_limits<double>::infinity()
                                      : (G(6, p) - a_p.dot(z)) / dz.squaredNorm();
      const double t = std::min(t_drop, t_full);
      if (!dependent) z += t * dz;
      for (int k = 0; k < active.size(); ++k) active.multiplier(k) -= t * r[k];
      multiplier_p += t;
      if (t_full <= t_drop) {
        if (active.size() == 6) return std::nullopt;
        active.Add(p, multiplier_p);
        // A multiplier that rounding made negative is clamped; the method goes on either way.
        active.LeastNormPoint<double>(columns, z);
        break;
      }
      active.Remove(drop);
    }
  }
}

}  // namespace

WeightedCone::WeightedCone(const SpanForm& span, const FaceForm* face, const Weight& Q) {
  CFID_THROW_UNLESS((Q - Q.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * Q.cwiseAbs().maxCoeff(),
                    "Q must be symmetric");
  const Eigen::LLT<Weight> llt(Q);
  CFID_THROW_UNLESS(llt.info() == Eigen::Success, "Q must be positive definite");
  Lt_ = llt.matrixU();
  Lt_inverse_ = Lt_.inverse();
  Lt_inverse_extended_ = Lt_.cast<long double>().inverse();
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
  // infeasible iff r = 0, and otherwise z = -r_{1..6} / r_7, which PolishLeastDistance refines.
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
  // residual) separates the two for distances d up to about 1e5, so FaceDistance is meant for
  // nearby cones; Identify uses it only to decide whether the box meets the cone and then for
  // d <= the box's Q-diameter (sqrt 6 by default).
  constexpr double kInfeasible = 1e-10;
  if (std::abs(r[6]) <= kInfeasible) return std::nullopt;
  const Vector6 z = -r.head<6>() / r[6];
  // The same constraints formed in long double from the face rows and ĝ.
  const auto extended_columns = [&](Eigen::Index j, Eigen::Matrix<long double, 6, 1>& a, long double& h) {
    if (j < rows) {
      a = (face_rows_.row(j).cast<long double>() * Lt_inverse_extended_).transpose();
      h = -face_rows_.row(j).cast<long double>().dot(g_hat_C.cast<long double>());
    } else {
      const Eigen::Index i = (j - rows) / 2;
      const long double sign = (j - rows) % 2 == 0 ? 1 : -1;
      a = sign * Lt_inverse_extended_.row(i).transpose();
      h = -static_cast<long double>(box->half_widths()[i]);
    }
  };
  const std::optional<Vector6> polished = PolishLeastDistance(G, nnls.solution(), extended_columns);
  return (polished ? *polished : z).norm();
}

}  // namespace cfid
