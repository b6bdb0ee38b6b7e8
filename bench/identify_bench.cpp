/// @file
/// Online benchmark (SPEC §5, issue 3): one face-form membership test per sample against one LP
/// per sample on the paper's face-face cone, and the latency of one reading against the nine
/// hypotheses of examples/paper/ for each case of section 5.3. Never asserted in a unit test.

#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "cfid/hypotheses.hpp"
#include "cfid/identify.hpp"
#include "cfid/lp.hpp"

namespace {

const cfid::Wrench kHalfWidths =
    (cfid::Wrench() << 0.0445, 0.0445, 0.0445, 1.356, 1.356, 1.356).finished();

cfid::SensorModel PaperSensor() {
  return cfid::SensorModel{cfid::SensorFrame(), cfid::ErrorBox::FromCBounds(kHalfWidths),
                           std::nullopt, std::nullopt,
                           kHalfWidths.cwiseAbs2().cwiseInverse().asDiagonal()};
}

const cfid::Library& PaperLibrary() {
  static const cfid::Library library = cfid::CompileLibrary(
      cfid::LoadHypotheses(std::string(CFID_SOURCE_DIR) + "/examples/paper/hypotheses.json"));
  return library;
}

const cfid::CompiledFormation& FaceFace() { return PaperLibrary().formations().front(); }

// The reading of a contact force f at r: g = -[f ; r x f].
cfid::Wrench ReadingOfForce(const cfid::Vector3& r, const cfid::Vector3& f) {
  cfid::Wrench g;
  g << -f, -r.cross(f);
  return g;
}

// Readings of the paper's face-face experiment (Table 1) for the per-sample tests.
cfid::MonteCarloSet FaceFaceSamples(Eigen::Index n) {
  cfid::MonteCarloSet F(n);
  const cfid::Wrench g = (cfid::Wrench() << -2.3763, -0.9345, -38.9998, 2.3798, 11.4358, 8.1665).finished();
  F.Draw(PaperSensor(), g, n, 1);
  return F;
}

void BM_FaceFormPerSample(benchmark::State& state) {
  const cfid::MonteCarloSet F = FaceFaceSamples(4096);
  const cfid::WeightedHull hull(FaceFace().span.generators, PaperSensor().Q, 6);
  const cfid::BatchedFaceForm face(FaceFace().face, hull, kHalfWidths, 0.0);
  for (auto _ : state) benchmark::DoNotOptimize(face.CountContained(F));
  state.SetItemsProcessed(state.iterations() * F.size());
  state.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(state.iterations() * F.size()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FaceFormPerSample)->Name("BM_PerSample/face_form_batched");

void BM_LpPerSample(benchmark::State& state) {
  const cfid::MonteCarloSet F = FaceFaceSamples(256);
  Eigen::Index k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cfid::LpSeparation(FaceFace().span, -F.sample(k)));
    k = (k + 1) % F.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(state.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_LpPerSample)->Name("BM_PerSample/lp_cddlib_farkas")->Unit(benchmark::kMicrosecond);

// The pieces of case none on the face-face cone, for the paper's vertex-face reading.
const cfid::Wrench kVertexFaceReading =
    (cfid::Wrench() << 0.2225, 0.5607, -17.1993, 73.5517, 20.3376, 3.1301).finished();

void BM_LpBoxFeasibility(benchmark::State& state) {
  const cfid::SensorModel sensor = PaperSensor();
  for (auto _ : state) {
    benchmark::DoNotOptimize(cfid::LpBoxSeparation(FaceFace().span, sensor.box, kVertexFaceReading));
  }
}
BENCHMARK(BM_LpBoxFeasibility)->Name("BM_CaseNone/lp_box_feasibility")->Unit(benchmark::kMicrosecond);

void BM_ConeDistance(benchmark::State& state, bool with_box) {
  const cfid::SensorModel sensor = PaperSensor();
  const cfid::WeightedCone cone(FaceFace().span, &FaceFace().face, sensor.Q);
  cfid::DistanceWorkspace workspace(cone.generator_count(), cone.face_row_count());
  for (auto _ : state) {
    if (with_box) {
      benchmark::DoNotOptimize(cone.FaceDistance(kVertexFaceReading, &sensor.box, workspace));
    } else {
      benchmark::DoNotOptimize(cone.Distance(kVertexFaceReading, workspace));
    }
  }
}
BENCHMARK_CAPTURE(BM_ConeDistance, nnls_generator_form, false)
    ->Name("BM_CaseNone/d_min_nnls")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ConeDistance, ldp_face_form_with_box, true)
    ->Name("BM_CaseNone/d_min_box_ldp")->Unit(benchmark::kMicrosecond);

// One reading through Identify, N = 4096, nine hypotheses: each case of the paper method, and
// the specific method on the same readings.
void BM_Identify(benchmark::State& state, const cfid::Wrench& g, cfid::IdentifyMethod method,
                 double tolerance, cfid::IdentifyCase expected) {
  cfid::IdentifyOptions options;
  options.method = method;
  options.samples = 4096;
  options.tolerance = tolerance;
  const cfid::Identifier identifier(PaperLibrary(), {}, PaperSensor(), options);
  cfid::Workspace workspace(identifier);
  if (cfid::Identify(identifier, workspace, g).identify_case != expected) {
    state.SkipWithError("the reading is not of the expected case");
    return;
  }
  std::uint64_t index = 0;
  for (auto _ : state) benchmark::DoNotOptimize(cfid::Identify(identifier, workspace, g, index++));
}

const cfid::Vector3 kNearCorner(1.25 - 0.04, -4.12 + 0.04, -5);
const cfid::Wrench kCentreLoad = ReadingOfForce({0.2, -0.3, -5}, {0.5, 0, 40});
const cfid::Wrench kCornerLoad = ReadingOfForce(kNearCorner, {0.1, 0.2, 17});
const cfid::Wrench kPaperVertexFace =
    (cfid::Wrench() << 0.2225, 0.5607, -17.1993, 73.5517, 20.3376, 3.1301).finished();
constexpr auto kPaper = cfid::IdentifyMethod::kPaper;
constexpr auto kSpecific = cfid::IdentifyMethod::kSpecific;

BENCHMARK_CAPTURE(BM_Identify, paper_unique, kCentreLoad, kPaper, 1e-6, cfid::IdentifyCase::kUnique)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Identify, paper_several_tolerance_1, kCornerLoad, kPaper, 1.0,
                  cfid::IdentifyCase::kSeveral)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Identify, paper_none_vertex_face, kPaperVertexFace, kPaper, 1e-6,
                  cfid::IdentifyCase::kNone)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Identify, specific_centre_load, kCentreLoad, kSpecific,
                  cfid::kDefaultTolerance, cfid::IdentifyCase::kUnique)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Identify, specific_corner_load, kCornerLoad, kSpecific,
                  cfid::kDefaultTolerance, cfid::IdentifyCase::kUnique)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Identify, specific_vertex_face, kPaperVertexFace, kSpecific,
                  cfid::kDefaultTolerance, cfid::IdentifyCase::kUnique)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
