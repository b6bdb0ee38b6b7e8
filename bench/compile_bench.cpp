/// @file
/// Offline-compile benchmark (SPEC §5): the cost of one hypothesis's span-to-face conversion,
/// cfid::ComputeFaceForm, in exact (GMP) and floating (double) arithmetic, side by side.
///
/// Formations: 1, 2, 4 and 8 random contacts (m = 8, mu = 0.3) and the paper's face-face cone.
/// Speed is reported here and never asserted in a unit test.

#include <exception>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_cones.hpp"
#include "cfid/cone.hpp"
#include "cfid/contact.hpp"
#include "cfid/double_description.hpp"
#include "exact_face_form.hpp"  // lib/: the two exact methods, timed apart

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

void RegisterAll() {
  // Every method of the same formation is registered next to the others, so the console table
  // shows them on adjacent lines.
  for (int n = 1; n <= kMaxRandomContacts; n *= 2) {
    const cfid::ContactFormation formation = cfid::bench::RandomFormation(n, kPyramidSides);
    for (const Method& m : Methods()) Register("", formation, m, n);
  }
  const cfid::ContactFormation face_face = cfid::bench::PaperFaceFace();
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
