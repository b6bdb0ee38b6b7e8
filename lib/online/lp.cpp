#include "cfid/online/lp.hpp"

#include <algorithm>

#include "cfid/common/error.hpp"
#include "offline/cdd_adapter.hpp"

namespace cfid {
namespace {

GeneratorMatrix UnitGenerators(const SpanForm& span) {
  CFID_THROW_UNLESS(span.generators.cols() > 0, "a span form needs at least one generator");
  // A positive scaling of a generator leaves the cone unchanged; unit columns suit cddlib's zero.
  return span.generators.colwise().normalized();
}

}  // namespace

double LpSeparation(const SpanForm& span, const Wrench& w) {
  CFID_THROW_UNLESS(w.allFinite(), "the wrench must be finite");
  const GeneratorMatrix H = UnitGenerators(span);
  const Eigen::Index k = H.cols();
  // Variables y (6). Rows: -h_k . y >= 0, then 1 - y_i >= 0 and 1 + y_i >= 0.
  Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(k + 12, 7);
  rows.block(0, 1, k, 6) = -H.transpose();
  for (int i = 0; i < 6; ++i) {
    rows(k + 2 * i, 0) = 1;
    rows(k + 2 * i, 1 + i) = -1;
    rows(k + 2 * i + 1, 0) = 1;
    rows(k + 2 * i + 1, 1 + i) = 1;
  }
  // cddlib's zero, an absolute 1e-7, applies to the objective's reduced costs too, so a small
  // wrench (small units) would read as zero. The separation is positively homogeneous in w: it
  // is computed for w scaled to unit max-norm and scaled back.
  const double scale = w.cwiseAbs().maxCoeff();
  if (scale == 0) return 0;
  Eigen::VectorXd objective(7);
  objective << 0, w / scale;
  return scale * internal::LpMaximum(rows, objective);  // rows [b, -a]: b - a . x >= 0
}

double LpBoxSeparation(const SpanForm& span, const ErrorBox& box, const Wrench& g_hat_C) {
  CFID_THROW_UNLESS(g_hat_C.allFinite(), "the reading must be finite");
  const GeneratorMatrix H = UnitGenerators(span);
  const Eigen::Index k = H.cols();
  // Variables y (6) and u (6) with u >= |y|: min over the box of y . g is y . ĝ - δ . |y|.
  // Rows: h_k . y >= 0; u_i - y_i >= 0; u_i + y_i >= 0; 1 - u_i >= 0.
  Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(k + 18, 13);
  rows.block(0, 1, k, 6) = H.transpose();
  for (int i = 0; i < 6; ++i) {
    rows(k + 3 * i, 1 + i) = -1;
    rows(k + 3 * i, 7 + i) = 1;
    rows(k + 3 * i + 1, 1 + i) = 1;
    rows(k + 3 * i + 1, 7 + i) = 1;
    rows(k + 3 * i + 2, 0) = 1;
    rows(k + 3 * i + 2, 7 + i) = -1;
  }
  // Homogeneous in the reading and the box together: scaled as LpSeparation's objective is.
  const double scale = std::max(g_hat_C.cwiseAbs().maxCoeff(), box.half_widths().maxCoeff());
  Eigen::VectorXd objective(13);
  objective << 0, g_hat_C / scale, -box.half_widths() / scale;
  return scale * internal::LpMaximum(rows, objective);
}

}  // namespace cfid
