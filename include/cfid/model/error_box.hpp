#pragma once
/// @file
/// The bounded sensor-error model in frame C (paper eqs. 8–11).

#include "cfid/model/wrench.hpp"

namespace cfid {

/// The box `ĝ_C - δg_C <= g_C <= ĝ_C + δg_C` (eq. 11) around a reading, stored as its half
/// widths `δg_C`.
///
/// Invariant: every half width is finite and strictly positive (a zero bound would make the
/// default weight `Q = diag(1/δg_C²)` of eq. 35 infinite).
class ErrorBox {
 public:
  /// Bounds given per sensor component, `δg_S`: `δg_C = |T_f| δg_S` with `|.|` element-wise
  /// (eqs. 9–10 for every component).
  /// @throws cfid::Error if a bound is not finite and positive.
  [[nodiscard]] static ErrorBox FromSensorBounds(const SensorFrame& frame, const Wrench& bounds_S);
  /// Bounds already expressed in C, as the paper's Table 2 lists them.
  /// @throws cfid::Error if a bound is not finite and positive.
  [[nodiscard]] static ErrorBox FromCBounds(const Wrench& bounds_C);

  /// `δg_C`, the half widths in C.
  const Wrench& half_widths() const { return half_widths_; }
  /// The lower corner `ĝ_C - δg_C` of the box around the reading `g_hat_C`.
  [[nodiscard]] Wrench lower(const Wrench& g_hat_C) const { return g_hat_C - half_widths_; }
  /// The upper corner `ĝ_C + δg_C`.
  [[nodiscard]] Wrench upper(const Wrench& g_hat_C) const { return g_hat_C + half_widths_; }
  /// Whether `g_C` lies in the box around `g_hat_C` (bounds included).
  [[nodiscard]] bool Contains(const Wrench& g_hat_C, const Wrench& g_C) const;

 private:
  explicit ErrorBox(const Wrench& half_widths) : half_widths_(half_widths) {}
  Wrench half_widths_;
};

}  // namespace cfid
