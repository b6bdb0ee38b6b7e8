#pragma once
// The two ways to an exact face form, behind ComputeFaceForm(formation, Arithmetic::kExact).
// Private to lib/ (and its tests, which compare the two).

#include <optional>

#include "cfid/cone.hpp"
#include "cfid/contact.hpp"

namespace cfid::internal {

enum class ExactMethod {
  /// cddlib's double description in GMP rationals, then the exact check.
  kDoubleDescription,
  /// cddlib in double precision, each facet then rebuilt and certified in exact arithmetic, the
  /// facet set proved complete by its ridges (see double_description.cpp).
  kCertifiedFloating,
  /// kCertifiedFloating, falling back to kDoubleDescription when the certificate fails.
  /// Measured (bench/compile_bench.cpp) it is 4-7x faster than kDoubleDescription for random
  /// cones of 32 and 64 generators and about as fast for small ones; the paper's symmetric
  /// face-face cone, whose short rationals cddlib converts fast, costs 1.4x more.
  kAuto,
};

/// The exact, verified face form of `formation` by `method`; nullopt only for
/// kCertifiedFloating when its certificate fails.
[[nodiscard]] std::optional<FaceForm> ExactFaceForm(const ContactFormation& formation,
                                                    ExactMethod method);

}  // namespace cfid::internal
