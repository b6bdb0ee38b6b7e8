/// @file
/// Offline-compile benchmark (SPEC §5): the cost of one hypothesis's span-to-face conversion,
/// cfid::ComputeFaceForm, in exact (GMP) and floating (double) arithmetic, side by side.
///
/// Formations: 1, 2, 4 and 8 random contacts (m = 8, mu = 0.3) and the paper's face-face cone.
/// Speed is reported here and never asserted in a unit test.

#include <cmath>
#include <cstdint>
#include <exception>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "cfid/cone.hpp"
#include "cfid/contact.hpp"
#include "cfid/double_description.hpp"
#include "exact_face_form.hpp"  // lib/: the two exact methods, timed apart

namespace {

constexpr int kPyramidSides = 8;
constexpr double kMu = 0.3;
constexpr std::uint64_t kSeed = 20240611;  // fixed: every run compiles the same formations
constexpr int kMaxRandomContacts = 8;
constexpr double kCubeSide = 10.0;         // cm (the paper's length unit): points in [-5, 5]^3
constexpr double kMaxNormalTilt = 60.0;    // degrees from +z, so the cone is pointed
constexpr double kPi = 3.14159265358979323846;

/// Uniform in [0, 1) from the top 53 bits of the engine. Unlike std::uniform_real_distribution
/// (implementation-defined), this gives the same doubles with every standard library.
double Uniform01(std::mt19937_64& engine) {
  return static_cast<double>(engine() >> 11) * 0x1.0p-53;
}

double Uniform(std::mt19937_64& engine, double lo, double hi) {
  return lo + (hi - lo) * Uniform01(engine);
}

/// `count` random type-B contacts: points uniform in a 10 cm cube centred on the origin, normals
/// uniform on the spherical cap within 60 degrees of +z. The contacts of a smaller formation are
/// the first ones of a larger one (one stream, one seed).
std::vector<cfid::Contact> RandomContacts(int count) {
  std::mt19937_64 engine(kSeed);
  const double min_cos = std::cos(kMaxNormalTilt * kPi / 180.0);
  std::vector<cfid::Contact> contacts;
  for (int j = 0; j < count; ++j) {
    cfid::Contact c;
    c.type = cfid::ContactType::kB;
    const double h = kCubeSide / 2.0;
    const double x = Uniform(engine, -h, h);
    const double y = Uniform(engine, -h, h);
    const double z = Uniform(engine, -h, h);
    c.point = cfid::Vector3(x, y, z);
    const double cos_theta = Uniform(engine, min_cos, 1.0);  // uniform area on the cap
    const double phi = Uniform(engine, 0.0, 2.0 * kPi);
    const double sin_theta = std::sqrt(1.0 - cos_theta * cos_theta);
    c.normal = cfid::Vector3(sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta);
    c.normal.normalize();
    c.mu = kMu;
    c.pyramid_sides = kPyramidSides;
    contacts.push_back(c);
  }
  return contacts;
}

cfid::ContactFormation RandomFormation(int count) {
  return cfid::ContactFormation("random-" + std::to_string(count), RandomContacts(count));
}

/// The paper's face-face hypothesis (examples/paper/hypotheses.json): four type-B contacts at the
/// corners (+-1.25, +-4.12, -5) cm, normal +z, mu = 0.3, m = 8.
cfid::ContactFormation PaperFaceFace() {
  const double corners[4][2] = {{1.25, 4.12}, {1.25, -4.12}, {-1.25, -4.12}, {-1.25, 4.12}};
  std::vector<cfid::Contact> contacts;
  for (const auto& xy : corners) {
    cfid::Contact c;
    c.type = cfid::ContactType::kB;
    c.point = cfid::Vector3(xy[0], xy[1], -5.0);
    c.normal = cfid::Vector3::UnitZ();
    c.mu = kMu;
    c.pyramid_sides = kPyramidSides;
    contacts.push_back(c);
  }
  return cfid::ContactFormation("face-face", std::move(contacts));
}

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

void RegisterAll() {
  // Every method of the same formation is registered next to the others, so the console table
  // shows them on adjacent lines.
  for (int n = 1; n <= kMaxRandomContacts; n *= 2) {
    const cfid::ContactFormation formation = RandomFormation(n);
    for (const Method& m : Methods()) Register("", formation, m, n);
  }
  const cfid::ContactFormation face_face = PaperFaceFace();
  for (const Method& m : Methods()) Register("/paper_face_face", face_face, m, 0);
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
