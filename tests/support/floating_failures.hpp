#pragma once
// Formations whose floating-point conversion fails its check, for the tests that a compile on
// several processes reports the failure of the first one in file order, as a one-job compile
// does (library_test, compile_cli_test, mpi_cli_test).

#include <cmath>
#include <vector>

#include "cfid/model/contact.hpp"

namespace cfid::testing {

// A twin of a contact 1e-7 from it with another normal makes a sliver the floating check
// refuses: its generators lie within the check's tolerance of facets they do not span.
// Formation 0 (twenty contacts on a ring and the twin) fails after a larger hull than formation
// 1 (three corners and the twin), so with two jobs 1's failure arrives first; formation 2 (an
// edge of two contacts) compiles.
inline std::vector<ContactFormation> FloatingFailureFormations() {
  const auto contact = [](const Vector3& point, const Vector3& normal) {
    Contact c;
    c.point = point;
    c.normal = normal.normalized();
    c.mu = 0.3;
    c.pyramid_sides = 8;
    return c;
  };
  const Vector3 up = Vector3::UnitZ();
  const Vector3 tilted(0, 1, 1);
  std::vector<Contact> ring;
  for (int i = 0; i < 20; ++i) {
    const double angle = 2 * M_PI * i / 20;
    ring.push_back(contact(Vector3(std::cos(angle), std::sin(angle), 0), up));
  }
  ring.push_back(contact(Vector3(1 + 1e-7, 0, 0), tilted));
  return {ContactFormation("ring-and-twin", ring),
          ContactFormation("corners-and-twin", {contact(Vector3(0, 0, 0), up), contact(Vector3(1e-7, 0, 0), tilted),
                                                contact(Vector3(1, 0, 0), up), contact(Vector3(0, 1, 0), Vector3(1, 0, 1))}),
          ContactFormation("edge", {contact(Vector3(0, 0, 0), up), contact(Vector3(1, 0, 0), up)})};
}

}  // namespace cfid::testing
