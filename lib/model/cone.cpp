#include "cfid/model/cone.hpp"

#include <cmath>
#include <sstream>

#include "cfid/common/error.hpp"

namespace cfid {
namespace {

constexpr double kUnitRowTolerance = 1e-9;

void CheckUnitRows(const RowMatrix& rows, const char* what) {
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    const double norm = rows.row(i).norm();
    if (!(std::abs(norm - 1.0) <= kUnitRowTolerance)) {
      std::ostringstream out;
      out << what << " row " << i << " does not have unit norm (|row| = " << norm << ")";
      throw Error(out.str());
    }
  }
}

}  // namespace

SpanForm MakeSpanForm(const ContactFormation& formation) {
  SpanForm span{GeneratorMatrix(6, formation.generator_count())};
  Eigen::Index column = 0;
  for (const Contact& contact : formation.contacts()) {
    const Eigen::Matrix3Xd edges = FrictionPyramidEdges(contact);
    for (Eigen::Index k = 0; k < edges.cols(); ++k, ++column) {
      const Vector3 d = edges.col(k);
      span.generators.col(column) << d, contact.point.cross(d);
    }
  }
  return span;
}

SpanForm MakeDominantSpanForm(const ContactFormation& formation, std::size_t dominant, double share) {
  const std::vector<Contact>& contacts = formation.contacts();
  CFID_THROW_UNLESS(dominant < contacts.size(), "the dominant contact " + std::to_string(dominant) +
                                                    " is not a contact of '" + formation.name() + "'");
  CFID_THROW_UNLESS(share > 0 && share <= 1, "the dominant contact's share must be in (0, 1]");
  const SpanForm all = MakeSpanForm(formation);
  const Contact& c = contacts[dominant];
  const Vector3 n = PyramidNormal(c);  // a frictionless contact's edge: in its own cone
  Wrench normal;
  normal << n, c.point.cross(n);
  SpanForm span{GeneratorMatrix(6, all.generators.cols())};
  Eigen::Index column = 0, first = 0;
  for (std::size_t j = 0; j < contacts.size(); ++j) {
    const Eigen::Index edges = PyramidEdgeCount(contacts[j]);
    for (Eigen::Index k = first; k < first + edges; ++k, ++column) {
      span.generators.col(column) = j == dominant ? Wrench(all.generators.col(k))
                                                  : Wrench(normal + share * all.generators.col(k));
    }
    first += edges;
  }
  return span;
}

FaceForm::FaceForm(RowMatrix inequalities, RowMatrix equalities)
    : A_(std::move(inequalities)), E_(std::move(equalities)) {
  CheckUnitRows(A_, "inequality");
  CheckUnitRows(E_, "equality");
  CFID_THROW_UNLESS(E_.rows() <= 6, "a face form has at most 6 independent equalities");
}

double FaceForm::Violation(const Wrench& w) const {
  double violation = -std::numeric_limits<double>::infinity();
  if (A_.rows() > 0) violation = (A_ * w).maxCoeff();
  if (E_.rows() > 0) violation = std::max(violation, (E_ * w).cwiseAbs().maxCoeff());
  return violation;
}

}  // namespace cfid
