#pragma once
/// @file
/// The neighbour graph of a set of contact formations: which formation a contact state changes to
/// when it changes (a peg tilting from face-face to edge-face, a block sliding from the floor into
/// floor + wall). Computed offline, stored in the library, and used by the tracker's transitions
/// and by `cfid simulate --trajectory` (docs/tracking.md).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cfid/model/contact.hpp"

namespace cfid {

/// An undirected graph over n formations.
///
/// Invariant: every list is strictly increasing, holds indices below size() but not its own, and
/// j is in i's list exactly when i is in j's.
class NeighbourGraph {
 public:
  NeighbourGraph() = default;
  /// @param neighbours `neighbours[i]`: the formations adjacent to formation i
  /// @throws cfid::Error if a list is not strictly increasing, holds its own index or an index
  ///   out of range, or the relation is not symmetric.
  explicit NeighbourGraph(std::vector<std::vector<std::uint32_t>> neighbours);

  /// The number of formations.
  [[nodiscard]] std::size_t size() const { return neighbours_.size(); }
  /// The formations adjacent to formation i, ascending.
  [[nodiscard]] const std::vector<std::uint32_t>& neighbours(std::size_t i) const { return neighbours_[i]; }
  /// The number of edges (each pair counted once).
  [[nodiscard]] std::size_t edge_count() const;
  [[nodiscard]] bool operator==(const NeighbourGraph& other) const { return neighbours_ == other.neighbours_; }

 private:
  std::vector<std::vector<std::uint32_t>> neighbours_;
};

/// Two contacts are the same contact when each coordinate of their points differs by at most this
/// times the larger of 1 and the largest coordinate of the set, and each of their unit normals'
/// by at most this: cddlib's zero of the floating compile, far below any real feature's size.
inline constexpr double kSameContactTolerance = 1e-7;

/// The neighbour graph of `formations`: formations i and j are neighbours when
/// - the contacts of one are a subset of the other's (kSameContactTolerance), so that the
///   state changes by making or breaking contacts, or
/// - they have the same feature set (FeatureSetName) at neighbouring orientations of the pose
///   grid: both have an orientation offset, and on every Euler axis their angles are equal or
///   adjacent among the distinct angles the formations take on that axis (so the grid is read
///   from the formations themselves, whatever its resolution).
/// Runs in time near-linear in the contacts for sets whose formations share few contacts.
[[nodiscard]] NeighbourGraph ComputeNeighbours(const std::vector<ContactFormation>& formations);

}  // namespace cfid
