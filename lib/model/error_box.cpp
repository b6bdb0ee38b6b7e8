#include "cfid/model/error_box.hpp"

#include <sstream>

#include "cfid/common/error.hpp"

namespace cfid {
namespace {

void CheckBounds(const Wrench& bounds, const char* what) {
  for (int i = 0; i < 6; ++i) {
    if (!(std::isfinite(bounds[i]) && bounds[i] > 0)) {
      std::ostringstream out;
      out << what << "[" << i << "] must be finite and > 0 (got " << bounds[i] << ")";
      throw Error(out.str());
    }
  }
}

}  // namespace

ErrorBox ErrorBox::FromSensorBounds(const SensorFrame& frame, const Wrench& bounds_S) {
  CheckBounds(bounds_S, "bounds");
  return ErrorBox(frame.force_transform().cwiseAbs() * bounds_S);
}

ErrorBox ErrorBox::FromCBounds(const Wrench& bounds_C) {
  CheckBounds(bounds_C, "bounds_C");
  return ErrorBox(bounds_C);
}

bool ErrorBox::Contains(const Wrench& g_hat_C, const Wrench& g_C) const {
  return ((g_C - g_hat_C).cwiseAbs().array() <= half_widths_.array()).all();
}

}  // namespace cfid
