#pragma once
// Three contacts collinear in the user's geometry but not in its doubles: their exact cone is
// 6-dimensional by about 1e-16, the cone they describe 5-dimensional (OnlineFaceForm), for the
// tests of a cone thin by rounding (double_description_test, nesting_test).

#include <array>

#include "cfid/model/contact.hpp"

namespace cfid::testing {

inline std::array<Contact, 3> CollinearToRoundingContacts() {
  const double mu = 0.74726486505679901;
  const Vector3 points[3] = {Vector3(4.1535083940006343, 2.2021661570221038, 2.9787552900952883),
                             Vector3(3.2923451131748953, -1.6964356688754569, -1.4789488133757198),
                             Vector3(3.5431607108963652, -0.56095977363883642, -0.18063321623894821)};
  const Vector3 normals[3] = {Vector3(0.58552838916173067, -0.39645260630829954, 0.70709393749135285),
                              Vector3(0.51494131911780794, -0.044818100541816598, 0.8560530215641059),
                              Vector3(0.54831225385999427, 0.44911387823836324, 0.70544340427894692)};
  std::array<Contact, 3> contacts;
  for (int k = 0; k < 3; ++k) {
    contacts[k].point = points[k];
    contacts[k].normal = normals[k];
    contacts[k].mu = mu;
    contacts[k].pyramid_sides = 4;
  }
  return contacts;
}

}  // namespace cfid::testing
