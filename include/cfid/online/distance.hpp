#pragma once
/// @file
/// The weighted distance d_min from a reading to a contact formation's cone (paper section 5.1,
/// eqs. 34–39), with and without the error box.

#include <optional>

#include <Eigen/Core>

#include "cfid/model/cone.hpp"
#include "cfid/model/error_box.hpp"
#include "cfid/model/wrench.hpp"
#include "cfid/online/nnls.hpp"

namespace cfid {

/// A 6x6 symmetric positive-definite weight.
using Weight = Eigen::Matrix<double, 6, 6>;

/// Scratch memory for WeightedCone's solves: one NNLS solver and one LDP matrix, sized for the
/// largest cone they will see. Reused across readings, one per thread.
struct DistanceWorkspace {
  DistanceWorkspace() = default;
  /// For cones of up to `max_generators` generators and `max_face_rows` face-form rows (A, E).
  DistanceWorkspace(Eigen::Index max_generators, Eigen::Index max_face_rows);

  NonNegativeLeastSquares nnls;
  Eigen::MatrixXd ldp;  ///< 7 x (2 E + A + 12) columns of the LDP form
};

/// A cone `-K` of readings consistent with a formation (SPEC §2: `g` is consistent iff `-g` is
/// in K), prepared for distances in the weight `Q` (eq. 35): `d(g) = sqrt((ĝ - g)^T Q (ĝ - g))`.
/// With the default `Q = diag(1/δg_C²)`, d is in units of the error box.
///
/// Immutable after construction; the solves write only into a DistanceWorkspace.
class WeightedCone {
 public:
  /// @param span the cone's generators
  /// @param face its face form, or nullptr for a hypothesis that has none (then only Distance is
  ///   available)
  /// @throws cfid::Error if Q is not symmetric positive definite.
  WeightedCone(const SpanForm& span, const FaceForm* face, const Weight& Q);

  /// `min { d(g) : -g in K }` (eqs. 35–37, 39): the generator form `min ‖L^T(ĝ + H c)‖` over
  /// `c >= 0` (Q = L L^T), a non-negative least-squares problem.
  [[nodiscard]] double Distance(const Wrench& g_hat_C, DistanceWorkspace& workspace) const;

  /// `min { d(g) : -g in K, g in the box }` (eqs. 34–39), or nullopt when the box misses the
  /// cone. Posed on the face form as a least-distance program (min ‖z‖ s.t. G z >= h, with
  /// z = L^T (g - ĝ)): its dual, an NNLS (Lawson & Hanson ch. 23), decides feasibility, and the
  /// distance is then polished by Goldfarb and Idnani's dual active-set method on the face rows,
  /// accurate to about eps times the condition of the active rows (the dual's own z loses about
  /// its square on nearly parallel facets). With `box` nullptr it is the distance to the cone
  /// alone, the independent counterpart of Distance. Feasibility is told apart for distances up
  /// to ~1e5 (Identify calls it only when the box meets the cone). @pre the cone has a face form.
  [[nodiscard]] std::optional<double> FaceDistance(const Wrench& g_hat_C, const ErrorBox* box,
                                                   DistanceWorkspace& workspace) const;

  /// Whether a face form was given; a cone that fills the whole space has one with no rows.
  [[nodiscard]] bool has_face_form() const { return has_face_form_; }
  [[nodiscard]] Eigen::Index generator_count() const { return whitened_generators_.cols(); }
  [[nodiscard]] Eigen::Index face_row_count() const { return face_rows_.rows(); }

 private:
  Eigen::Matrix<double, 6, 6> Lt_;             // L^T with Q = L L^T
  Eigen::Matrix<double, 6, 6> Lt_inverse_;     // L^-T: z to g - ĝ
  Eigen::Matrix<long double, 6, 6> Lt_inverse_extended_;  // the same, for FaceDistance's last solve
  GeneratorMatrix whitened_generators_;        // L^T H
  RowMatrix face_rows_;                        // rows f with f . g >= 0 for g in -K: [A; E; -E]
  RowMatrix whitened_face_rows_;               // face_rows_ L^-T
  bool has_face_form_ = false;
};

}  // namespace cfid
