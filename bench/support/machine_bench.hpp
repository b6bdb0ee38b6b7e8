#pragma once
// `cfid bench`: the face-form kernel against one LP per sample (cddlib's and GLPK's) on the
// user's machine, side by side in one run, beside the machine's measured FMA throughput.
// Fields of the JSON form are documented in docs/benchmarks.md.

#include <functional>
#include <string>
#include <vector>

namespace cfid::bench {

/// One cone's measurements. Times are medians over repetitions.
struct ConeBench {
  std::string name;
  int contacts = 0;
  int pyramid_sides = 0;
  int generators = 0;
  int dimension = 0;
  int rows = 0;                 ///< rows the kernel applies per sample: complement + inequalities
  double kernel_ns = 0;         ///< BatchedFaceForm::CountContainedEveryRow (every row on every sample), per sample
  double plain_ns = 0;          ///< BatchedFaceForm::Contains sample by sample, per sample
  double cddlib_lp_us = 0;      ///< cddlib's LP (cfid::LpContains), per sample
  double glpk_lp_us = 0;        ///< GLPK's dual simplex on a reused problem, per sample
  double kernel_gflops = 0;     ///< 12 flops per row per sample over kernel_ns
  /// The timed readings (all inside) were found inside by all four, and reading by reading the
  /// four agree on 50 readings inside and 50 outside the cone.
  bool answers_agree = false;
};

/// The whole comparison.
struct MachineBench {
  bool quick = false;
  int repetitions = 0;          ///< timing repetitions per measurement (the median is kept)
  double fma_gflops = 0;        ///< measured double-precision FMA throughput, one core
  bool fused = true;            ///< whether the build has FMA instructions (else multiply + add)
  std::vector<ConeBench> cones;
  double seconds = 0;           ///< wall time of the run
};

/// Runs the comparison: the paper's face-face cone and random cones of 1, 2, 4 and 8 contacts
/// with m = 4, 8 and 16 (`quick`: face-face and 2, 4, 8 contacts with m = 8, shorter timings).
/// `progress` (may be empty) is called with each cone's name before it is measured.
[[nodiscard]] MachineBench RunMachineBench(bool quick,
                                           const std::function<void(const std::string&)>& progress);

}  // namespace cfid::bench
