#pragma once
// Deterministic random contact formations for property tests.

#include <random>
#include <string>

#include "cfid/model/contact.hpp"

namespace cfid::testing {

struct RandomFormationSpec {
  int contacts = 1;
  int pyramid_sides = 8;
  double mu = 0.3;
  /// Largest angle of a normal from +z in radians; pi gives any direction (cones that may
  /// contain lines).
  double max_tilt = M_PI / 3;
};

/// Contacts at points uniform in [-5, 5]^3 (not on any dyadic grid) with unit normals within
/// `max_tilt` of +z.
inline ContactFormation RandomFormation(const RandomFormationSpec& spec, std::mt19937_64& rng,
                                        const std::string& name = "random") {
  std::uniform_real_distribution<double> coordinate(-5.0, 5.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Contact> contacts;
  for (int j = 0; j < spec.contacts; ++j) {
    Contact c;
    c.type = ContactType::kB;
    c.point = Vector3(coordinate(rng), coordinate(rng), coordinate(rng));
    const double cos_tilt = 1.0 - unit(rng) * (1.0 - std::cos(spec.max_tilt));
    const double azimuth = 2 * M_PI * unit(rng);
    const double sin_tilt = std::sqrt(1.0 - cos_tilt * cos_tilt);
    c.normal = Vector3(sin_tilt * std::cos(azimuth), sin_tilt * std::sin(azimuth), cos_tilt);
    c.mu = spec.mu;
    c.pyramid_sides = spec.pyramid_sides;
    contacts.push_back(c);
  }
  return ContactFormation(name, std::move(contacts));
}

}  // namespace cfid::testing
