// cddlib's formats (lib/offline/cdd_format.cpp): each formation's .ine and .ext, read back with cddlib's
// own reader in rational arithmetic, are its exact cone: the .ext's rays are the library's
// generators, the .ine's rows round to the library's face form, and cddlib's own exact
// conversion of the .ext gives the .ine's facets.

#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <gmpxx.h>

#include "cfid/io/hypotheses.hpp"
#include "cfid/offline/cdd_format.hpp"
#include "cfid/offline/library.hpp"
#include "offline/cdd_adapter.hpp"
#include "offline/cdd_handles.hpp"

namespace cfid {
namespace {

using Matrix = internal::DdMatrixHandle;

// The paper's nine formations (full-dimensional, 5- and 3-dimensional cones), compiled once.
// cddlib's reader below needs its global constants, which cfid's adapter sets once per process
// and frees at exit (so the test must not do either).
const Library& PaperLibrary() {
  static const Library library = [] {
    internal::InitializeCddlib();
    return CompileLibrary(LoadHypotheses(std::string(CFID_SOURCE_DIR) + "/examples/paper/hypotheses.json"));
  }();
  return library;
}

// `text` through cddlib's file reader.
Matrix Read(const std::string& text) {
  std::FILE* file = fmemopen(const_cast<char*>(text.data()), text.size(), "r");
  EXPECT_NE(file, nullptr);
  dd_ErrorType error = dd_NoError;
  Matrix m(dd_PolyFile2Matrix(file, &error));
  std::fclose(file);
  EXPECT_EQ(error, dd_NoError) << text;
  return m;
}

// Row i of `m` without its first column, rounded to doubles and scaled to unit norm.
Eigen::Matrix<double, 6, 1> UnitRow(const Matrix& m, long i) {
  Eigen::Matrix<double, 6, 1> v;
  for (long j = 0; j < 6; ++j) v[j] = mpq_get_d(m->matrix[i][j + 1]);
  return v.normalized();
}

// Whether rows i of `a` and k of `b` are positive multiples of each other, exactly.
bool SameRay(const Matrix& a, long i, const Matrix& b, long k) {
  const mpq_class zero;
  for (long j = 1; j < 7; ++j) {
    if (sgn(mpq_class(a->matrix[i][j])) != sgn(mpq_class(b->matrix[k][j]))) return false;
    for (long l = j + 1; l < 7; ++l) {
      if (mpq_class(a->matrix[i][j]) * mpq_class(b->matrix[k][l]) != mpq_class(a->matrix[i][l]) * mpq_class(b->matrix[k][j])) {
        return false;
      }
    }
  }
  return true;
}

constexpr double kRounding = 1e-15;

TEST(CddFormatTest, InequalitiesRoundToTheLibrarysFaceForm) {
  for (const CompiledFormation& f : PaperLibrary().formations()) {
    SCOPED_TRACE(f.formation.name());
    const Matrix m = Read(CddInequalities(f.formation));
    ASSERT_NE(m, nullptr);
    const RowMatrix& A = f.face.inequalities();
    const RowMatrix& E = f.face.equalities();
    EXPECT_EQ(m->representation, dd_Inequality);
    EXPECT_EQ(m->numbtype, dd_Rational);
    ASSERT_EQ(m->rowsize, A.rows() + E.rows());
    ASSERT_EQ(m->colsize, 7);
    EXPECT_EQ(set_card(m->linset), E.rows());
    for (long i = 0; i < m->rowsize; ++i) {
      const bool equality = i >= A.rows();
      EXPECT_EQ(set_member(i + 1, m->linset) != 0, equality) << "row " << i;
      EXPECT_EQ(mpq_sgn(m->matrix[i][0]), 0);
      for (long j = 1; j < 7; ++j) EXPECT_EQ(mpz_cmp_ui(mpq_denref(m->matrix[i][j]), 1), 0) << "row " << i;
      // b - A x >= 0 with b = 0: the file's row is -a.
      const Eigen::Matrix<double, 6, 1> row = equality ? E.row(i - A.rows()).transpose() : A.row(i).transpose();
      EXPECT_LE((UnitRow(m, i) + row).cwiseAbs().maxCoeff(), kRounding) << "row " << i;
    }
  }
}

TEST(CddFormatTest, GeneratorsAreTheLibrarysRaysInIntegers) {
  for (const CompiledFormation& f : PaperLibrary().formations()) {
    SCOPED_TRACE(f.formation.name());
    const Matrix m = Read(CddGenerators(f.formation));
    ASSERT_NE(m, nullptr);
    const GeneratorMatrix& H = f.span.generators;
    EXPECT_EQ(m->representation, dd_Generator);
    ASSERT_EQ(m->rowsize, H.cols());
    ASSERT_EQ(m->colsize, 7);
    EXPECT_EQ(set_card(m->linset), 0);
    for (long k = 0; k < m->rowsize; ++k) {
      EXPECT_EQ(mpq_sgn(m->matrix[k][0]), 0) << "generator " << k << " is not a ray";
      for (long j = 1; j < 7; ++j) EXPECT_EQ(mpz_cmp_ui(mpq_denref(m->matrix[k][j]), 1), 0);
      EXPECT_LE((UnitRow(m, k) - H.col(k).normalized()).cwiseAbs().maxCoeff(), kRounding) << "generator " << k;
    }
  }
}

// cddlib's own exact conversion of the .ext gives the .ine's facets: the two files describe one
// cone (on the full-dimensional face-face cone, whose facets are unique up to scaling).
TEST(CddFormatTest, CddlibConvertsTheGeneratorsToTheSameFacets) {
  const CompiledFormation& f = PaperLibrary().formations().front();
  ASSERT_EQ(f.face.dimension(), 6);
  const Matrix generators = Read(CddGenerators(f.formation));
  const Matrix inequalities = Read(CddInequalities(f.formation));
  ASSERT_NE(generators, nullptr);
  ASSERT_NE(inequalities, nullptr);
  dd_ErrorType error = dd_NoError;
  const internal::DdPolyhedraHandle poly(dd_DDMatrix2Poly(generators.get(), &error));
  ASSERT_EQ(error, dd_NoError);
  const Matrix facets(dd_CopyInequalities(poly.get()));
  ASSERT_EQ(facets->rowsize, inequalities->rowsize);
  EXPECT_EQ(facets->rowsize, 132);
  EXPECT_EQ(set_card(facets->linset), 0);
  for (long i = 0; i < facets->rowsize; ++i) {
    bool found = false;
    for (long k = 0; k < inequalities->rowsize && !found; ++k) found = SameRay(facets, i, inequalities, k);
    EXPECT_TRUE(found) << "cddlib's facet " << i << " is not in the .ine";
  }
}

TEST(CddFormatTest, TheCommentLineNamesTheHypothesis) {
  const ContactFormation& f = PaperLibrary().formations().front().formation;
  const std::string text = CddInequalities(f);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "* cfid: face form A w <= 0, E w = 0 (E as linearity rows) of hypothesis face-face");
  const std::string rays = CddGenerators(f);
  EXPECT_EQ(rays.substr(0, rays.find('\n')), "* cfid: generators h = [d ; r x d] as rays of hypothesis face-face");
}

}  // namespace
}  // namespace cfid
