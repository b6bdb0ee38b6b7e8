#include "cfid/offline/neighbours.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>

#include "cfid/common/error.hpp"

namespace cfid {
namespace {

// Euler angles closer than this (radians) are one level of the pose grid: the grid's angles are
// computed the same way for every formation, so equal levels agree to rounding.
constexpr double kSameAngle = 1e-12;

// Disjoint sets over the contacts, merged as equal contacts are found.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t Find(std::size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void Merge(std::size_t a, std::size_t b) { parent_[Find(a)] = Find(b); }

 private:
  std::vector<std::size_t> parent_;
};

// Per formation, its contacts as the ascending, distinct numbers of the equal-contact classes.
std::vector<std::vector<std::size_t>> ContactClasses(const std::vector<ContactFormation>& formations) {
  struct Entry {
    std::size_t formation;
    const Contact* contact;
  };
  std::vector<Entry> entries;
  double scale = 1;
  for (std::size_t i = 0; i < formations.size(); ++i) {
    for (const Contact& c : formations[i].contacts()) {
      entries.push_back({i, &c});
      scale = std::max(scale, c.point.cwiseAbs().maxCoeff());
    }
  }
  const double point_tolerance = kSameContactTolerance * scale;
  // A sweep along x: only contacts within the tolerance in x can be equal. Each contact is
  // compared back until the first equal one (whose class already holds the earlier copies).
  std::vector<std::size_t> order(entries.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return entries[a].contact->point.x() < entries[b].contact->point.x();
  });
  DisjointSets classes(entries.size());
  for (std::size_t k = 1; k < order.size(); ++k) {
    const Contact& c = *entries[order[k]].contact;
    for (std::size_t m = k; m-- > 0;) {
      const Contact& d = *entries[order[m]].contact;
      if (c.point.x() - d.point.x() > point_tolerance) break;
      if ((c.point - d.point).cwiseAbs().maxCoeff() <= point_tolerance &&
          (c.normal - d.normal).cwiseAbs().maxCoeff() <= kSameContactTolerance) {
        classes.Merge(order[k], order[m]);
        break;
      }
    }
  }
  std::vector<std::vector<std::size_t>> sets(formations.size());
  for (std::size_t e = 0; e < entries.size(); ++e) sets[entries[e].formation].push_back(classes.Find(e));
  for (std::vector<std::size_t>& s : sets) {
    std::sort(s.begin(), s.end());
    s.erase(std::unique(s.begin(), s.end()), s.end());
  }
  return sets;
}

// Per axis, the level of each formation's angle among the distinct angles of that axis (-1 for a
// formation with no orientation offset).
std::vector<std::array<long, 3>> GridLevels(const std::vector<ContactFormation>& formations) {
  std::vector<std::array<long, 3>> levels(formations.size(), {-1, -1, -1});
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> angles;
    for (const ContactFormation& f : formations) {
      if (f.orientation_offset()) angles.push_back((*f.orientation_offset())[axis]);
    }
    std::sort(angles.begin(), angles.end());
    std::vector<double> distinct;
    for (double a : angles) {
      if (distinct.empty() || a - distinct.back() > kSameAngle) distinct.push_back(a);
    }
    for (std::size_t i = 0; i < formations.size(); ++i) {
      if (!formations[i].orientation_offset()) continue;
      const double a = (*formations[i].orientation_offset())[axis];
      // The last distinct angle at most a + kSameAngle: the level a was merged into.
      const auto it = std::upper_bound(distinct.begin(), distinct.end(), a + kSameAngle);
      levels[i][axis] = static_cast<long>(it - distinct.begin()) - 1;
    }
  }
  return levels;
}

}  // namespace

NeighbourGraph::NeighbourGraph(std::vector<std::vector<std::uint32_t>> neighbours)
    : neighbours_(std::move(neighbours)) {
  const std::size_t n = neighbours_.size();
  auto where = [](std::size_t i) { return "neighbour list " + std::to_string(i); };
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<std::uint32_t>& list = neighbours_[i];
    for (std::size_t k = 0; k < list.size(); ++k) {
      CFID_THROW_UNLESS(list[k] < n, where(i) + " holds index " + std::to_string(list[k]) +
                                         ", out of range (there are " + std::to_string(n) + " formations)");
      CFID_THROW_UNLESS(list[k] != i, where(i) + " holds its own index");
      CFID_THROW_UNLESS(k == 0 || list[k - 1] < list[k], where(i) + " is not strictly increasing");
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t j : neighbours_[i]) {
      const std::vector<std::uint32_t>& back = neighbours_[j];
      CFID_THROW_UNLESS(std::binary_search(back.begin(), back.end(), static_cast<std::uint32_t>(i)),
                        where(i) + " holds " + std::to_string(j) + ", whose list does not hold " +
                            std::to_string(i) + " (the graph is undirected)");
    }
  }
}

std::size_t NeighbourGraph::edge_count() const {
  std::size_t ends = 0;
  for (const std::vector<std::uint32_t>& list : neighbours_) ends += list.size();
  return ends / 2;
}

NeighbourGraph ComputeNeighbours(const std::vector<ContactFormation>& formations) {
  const std::size_t n = formations.size();
  std::vector<std::vector<std::uint32_t>> adjacent(n);
  auto link = [&](std::size_t i, std::size_t j) {
    adjacent[i].push_back(static_cast<std::uint32_t>(j));
    adjacent[j].push_back(static_cast<std::uint32_t>(i));
  };
  // Subsets: a formation's candidates are those holding its rarest contact.
  const std::vector<std::vector<std::size_t>> sets = ContactClasses(formations);
  std::map<std::size_t, std::vector<std::size_t>> holders;
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t c : sets[j]) holders[c].push_back(j);
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t rarest = sets[i].front();
    for (std::size_t c : sets[i]) {
      if (holders[c].size() < holders[rarest].size()) rarest = c;
    }
    for (std::size_t j : holders[rarest]) {
      // A pair of equal sets is found from both ends: linked once, from the lower index.
      const bool larger = sets[j].size() > sets[i].size() || (sets[j].size() == sets[i].size() && j > i);
      if (j != i && larger && std::includes(sets[j].begin(), sets[j].end(), sets[i].begin(), sets[i].end())) {
        link(i, j);
      }
    }
  }
  // The same feature set at neighbouring orientations: within each set, the formations at the
  // 26 neighbouring cells of the grid (3 axes).
  const std::vector<std::array<long, 3>> levels = GridLevels(formations);
  std::map<std::string, std::map<std::array<long, 3>, std::vector<std::size_t>>> cells;
  for (std::size_t i = 0; i < n; ++i) {
    if (formations[i].orientation_offset()) cells[FeatureSetName(formations[i].name())][levels[i]].push_back(i);
  }
  for (const auto& [set, grid] : cells) {
    for (const auto& [cell, members] : grid) {
      for (long dx = -1; dx <= 1; ++dx) {
        for (long dy = -1; dy <= 1; ++dy) {
          for (long dz = -1; dz <= 1; ++dz) {
            const auto other = grid.find({cell[0] + dx, cell[1] + dy, cell[2] + dz});
            if (other == grid.end()) continue;
            for (std::size_t i : members) {
              for (std::size_t j : other->second) {
                if (i < j) link(i, j);
              }
            }
          }
        }
      }
    }
  }
  for (std::vector<std::uint32_t>& list : adjacent) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return NeighbourGraph(std::move(adjacent));
}

}  // namespace cfid
