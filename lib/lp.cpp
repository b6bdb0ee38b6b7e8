#include "cfid/lp.hpp"

#include "cdd_adapter.hpp"
#include "cfid/error.hpp"

namespace cfid {

double LpSeparation(const SpanForm& span, const Wrench& w) {
  CFID_THROW_UNLESS(span.generators.cols() > 0, "a span form needs at least one generator");
  CFID_THROW_UNLESS(w.allFinite(), "the wrench must be finite");
  // A positive scaling of a generator leaves the cone unchanged; unit columns suit cddlib's zero.
  return internal::FloatingFarkasSeparation(span.generators.colwise().normalized(), w);
}

}  // namespace cfid
