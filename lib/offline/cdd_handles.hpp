#pragma once
// Owning handles for cddlib's C objects, exact (dd_*) and floating (ddf_*). Private to lib/:
// cdd_adapter.cpp includes it, and tests/offline/cdd_format_test.cpp, which reads files with cddlib.

#include <memory>
#include <type_traits>

#include <gmp.h>  // before cdd.h, which would otherwise include it inside its extern "C"
#include <cddlib/setoper.h>
#include <cddlib/cdd.h>

#ifndef GMPRATIONAL
#error "cfid links libcddgmp: GMPRATIONAL must be defined (see cmake/FindCddgmp.cmake)"
#endif

namespace cfid::internal {

struct DdMatrixDeleter {
  void operator()(dd_MatrixPtr m) const { if (m != nullptr) dd_FreeMatrix(m); }
};
struct DdPolyhedraDeleter {
  void operator()(dd_PolyhedraPtr p) const { if (p != nullptr) dd_FreePolyhedra(p); }
};
struct DdLpDeleter {
  void operator()(dd_LPPtr lp) const { if (lp != nullptr) dd_FreeLPData(lp); }
};
struct DdfMatrixDeleter {
  void operator()(ddf_MatrixPtr m) const { if (m != nullptr) ddf_FreeMatrix(m); }
};
struct DdfLpDeleter {
  void operator()(ddf_LPPtr lp) const { if (lp != nullptr) ddf_FreeLPData(lp); }
};

using DdMatrixHandle = std::unique_ptr<std::remove_pointer_t<dd_MatrixPtr>, DdMatrixDeleter>;
using DdPolyhedraHandle =
    std::unique_ptr<std::remove_pointer_t<dd_PolyhedraPtr>, DdPolyhedraDeleter>;
using DdLpHandle = std::unique_ptr<std::remove_pointer_t<dd_LPPtr>, DdLpDeleter>;
using DdfMatrixHandle = std::unique_ptr<std::remove_pointer_t<ddf_MatrixPtr>, DdfMatrixDeleter>;
using DdfLpHandle = std::unique_ptr<std::remove_pointer_t<ddf_LPPtr>, DdfLpDeleter>;

}  // namespace cfid::internal
