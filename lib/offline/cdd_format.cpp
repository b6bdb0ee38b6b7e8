#include "cfid/offline/cdd_format.hpp"

#include <sstream>

#include "offline/exact_face_form.hpp"

namespace cfid {
namespace {

// The comment line (a name has no control character, so no line break: ContactFormation).
std::string Comment(const std::string& name, const char* what) {
  return "* cfid: " + std::string(what) + " of hypothesis " + name + "\n";
}

// One row `[0, sign * v]`.
void WriteRow(std::ostringstream& out, const internal::RationalVector6& v, int sign) {
  out << " 0";
  for (const mpq_class& x : v) out << " " << mpq_class(sign * x).get_str();
  out << "\n";
}

}  // namespace

std::string CddInequalities(const ContactFormation& formation) {
  const internal::RationalFaceRows rows =
      *internal::ExactFaceRows(formation, internal::ExactMethod::kAuto);  // kAuto always answers
  const std::size_t a = rows.inequalities.size(), e = rows.equalities.size();
  std::ostringstream out;
  out << Comment(formation.name(), "face form A w <= 0, E w = 0 (E as linearity rows)") << "H-representation\n";
  if (e > 0) {
    out << "linearity " << e;
    for (std::size_t i = 0; i < e; ++i) out << " " << a + i + 1;  // 1-based
    out << "\n";
  }
  out << "begin\n " << a + e << " 7 rational\n";
  // Each row scaled to a primitive integer vector (the same half-space or hyperplane): integers
  // are what every reader takes, and cddlib's reader leaks on fractions (a GMP integer per
  // number, seen by LeakSanitizer).
  for (internal::RationalVector6 row : rows.inequalities) {
    internal::MakePrimitive(row);
    WriteRow(out, row, -1);
  }
  for (internal::RationalVector6 row : rows.equalities) {
    internal::MakePrimitive(row);
    WriteRow(out, row, -1);
  }
  out << "end\n";
  return out.str();
}

std::string CddGenerators(const ContactFormation& formation) {
  const std::vector<internal::RationalVector6> generators = internal::ExactGenerators(formation);
  std::ostringstream out;
  out << Comment(formation.name(), "generators h = [d ; r x d] as rays") << "V-representation\nbegin\n "
      << generators.size() << " 7 rational\n";
  for (const internal::RationalVector6& h : generators) WriteRow(out, h, 1);
  out << "end\n";
  return out.str();
}

}  // namespace cfid
