/// @file
/// Online benchmark (SPEC §5): the face-form membership kernel against one LP per sample
/// (cddlib's and GLPK's) on the paper's face-face cone and random cones of 1, 2, 4 and 8
/// contacts with m = 4, 8 and 16; the pieces of case none; and the latency of one reading against
/// the nine hypotheses of examples/paper/ for each method and N. Never asserted in a unit test.

#include <chrono>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_cones.hpp"
#include "cfid/evaluation/simulate.hpp"
#include "cfid/io/hypotheses.hpp"
#include "cfid/io/sensor.hpp"
#include "cfid/offline/double_description.hpp"
#include "cfid/online/identify.hpp"
#include "cfid/online/lp.hpp"
#include "cfid/online/tracker.hpp"
#include "glpk_membership.hpp"

namespace {

const cfid::Wrench kHalfWidths =
    (cfid::Wrench() << 0.0445, 0.0445, 0.0445, 1.356, 1.356, 1.356).finished();

cfid::SensorModel PaperSensor() {
  return cfid::SensorModel{cfid::SensorFrame(), cfid::ErrorBox::FromCBounds(kHalfWidths),
                           std::nullopt, std::nullopt,
                           kHalfWidths.cwiseAbs2().cwiseInverse().asDiagonal()};
}

// The paper's vertex-face reading (Table 1).
const cfid::Wrench kVertexFaceReading =
    (cfid::Wrench() << 0.2225, 0.5607, -17.1993, 73.5517, 20.3376, 3.1301).finished();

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

// Per-sample cost on one cone of the grid, for each test: readings inside the cone (every row
// is applied, every LP feasible), the same ones `cfid bench` uses.
struct GridCone {
  cfid::SpanForm span;
  cfid::FaceForm face;
  cfid::MonteCarloSet readings;
};

const GridCone& Cone(int contacts, int sides) {
  static std::map<std::pair<int, int>, GridCone> cones;
  const auto key = std::make_pair(contacts, sides);
  auto found = cones.find(key);
  if (found == cones.end()) {
    const cfid::ContactFormation formation = contacts == 0 ? cfid::bench::PaperFaceFace()
                                                           : cfid::bench::RandomFormation(contacts, sides);
    cfid::SpanForm span = cfid::MakeSpanForm(formation);
    cfid::FaceForm face = cfid::ComputeFaceForm(formation, cfid::Arithmetic::kFloating);
    cfid::MonteCarloSet readings = cfid::bench::InteriorReadings(span, 4096, 7);
    found = cones.emplace(key, GridCone{std::move(span), std::move(face), std::move(readings)}).first;
  }
  return found->second;
}

void PerSampleCounters(benchmark::State& state, const GridCone& cone, double samples) {
  state.counters["rows"] = static_cast<double>(cone.face.inequalities().rows() + cone.face.equalities().rows());
  state.counters["ns_per_sample"] =
      benchmark::Counter(samples, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// args: contacts (0: the paper's face-face cone), pyramid sides
void BM_KernelPerSample(benchmark::State& state) {
  const GridCone& cone = Cone(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const cfid::WeightedHull hull(cone.span.generators, cfid::Weight::Identity(), cone.face.dimension());
  const cfid::BatchedFaceForm kernel(cone.face, hull, cfid::Wrench::Constant(1e-9), 1e-6);
  cfid::KernelScratch scratch;
  for (auto _ : state) {
    benchmark::DoNotOptimize(kernel.CountContainedEveryRow(cone.readings, cfid::Wrench::Zero(), scratch));
  }
  PerSampleCounters(state, cone, static_cast<double>(state.iterations() * cone.readings.size()));
}

void BM_CddlibLpPerSample(benchmark::State& state) {
  const GridCone& cone = Cone(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  Eigen::Index k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cfid::LpSeparation(cone.span, -cone.readings.sample(k)));
    k = (k + 1) % cone.readings.size();
  }
  PerSampleCounters(state, cone, static_cast<double>(state.iterations()));
}

void BM_GlpkLpPerSample(benchmark::State& state) {
  const GridCone& cone = Cone(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cfid::bench::GlpkMembership glpk(cone.span);
  Eigen::Index k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(glpk.Contains(-cone.readings.sample(k)));
    k = (k + 1) % cone.readings.size();
  }
  PerSampleCounters(state, cone, static_cast<double>(state.iterations()));
}

// The kernel where it can stop early: the face-face cone against the Monte Carlo set of the
// paper's vertex-face reading (Table 2 bounds), which lies outside it by 0.79 error boxes, so
// most samples fail some row. Counter `inside`: the share that passes every row. Arg 0 applies
// every row to every sample (CountContainedEveryRow), arg 1 first decides the rows the set's
// bounding box settles (CountContained): the same count, side by side.
void BM_KernelOutsidePerSample(benchmark::State& state) {
  cfid::MonteCarloSet F(4096);
  F.Draw(PaperSensor(), kVertexFaceReading, 4096, 1);
  const cfid::WeightedHull hull(FaceFace().span.generators, PaperSensor().Q, 6);
  const cfid::BatchedFaceForm kernel(FaceFace().face, hull, kHalfWidths, 0.0);
  const bool prune = state.range(0) != 0;
  cfid::KernelScratch scratch;
  Eigen::Index inside = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(inside = prune ? kernel.CountContained(F, cfid::Wrench::Zero(), scratch)
                                            : kernel.CountContainedEveryRow(F, cfid::Wrench::Zero(), scratch));
  }
  state.counters["inside"] = static_cast<double>(inside) / static_cast<double>(F.size());
  state.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(state.iterations() * F.size()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_KernelOutsidePerSample)->Name("BM_PerSample/face_form_kernel_outside/paper_face_face")->Arg(0)->Arg(1);

// The paper's face-face cone, then 1, 2, 4 and 8 random contacts with m = 4, 8 and 16; the three
// tests of each cone on adjacent lines.
void RegisterPerSample() {
  std::vector<std::pair<int, int>> grid = {{0, 8}};
  for (int m : {4, 8, 16}) {
    for (int c : {1, 2, 4, 8}) grid.emplace_back(c, m);
  }
  for (const auto& [c, m] : grid) {
    benchmark::RegisterBenchmark("BM_PerSample/face_form_kernel", BM_KernelPerSample)
        ->ArgNames({"contacts", "m"})->Args({c, m});
    benchmark::RegisterBenchmark("BM_PerSample/lp_cddlib", BM_CddlibLpPerSample)
        ->ArgNames({"contacts", "m"})->Args({c, m})->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("BM_PerSample/lp_glpk", BM_GlpkLpPerSample)
        ->ArgNames({"contacts", "m"})->Args({c, m})->Unit(benchmark::kMicrosecond);
  }
}

// The pieces of case none on the face-face cone, for the paper's vertex-face reading.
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

// One reading through Identify against the nine hypotheses, for N = 256, 1024, 4096 and 16384
// Monte Carlo samples: each case of the paper method, and the specific method on the same
// readings (which draws no samples, so N changes nothing there).
void BM_Identify(benchmark::State& state, const cfid::Wrench& g, cfid::IdentifyMethod method,
                 double tolerance, cfid::IdentifyCase expected) {
  cfid::IdentifyOptions options;
  options.method = method;
  options.samples = static_cast<int>(state.range(0));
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
constexpr auto kPaper = cfid::IdentifyMethod::kPaper;
constexpr auto kSpecific = cfid::IdentifyMethod::kSpecific;

BENCHMARK_CAPTURE(BM_Identify, paper_unique, kCentreLoad, kPaper, 1e-6, cfid::IdentifyCase::kUnique)
    ->ArgName("N")->RangeMultiplier(4)->Range(256, 16384)->Arg(2048)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Identify, paper_several_tolerance_1, kCornerLoad, kPaper, 1.0,
                  cfid::IdentifyCase::kSeveral)
    ->ArgName("N")->RangeMultiplier(4)->Range(256, 16384)->Arg(2048)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Identify, paper_none_vertex_face, kVertexFaceReading, kPaper, 1e-6,
                  cfid::IdentifyCase::kNone)
    ->ArgName("N")->RangeMultiplier(4)->Range(256, 16384)->Arg(2048)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Identify, specific_centre_load, kCentreLoad, kSpecific,
                  cfid::kDefaultTolerance, cfid::IdentifyCase::kUnique)
    ->ArgName("N")->RangeMultiplier(4)->Range(256, 16384)->Arg(2048)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Identify, specific_corner_load, kCornerLoad, kSpecific,
                  cfid::kDefaultTolerance, cfid::IdentifyCase::kSeveral)
    ->ArgName("N")->RangeMultiplier(4)->Range(256, 16384)->Arg(2048)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Identify, specific_vertex_face, kVertexFaceReading, kSpecific,
                  cfid::kDefaultTolerance, cfid::IdentifyCase::kSeveral)
    ->ArgName("N")->RangeMultiplier(4)->Range(256, 16384)->Arg(2048)->Unit(benchmark::kMicrosecond);

