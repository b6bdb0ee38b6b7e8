#pragma once
// The cones cfid's benchmarks time, shared by bench/ (Google Benchmark) and `cfid bench`.

#include <cstdint>

#include "cfid/model/cone.hpp"
#include "cfid/model/contact.hpp"
#include "cfid/online/monte_carlo.hpp"

namespace cfid::bench {

/// `contacts` random type-B contacts with `sides`-sided pyramids and mu = 0.3: points uniform in
/// a 10 cm cube centred on the origin, normals uniform on the cap within 60 degrees of +z (a
/// pointed cone). Deterministic: the contacts of a smaller formation are the first ones of a
/// larger one with the same side count.
[[nodiscard]] ContactFormation RandomFormation(int contacts, int sides);

/// The paper's face-face hypothesis (examples/paper/hypotheses.json): four type-B contacts at
/// (±1.25, ±4.12, -5) cm, normal +z, mu = 0.3, m = 8; 132 facets.
[[nodiscard]] ContactFormation PaperFaceFace();

/// `count` readings g = -H c with c uniform in [0, 1]^K: every one consistent with the cone,
/// so a membership test does all of its work on each (no early exit), and an LP is feasible.
[[nodiscard]] MonteCarloSet InteriorReadings(const SpanForm& span, Eigen::Index count,
                                             std::uint64_t seed);

}  // namespace cfid::bench
