#pragma once
/// @file
/// Polyhedral convex cones in wrench space, in span form (generators) and face form (facets).

#include <Eigen/Core>

#include "cfid/contact.hpp"
#include "cfid/wrench.hpp"

namespace cfid {

/// Wrench generators as the columns of a 6 x K matrix.
using GeneratorMatrix = Eigen::Matrix<double, 6, Eigen::Dynamic>;
/// Face-form rows as the rows of an R x 6 matrix (row-major: one row is one facet normal).
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

/// The span form `K = { H c : c >= 0 }` of a contact formation's wrench cone: every wrench the
/// environment can exert on W through the formation's contacts.
struct SpanForm {
  /// `H`: one column `h_jk = [d_jk ; r_j x d_jk]` per friction-pyramid edge (eqs. 15, 26).
  GeneratorMatrix generators;
};

/// The span form of a contact formation, generators ordered contact by contact and, within a
/// contact, edge by edge (k = 0..m_j-1).
[[nodiscard]] SpanForm MakeSpanForm(const ContactFormation& formation);

/// The face form of a polyhedral convex cone: `K = { w : A w <= 0, E w = 0 }` (eq. 47, with the
/// equalities of a lower-dimensional cone kept apart).
///
/// Invariants: every row of `A` and `E` has unit Euclidean norm; the rows of `E` are linearly
/// independent, so the cone's dimension is `6 - E.rows()`; no row of `A` is redundant. Face forms
/// made by ComputeFaceForm are also canonical: the rows of `E` are orthonormal (so `|E w|` is the
/// distance from w to the cone's linear hull) and every row of `A` is orthogonal to them. A cone of
/// dimension d has at least one inequality when d >= 1 (except the full space, which contact
/// cones never are).
class FaceForm {
 public:
  FaceForm() = default;
  /// @throws cfid::Error if a row does not have unit norm within 1e-9.
  FaceForm(RowMatrix inequalities, RowMatrix equalities);

  /// `A`: one outward facet normal per row; `A w <= 0` inside.
  const RowMatrix& inequalities() const { return A_; }
  /// `E`: rows spanning the orthogonal complement of the cone's linear hull; `E w = 0` inside.
  const RowMatrix& equalities() const { return E_; }
  /// The dimension of the cone's linear hull, `6 - E.rows()`.
  [[nodiscard]] int dimension() const { return 6 - static_cast<int>(E_.rows()); }

  /// How far `w` is outside the cone, in the units of `w`: `max(max_i A_i w, max_j |E_j w|)`.
  /// Zero or negative inside: zero inside a lower-dimensional cone (its equalities hold), and for
  /// a full-dimensional cone minus the distance to the nearest facet hyperplane.
  [[nodiscard]] double Violation(const Wrench& w) const;
  /// Membership with an absolute tolerance: `Violation(w) <= tolerance`.
  [[nodiscard]] bool Contains(const Wrench& w, double tolerance) const {
    return Violation(w) <= tolerance;
  }

 private:
  RowMatrix A_;
  RowMatrix E_;
};

}  // namespace cfid
