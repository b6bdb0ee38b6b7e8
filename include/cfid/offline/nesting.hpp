#pragma once
/// @file
/// Which formations' cones lie inside which: the nesting relation of a library, decided exactly
/// offline. Formations nest (a vertex-face cone lies in the face-face cone that has its corner;
/// the peg on the floor is inside "floor + wall"), and a reading that one explains the other
/// explains too; the identifier uses the relation for its prior and to say which larger
/// formations also fit (docs/identification.md).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cfid {

struct CompiledFormation;

/// The nesting of n cones: for each cone i, the cones j != i with `K_i ⊆ K_j` (its containers).
/// Two equal cones contain each other.
///
/// Invariant: every list is strictly increasing, does not hold its own index, and holds indices
/// below size().
class Nesting {
 public:
  Nesting() = default;
  Nesting(const Nesting&) = default;
  Nesting& operator=(const Nesting&) = default;
  Nesting(Nesting&&) = default;
  Nesting& operator=(Nesting&&) = default;

  /// @param containers `containers[i]`: the cones that contain cone i
  /// @throws cfid::Error if a list is not strictly increasing, holds its own index or an index
  ///   out of range.
  explicit Nesting(std::vector<std::vector<std::uint32_t>> containers);

  /// The number of cones.
  [[nodiscard]] std::size_t size() const { return containers_.size(); }
  /// The cones j != i with `K_i ⊆ K_j`, ascending.
  [[nodiscard]] const std::vector<std::uint32_t>& containers(std::size_t i) const {
    return containers_[i];
  }
  /// The cones j != i with `K_j ⊆ K_i`, ascending.
  [[nodiscard]] const std::vector<std::uint32_t>& nested(std::size_t i) const { return nested_[i]; }
  /// Whether `K_inner ⊆ K_outer` (true when inner == outer).
  [[nodiscard]] bool Contains(std::size_t outer, std::size_t inner) const;
  /// Whether `K_inner` lies inside `K_outer` and is not equal to it.
  [[nodiscard]] bool StrictlyContains(std::size_t outer, std::size_t inner) const {
    return outer != inner && Contains(outer, inner) && !Contains(inner, outer);
  }

  [[nodiscard]] bool operator==(const Nesting& other) const { return containers_ == other.containers_; }

 private:
  std::vector<std::vector<std::uint32_t>> containers_;
  std::vector<std::vector<std::uint32_t>> nested_;
};

/// The nesting of compiled formations: `K_i ⊆ K_j` exactly when every generator of i satisfies
/// j's face form (`A_j h <= 0`, `E_j h = 0`).
///
/// Decided in exact arithmetic. Each product `a . h` of a stored unit row and a generator is
/// first evaluated in floating point with a proven bound on its error (the rows of an exact face
/// form are its exact rows rounded once; the generators are formed from exactly representable
/// points and pyramid edges); only products within that bound of zero, which include every
/// generator that lies on a facet, are decided with the face form's exact rows (those the
/// compile's exact conversion produced) and the exact generator. For a formation compiled with
/// Arithmetic::kFloating, whose rows only passed a 1e-7 check, no exact rows exist: a product
/// within 1e-6 of the generator's norm counts as zero (the generator on the facet), one beyond
/// it has the sign it shows.
[[nodiscard]] Nesting ComputeNesting(const std::vector<CompiledFormation>& formations);

}  // namespace cfid
