#pragma once
// A face form small enough to check by hand: the quadrant cone of contact wrenches
// {fx >= 0, fy >= 0, fz = mx = my = mz = 0}, of dimension 2.

#include "cfid/model/cone.hpp"

namespace cfid::testing {

inline FaceForm QuadrantFaceForm() {
  RowMatrix A(2, 6);
  A << -1, 0, 0, 0, 0, 0,  //
      0, -1, 0, 0, 0, 0;
  RowMatrix E(4, 6);
  E << 0, 0, 1, 0, 0, 0,  //
      0, 0, 0, 1, 0, 0,   //
      0, 0, 0, 0, 1, 0,   //
      0, 0, 0, 0, 0, 1;
  return FaceForm(A, E);
}

}  // namespace cfid::testing