// `trials` sensor-frame readings of `formations` (seed 1, the default loads).
std::vector<cfid::Wrench> SimulatedReadings(const std::vector<cfid::ContactFormation>& formations,
                                            const cfid::SensorModel& sensor, int trials) {
  cfid::SimulationOptions simulation;
  simulation.trials = trials;
  simulation.seed = 1;
  std::vector<cfid::Wrench> readings;
  for (const cfid::SimulatedReading& r : cfid::Simulate(formations, sensor, simulation)) readings.push_back(r.reading_S);
  return readings;
}

// The benchmark's iterations identify `readings` one after the other, cycling; counter
// `readings_per_second`.
void IdentifyInTurn(benchmark::State& state, const cfid::Identifier& identifier,
                    const std::vector<cfid::Wrench>& readings) {
  cfid::Workspace workspace(identifier);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cfid::Identify(identifier, workspace, readings[k % readings.size()], k));
    ++k;
  }
  state.counters["readings_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// A stream: 2,000 simulated readings of the nine formations (examples/evaluation/plate, uniform
// noise, seed 1), identified one after the other with the default N; the time is per reading.
void BM_IdentifyStream(benchmark::State& state, cfid::IdentifyMethod method) {
  const std::string dir = std::string(CFID_SOURCE_DIR) + "/examples/";
  const std::vector<cfid::ContactFormation> formations = cfid::LoadHypotheses(dir + "paper/hypotheses.json");
  const cfid::SensorModel sensor = cfid::LoadSensorModel(dir + "evaluation/plate/sensor-uniform.json");
  cfid::IdentifyOptions options;
  options.method = method;
  const cfid::Identifier identifier(PaperLibrary(), {}, sensor, options);
  IdentifyInTurn(state, identifier, SimulatedReadings(formations, sensor, 2000));
}
BENCHMARK_CAPTURE(BM_IdentifyStream, specific, kSpecific)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IdentifyStream, paper, kPaper)->Unit(benchmark::kMicrosecond);

