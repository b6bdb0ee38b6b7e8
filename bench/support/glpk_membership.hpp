#pragma once
// Cone membership by GLPK's simplex, the dedicated LP solver a user would reach for: the baseline
// the face-form kernel is compared with. Benchmarks only (GLPK is not a dependency of the
// library).

#include <memory>

#include "cfid/model/cone.hpp"
#include "cfid/model/wrench.hpp"

struct glp_prob;

namespace cfid::bench {

/// Whether a contact wrench w is in K = { H c : c >= 0 }: the feasibility LP `H c = w, c >= 0`,
/// kept in one GLPK problem object. Between calls only the six right-hand sides change, and the
/// dual simplex restarts from the previous basis (which stays dual feasible: the objective is
/// zero), GLPK's fastest use for a stream of readings.
class GlpkMembership {
 public:
  explicit GlpkMembership(const SpanForm& span);
  ~GlpkMembership();
  GlpkMembership(const GlpkMembership&) = delete;
  GlpkMembership& operator=(const GlpkMembership&) = delete;

  /// Whether `w` (a contact wrench) is in the cone.
  [[nodiscard]] bool Contains(const Wrench& w);

 private:
  struct Deleter {
    void operator()(glp_prob* p) const;
  };
  std::unique_ptr<glp_prob, Deleter> problem_;
};

}  // namespace cfid::bench
