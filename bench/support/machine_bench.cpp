#include "machine_bench.hpp"

#include <algorithm>
#include <chrono>

#include "bench_cones.hpp"
#include "cfid/offline/double_description.hpp"
#include "cfid/online/lp.hpp"
#include "cfid/online/membership.hpp"
#include "fma_peak.hpp"
#include "glpk_membership.hpp"

namespace cfid::bench {
namespace {

using Clock = std::chrono::steady_clock;

constexpr Eigen::Index kKernelSamples = 4096;
constexpr double kFlopsPerRow = 12;  // 6 multiplies and 6 adds (as 6 FMAs)

struct Timing {
  int repetitions;
  double min_seconds;  // per repetition, for the fast tests
  int lp_samples;      // LPs per repetition
};

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Median over repetitions of the seconds per call of `run`, which is called until a repetition
// has lasted `min_seconds`.
template <typename Run>
double PerCall(const Timing& t, Run run) {
  std::vector<double> per_call;
  for (int r = 0; r < t.repetitions; ++r) {
    long calls = 0;
    const auto start = Clock::now();
    do {
      run();
      ++calls;
    } while (Seconds(start) < t.min_seconds);
    per_call.push_back(Seconds(start) / static_cast<double>(calls));
  }
  return Median(per_call);
}

// Reading by reading, the four tests on readings inside the cone (-H c) and outside it (+H c:
// the cones are pointed), away from the boundary so that rounding cannot split them.
bool AnswersAgree(const BatchedFaceForm& kernel, const SpanForm& span, GlpkMembership& glpk,
                  double lp_tolerance) {
  const MonteCarloSet inside = InteriorReadings(span, 50, 11);
  for (const double side : {1.0, -1.0}) {
    Eigen::Matrix<double, 6, Eigen::Dynamic> readings(6, inside.size());
    for (Eigen::Index s = 0; s < inside.size(); ++s) readings.col(s) = side * inside.sample(s);
    const MonteCarloSet F = MonteCarloSet::FromSamples(readings);
    const bool expected = side > 0;
    for (Eigen::Index s = 0; s < F.size(); ++s) {
      const Wrench g = F.sample(s);
      const MonteCarloSet one = MonteCarloSet::FromSamples(readings.col(s));
      KernelScratch scratch;
      if (kernel.Contains(g) != expected ||
          (kernel.CountContained(one, Wrench::Zero(), scratch) == 1) != expected ||
          (kernel.CountContainedEveryRow(one, Wrench::Zero(), scratch) == 1) != expected ||
          LpContains(span, -g, lp_tolerance) != expected || glpk.Contains(-g) != expected) {
        return false;
      }
    }
  }
  return true;
}

ConeBench Measure(const ContactFormation& formation, int contacts, int sides, const Timing& t) {
  const SpanForm span = MakeSpanForm(formation);
  const FaceForm face = ComputeFaceForm(formation, Arithmetic::kFloating);
  const WeightedHull hull(span.generators, Weight::Identity(), face.dimension());
  const BatchedFaceForm kernel(face, hull, Wrench::Constant(1e-9), 1e-6);
  const MonteCarloSet F = InteriorReadings(span, kKernelSamples, 7);

  ConeBench b;
  b.name = formation.name();
  b.contacts = contacts;
  b.pyramid_sides = sides;
  b.generators = static_cast<int>(span.generators.cols());
  b.dimension = face.dimension();
  b.rows = static_cast<int>(face.inequalities().rows() + face.equalities().rows());

  Eigen::Index kernel_count = 0;
  KernelScratch scratch;
  b.kernel_ns = PerCall(t, [&] { kernel_count = kernel.CountContainedEveryRow(F, Wrench::Zero(), scratch); }) /
                F.size() * 1e9;
  Eigen::Index plain_count = 0;
  b.plain_ns = PerCall(t, [&] {
                 plain_count = 0;
                 for (Eigen::Index s = 0; s < F.size(); ++s) plain_count += kernel.Contains(F.sample(s));
               }) / F.size() * 1e9;

  // The LPs on the first lp_samples samples, as contact wrenches w = -g.
  const double lp_tolerance = 1e-9 * (1 + span.generators.cwiseAbs().maxCoeff());
  Eigen::Index cddlib_count = 0;
  b.cddlib_lp_us = PerCall({t.repetitions, 0.0, 0}, [&] {
                     cddlib_count = 0;
                     for (Eigen::Index s = 0; s < t.lp_samples; ++s) {
                       cddlib_count += LpContains(span, -F.sample(s), lp_tolerance);
                     }
                   }) / t.lp_samples * 1e6;
  GlpkMembership glpk(span);
  Eigen::Index glpk_count = 0;
  b.glpk_lp_us = PerCall({t.repetitions, 0.0, 0}, [&] {
                   glpk_count = 0;
                   for (Eigen::Index s = 0; s < t.lp_samples; ++s) glpk_count += glpk.Contains(-F.sample(s));
                 }) / t.lp_samples * 1e6;
  b.kernel_gflops = kFlopsPerRow * b.rows / b.kernel_ns;
  b.answers_agree = kernel_count == plain_count && cddlib_count == t.lp_samples &&
                    glpk_count == t.lp_samples && AnswersAgree(kernel, span, glpk, lp_tolerance);
  return b;
}

}  // namespace

MachineBench RunMachineBench(bool quick, const std::function<void(const std::string&)>& progress) {
  const auto start = Clock::now();
  const Timing t = quick ? Timing{3, 0.01, 40} : Timing{5, 0.05, 200};
  MachineBench result;
  result.quick = quick;
  result.repetitions = t.repetitions;
  if (progress) progress("FMA throughput");
  result.fma_gflops = MeasureFmaGflops(quick ? 0.1 : 0.5);
  result.fused = HasFusedMultiplyAdd();
  std::vector<std::pair<int, int>> grid;  // (contacts, sides)
  if (quick) {
    grid = {{2, 8}, {4, 8}, {8, 8}};
  } else {
    for (int m : {4, 8, 16}) {
      for (int c : {1, 2, 4, 8}) grid.emplace_back(c, m);
    }
  }
  const ContactFormation face_face = PaperFaceFace();
  if (progress) progress(face_face.name());
  result.cones.push_back(Measure(face_face, 4, 8, t));
  for (const auto& [contacts, sides] : grid) {
    const ContactFormation formation = RandomFormation(contacts, sides);
    if (progress) progress(formation.name());
    result.cones.push_back(Measure(formation, contacts, sides, t));
  }
  result.seconds = Seconds(start);
  return result;
}

}  // namespace cfid::bench