// Cost per reading against the number of formations: for each library of CFID_BENCH_SCALE
// (`LIBRARY=SENSOR` entries separated by `;`, as scripts/bench-scale.sh sets it), 500 simulated
// readings of its formations (seed 1) identified in turn by each method, with and without
// pruning (IdentifyOptions::prune); counters `formations` and `readings_per_second`.
// A scale benchmark's library, its sensor and 500 simulated readings of its formations.
struct ScaleSet {
  ScaleSet(const std::string& library_path, const std::string& sensor_path)
      : library(cfid::Library::Load(library_path)), sensor(cfid::LoadSensorModel(sensor_path)) {
    std::vector<cfid::ContactFormation> formations;
    for (const cfid::CompiledFormation& f : library.formations()) formations.push_back(f.formation);
    readings = SimulatedReadings(formations, sensor, 500);
  }
  cfid::Library library;
  cfid::SensorModel sensor;
  std::vector<cfid::Wrench> readings;
};

void BM_IdentifyScale(benchmark::State& state, const std::string& library_path, const std::string& sensor_path,
                      cfid::IdentifyMethod method, bool prune) {
  const ScaleSet set(library_path, sensor_path);
  cfid::IdentifyOptions options;
  options.method = method;
  options.prune = prune;
  const cfid::Identifier identifier(set.library, {}, set.sensor, options);
  IdentifyInTurn(state, identifier, set.readings);
  state.counters["formations"] = static_cast<double>(set.library.size());
}

