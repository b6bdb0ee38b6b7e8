#include "offline/cdd_adapter.hpp"

#include <cmath>
#include <mutex>

#include "cfid/common/error.hpp"
#include "offline/cdd_handles.hpp"

namespace cfid::internal {
namespace {

constexpr int kWrenchDim = 6;

// cddlib 0.94m is not thread-safe and needs its global constants set before any call. Every
// adapter function holds this lock for its whole duration.
class CddLock {
 public:
  CddLock() : lock_(Mutex()) { static const Globals globals; }

 private:
  struct Globals {
    Globals() { dd_set_global_constants(); }  // also sets the ddf_* (floating) constants
    ~Globals() { dd_free_global_constants(); }
  };
  static std::mutex& Mutex() {
    static std::mutex mutex;
    return mutex;
  }
  std::lock_guard<std::mutex> lock_;
};

// Whether cddlib's floating solution `x` (its variables from x[1]) satisfies every row
// `b - a . x >= 0` up to kLpRowSlack of the row's magnitude |b| + |a| . |x|: a thousand times
// the rounding of evaluating the row, far below the 1e-7 by which cddlib's own zero lets it
// miss one.
constexpr double kLpRowSlack = 1e-12;
bool SatisfiesEveryRow(const Eigen::MatrixXd& constraints, const ddf_Arow x) {
  for (Eigen::Index i = 0; i < constraints.rows(); ++i) {
    double value = constraints(i, 0), magnitude = std::abs(value);
    for (Eigen::Index j = 1; j < constraints.cols(); ++j) {
      const double term = constraints(i, j) * ddf_get_d(x[j]);
      value += term;
      magnitude += std::abs(term);
    }
    if (!(value >= -kLpRowSlack * magnitude)) return false;
  }
  return true;
}

}  // namespace

void InitializeCddlib() { CddLock lock; }

RationalFaceRows ExactDoubleDescription(const std::vector<RationalVector6>& generators) {
  CFID_DEMAND(!generators.empty());
  CddLock lock;
  const auto rows = static_cast<dd_rowrange>(generators.size());
  DdMatrixHandle input(dd_CreateMatrix(rows, kWrenchDim + 1));
  CFID_DEMAND(input != nullptr);
  input->representation = dd_Generator;
  input->numbtype = dd_Rational;
  for (dd_rowrange i = 0; i < rows; ++i) {
    dd_set_si(input->matrix[i][0], 0);  // 0 in the first column: a ray, not a vertex
    for (int j = 0; j < kWrenchDim; ++j) {
      mpq_set(input->matrix[i][j + 1], generators[i][j].get_mpq_t());
    }
  }
  dd_ErrorType error = dd_NoError;
  DdPolyhedraHandle polyhedron(dd_DDMatrix2Poly(input.get(), &error));
  CFID_DEMAND(error == dd_NoError && polyhedron != nullptr);
  DdMatrixHandle output(dd_CopyInequalities(polyhedron.get()));
  CFID_DEMAND(output != nullptr && output->colsize == kWrenchDim + 1);

  // cddlib's row [b, c] means b + c . w >= 0, with b = 0 for a cone; linset marks equalities.
  RationalFaceRows face;
  for (dd_rowrange i = 0; i < output->rowsize; ++i) {
    CFID_DEMAND(mpq_sgn(output->matrix[i][0]) == 0);
    RationalVector6 row;
    for (int j = 0; j < kWrenchDim; ++j) row[j] = mpq_class(output->matrix[i][j + 1]);
    if (set_member(i + 1, output->linset)) {
      face.equalities.push_back(std::move(row));
    } else {
      for (mpq_class& x : row) x = -x;
      face.inequalities.push_back(std::move(row));
    }
  }
  return face;
}

double LpMaximum(const Eigen::MatrixXd& constraints, const Eigen::VectorXd& objective) {
  CFID_DEMAND(constraints.cols() == objective.size() && constraints.rows() > 0);
  CddLock lock;
  const auto rows = static_cast<ddf_rowrange>(constraints.rows());
  const auto cols = static_cast<ddf_colrange>(constraints.cols());
  DdfMatrixHandle problem(ddf_CreateMatrix(rows, cols));
  CFID_DEMAND(problem != nullptr);
  problem->representation = ddf_Inequality;
  problem->numbtype = ddf_Real;
  for (ddf_rowrange i = 0; i < rows; ++i) {
    for (ddf_colrange j = 0; j < cols; ++j) ddf_set_d(problem->matrix[i][j], constraints(i, j));
  }
  problem->objective = ddf_LPmax;
  for (ddf_colrange j = 0; j < cols; ++j) ddf_set_d(problem->rowvec[j], objective[j]);

  ddf_ErrorType error = ddf_NoError;
  DdfLpHandle lp(ddf_Matrix2LP(problem.get(), &error));
  CFID_DEMAND(error == ddf_NoError && lp != nullptr);
  ddf_LPSolve(lp.get(), ddf_DualSimplex, &error);
  if (error == ddf_NoError && lp->LPS == ddf_Optimal && SatisfiesEveryRow(constraints, lp->sol)) {
    return ddf_get_d(lp->optvalue);
  }
  // The problems posed here are feasible and bounded, so any other outcome is a numerical
  // breakdown of the double precision simplex, as on nearly parallel generators (a friction
  // pyramid of mu near 1e-6): it stops, or it ends at a point that misses a row by more than
  // rounding, because its zero is an absolute 1e-7 (its optimum then says nothing). The same
  // problem in GMP rationals (every double converts exactly) has the answer, at a few times the
  // cost, on these rare problems only.
  DdMatrixHandle exact(dd_CreateMatrix(rows, cols));
  CFID_DEMAND(exact != nullptr);
  exact->representation = dd_Inequality;
  exact->numbtype = dd_Rational;
  for (dd_rowrange i = 0; i < rows; ++i) {
    for (dd_colrange j = 0; j < cols; ++j) mpq_set_d(exact->matrix[i][j], constraints(i, j));
  }
  exact->objective = dd_LPmax;
  for (dd_colrange j = 0; j < cols; ++j) mpq_set_d(exact->rowvec[j], objective[j]);
  dd_ErrorType exact_error = dd_NoError;
  DdLpHandle exact_lp(dd_Matrix2LP(exact.get(), &exact_error));
  CFID_DEMAND(exact_error == dd_NoError && exact_lp != nullptr);
  dd_LPSolve(exact_lp.get(), dd_DualSimplex, &exact_error);
  CFID_DEMAND(exact_error == dd_NoError && exact_lp->LPS == dd_Optimal);
  return mpq_get_d(exact_lp->optvalue);
}

}  // namespace cfid::internal
