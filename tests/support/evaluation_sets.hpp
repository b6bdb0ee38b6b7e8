#pragma once
// The bundled evaluation sets (examples/evaluation/), loaded and compiled once per test binary.

#include <string>
#include <vector>

#include "cfid/io/hypotheses.hpp"
#include "cfid/model/contact.hpp"
#include "cfid/offline/library.hpp"

namespace cfid::testing {

inline const std::string kPlateHypothesesPath =
    std::string(CFID_SOURCE_DIR) + "/examples/paper/hypotheses.json";
inline const std::string kPlateDir = std::string(CFID_SOURCE_DIR) + "/examples/evaluation/plate";
inline const std::string kPegDir = std::string(CFID_SOURCE_DIR) + "/examples/evaluation/peg-in-hole";

/// The paper's peg on a plate: nine formations, every contact on the face z = -5, normal +z.
inline const std::vector<ContactFormation>& PlateHypotheses() {
  static const std::vector<ContactFormation> h = LoadHypotheses(kPlateHypothesesPath);
  return h;
}

/// The square peg in a square hole: ten formations.
inline const std::vector<ContactFormation>& PegHypotheses() {
  static const std::vector<ContactFormation> h = LoadHypotheses(kPegDir + "/hypotheses.json");
  return h;
}

inline const Library& PlateLibrary() {
  static const Library library = CompileLibrary(PlateHypotheses());
  return library;
}

inline const Library& PegLibrary() {
  static const Library library = CompileLibrary(PegHypotheses());
  return library;
}

}  // namespace cfid::testing
