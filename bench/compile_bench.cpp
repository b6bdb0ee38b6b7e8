/// @file
/// Offline-compile benchmark (SPEC §5): the cost of one hypothesis's span-to-face conversion,
/// cfid::ComputeFaceForm, in exact (GMP) and floating (double) arithmetic, side by side.
///
/// Formations: 1 to 8 random contacts (m = 8, mu = 0.3), the paper's face-face cone, and
/// degenerate cones as generated scenes produce them: the peg on the floor against a wall (eight
/// contacts, four coplanar per face, two points shared), the same turned in double precision as
/// hypothesize turns a part to each orientation (coplanar only to rounding: sliver facets that
/// the floating conversion merges, which the certificate finds by gift wrapping), and four
/// symmetric four-sided pyramids, whose facets are mostly not direct sums of pyramid faces (the
/// certificate then lists their ridges by small exact conversions). Speed is reported here and never asserted in a unit test.

#include <exception>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include "bench_cones.hpp"
#include "cfid/model/cone.hpp"
#include "cfid/model/contact.hpp"
#include "cfid/offline/double_description.hpp"
#include "offline/exact_face_form.hpp"  // lib/: the two exact methods, timed apart

namespace {

constexpr int kPyramidSides = 8;
constexpr int kMaxRandomContacts = 8;

/// One way to compute a face form, by name.
struct Method {
  const char* name;
  std::function<std::optional<cfid::FaceForm>(const cfid::ContactFormation&)> run;
};

/// The public paths (`exact`, which picks one of the two exact methods, and `floating`) and the
/// two exact methods on their own, so that the certificate's gain is measured in the same run.
const std::vector<Method>& Methods() {
  using cfid::internal::ExactFaceForm;
  using cfid::internal::ExactMethod;
  static const std::vector<Method> methods = {
      {"exact", [](const cfid::ContactFormation& f) {
         return std::optional<cfid::FaceForm>(cfid::ComputeFaceForm(f, cfid::Arithmetic::kExact));
       }},
      {"exact_double_description",
       [](const cfid::ContactFormation& f) { return ExactFaceForm(f, ExactMethod::kDoubleDescription); }},
      {"exact_certified_floating",
       [](const cfid::ContactFormation& f) { return ExactFaceForm(f, ExactMethod::kCertifiedFloating); }},
      {"floating", [](const cfid::ContactFormation& f) {
         return std::optional<cfid::FaceForm>(cfid::ComputeFaceForm(f, cfid::Arithmetic::kFloating));
       }},
  };
  return methods;
}

/// Times one method on one formation; counters: facets (rows of A), equalities (rows of E),
/// generators (columns of H) and dimension.
void BM_ComputeFaceForm(benchmark::State& state, const cfid::ContactFormation& formation,
                        const Method& method) {
  std::optional<cfid::FaceForm> face;
  try {
    for (auto _ : state) {
      face = method.run(formation);
      benchmark::DoNotOptimize(face);
      benchmark::ClobberMemory();
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  if (!face.has_value()) {
    state.SkipWithError("the certificate declined this cone (the exact path falls back)");
    return;
  }
  state.counters["facets"] = static_cast<double>(face->inequalities().rows());
  state.counters["equalities"] = static_cast<double>(face->equalities().rows());
  state.counters["generators"] = static_cast<double>(formation.generator_count());
  state.counters["dimension"] = static_cast<double>(face->dimension());
}

void Register(const std::string& suffix, const cfid::ContactFormation& formation,
              const Method& method, int contacts_arg) {
  auto* b = benchmark::RegisterBenchmark(
      (std::string("BM_ComputeFaceForm/") + method.name + suffix).c_str(),
      [formation, &method](benchmark::State& state) { BM_ComputeFaceForm(state, formation, method); });
  if (contacts_arg > 0) b->ArgName("contacts")->Arg(contacts_arg);
  b->Unit(benchmark::kMillisecond);
  // No MinTime or Iterations here (either would add "/min_time:..." to the name): the library's
  // default minimum of 0.5 s per repetition gives the slowest exact conversion (1-2 s) one
  // iteration and the fast cases hundreds or thousands. Pass --benchmark_min_time=<s> to change.
}

cfid::Contact PointContact(const cfid::Vector3& point, const cfid::Vector3& normal, int sides) {
  cfid::Contact c;
  c.type = cfid::ContactType::kB;
  c.point = point;
  c.normal = normal;
  c.mu = 0.3;
  c.pyramid_sides = sides;
  return c;
}

/// The paper's peg (2.5 x 8.24 x 10 cm) on the floor at its bottom corners and against the wall
/// x = 1.25 at that face's corners, all turned by `turn` (in double precision).
cfid::ContactFormation FloorAndWall(const Eigen::Matrix3d& turn) {
  std::vector<cfid::Contact> contacts;
  for (const auto& [x, y] : {std::pair{1.25, 4.12}, {1.25, -4.12}, {-1.25, -4.12}, {-1.25, 4.12}}) {
    contacts.push_back(PointContact(turn * cfid::Vector3(x, y, -5),
                                    (turn * cfid::Vector3::UnitZ()).normalized(), kPyramidSides));
  }
  for (const auto& [y, z] : {std::pair{4.12, -5.0}, {-4.12, -5.0}, {-4.12, 5.0}, {4.12, 5.0}}) {
    contacts.push_back(PointContact(turn * cfid::Vector3(1.25, y, z),
                                    (turn * -cfid::Vector3::UnitX()).normalized(), kPyramidSides));
  }
  return cfid::ContactFormation("floor-and-wall", std::move(contacts));
}

/// Four-sided pyramids at the corners of a square, mirror-symmetric in both axes.
cfid::ContactFormation SymmetricPyramids() {
  std::vector<cfid::Contact> contacts;
  for (const auto& [x, y] : {std::pair{1.0, 1.0}, {1.0, -1.0}, {-1.0, -1.0}, {-1.0, 1.0}}) {
    contacts.push_back(PointContact(cfid::Vector3(x, y, -2), cfid::Vector3::UnitZ(), 4));
  }
  return cfid::ContactFormation("symmetric-pyramids", std::move(contacts));
}

void RegisterAll() {
  // Every method of the same formation is registered next to the others, so the console table
  // shows them on adjacent lines.
  for (int n = 1; n <= kMaxRandomContacts; ++n) {
    const cfid::ContactFormation formation = cfid::bench::RandomFormation(n, kPyramidSides);
    for (const Method& m : Methods()) Register("", formation, m, n);
  }
  const cfid::ContactFormation face_face = cfid::bench::PaperFaceFace();
  for (const Method& m : Methods()) Register("/paper_face_face", face_face, m, 0);
  const cfid::ContactFormation floor_and_wall = FloorAndWall(Eigen::Matrix3d::Identity());
  for (const Method& m : Methods()) Register("/floor_and_wall", floor_and_wall, m, 0);
  const cfid::ContactFormation turned = FloorAndWall(
      Eigen::AngleAxisd(0.1, cfid::Vector3(1, 2, 3).normalized()).toRotationMatrix());
  for (const Method& m : Methods()) Register("/floor_and_wall_turned", turned, m, 0);
  const cfid::ContactFormation pyramids = SymmetricPyramids();
  for (const Method& m : Methods()) Register("/symmetric_pyramids", pyramids, m, 0);
}

}  // namespace

int main(int argc, char** argv) {
  RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