// The tracker's cost beyond the identification it filters: the same 500 readings of the
// library's formations, one after the other, each identified into the benchmark's Workspace
// (timed apart: counter `identify_us`) and then given to a Tracker with the default options
// (Tracker::Update(Workspace&)), the specific method with N samples. The time is that of the
// Update alone: the filter and its answer, in the cache state that the identification leaves;
// `unranked` is the answer without its rankings (TrackOptions::rank = false), `window5` the
// ranked one with a window of 5 readings (TrackOptions::window), whose Update counts the
// likelihoods of the window's mean too.
void BM_TrackScale(benchmark::State& state, const std::string& library_path, const std::string& sensor_path,
                   int samples, bool rank, int window) {
  const ScaleSet set(library_path, sensor_path);
  const std::vector<cfid::Wrench>& readings = set.readings;
  cfid::IdentifyOptions options;
  options.samples = samples;
  const cfid::Identifier identifier(set.library, {}, set.sensor, options);
  cfid::Workspace workspace(identifier);
  cfid::TrackOptions track_options;
  track_options.rank = rank;
  track_options.window = window;
  cfid::Tracker tracker(identifier, track_options);
  using Clock = std::chrono::steady_clock;
  Clock::duration identify{};
  std::size_t k = 0;
  for (auto _ : state) {
    const Clock::time_point start = Clock::now();
    cfid::Identify(identifier, workspace, readings[k % readings.size()], k);
    const Clock::time_point identified = Clock::now();
    benchmark::DoNotOptimize(tracker.Update(workspace));
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - identified).count());
    identify += identified - start;
    ++k;
  }
  state.counters["identify_us"] =
      std::chrono::duration<double, std::micro>(identify).count() / static_cast<double>(state.iterations());
  state.counters["formations"] = static_cast<double>(set.library.size());
  state.counters["edges"] = static_cast<double>(identifier.neighbours().edge_count());
}

void RegisterScale() {
  const char* scale = std::getenv("CFID_BENCH_SCALE");
  if (scale == nullptr) return;
  std::stringstream entries(scale);
  std::string entry;
  while (std::getline(entries, entry, ';')) {
    const std::size_t equals = entry.find('=');
    if (equals == std::string::npos) continue;
    const std::string library = entry.substr(0, equals), sensor = entry.substr(equals + 1);
    const std::string stem = library.substr(library.find_last_of('/') + 1);
    for (cfid::IdentifyMethod method : {kSpecific, kPaper}) {
      for (bool prune : {false, true}) {
        benchmark::RegisterBenchmark(("BM_IdentifyScale/" + stem + "/" + cfid::to_string(method) +
                                      (prune ? "/pruned" : "/every_field")).c_str(),
                                     BM_IdentifyScale, library, sensor, method, prune)
            ->Unit(benchmark::kMicrosecond)
            ->MinTime(2.0);
      }
    }
    for (int samples : {16, cfid::kDefaultSpecificSamples}) {
      for (bool rank : {true, false}) {
        benchmark::RegisterBenchmark(
            ("BM_TrackScale/" + stem + "/N" + std::to_string(samples) + (rank ? "" : "/unranked")).c_str(),
            BM_TrackScale, library, sensor, samples, rank, 1)
            ->Unit(benchmark::kMicrosecond)
            ->UseManualTime()
            ->MinTime(0.02);
      }
    }
    benchmark::RegisterBenchmark(
        ("BM_TrackScale/" + stem + "/N" + std::to_string(cfid::kDefaultSpecificSamples) + "/window5").c_str(),
        BM_TrackScale, library, sensor, cfid::kDefaultSpecificSamples, true, 5)
        ->Unit(benchmark::kMicrosecond)
        ->UseManualTime()
        ->MinTime(0.02);
  }
}

}  // namespace

int main(int argc, char** argv) {
  RegisterPerSample();
  RegisterScale();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
