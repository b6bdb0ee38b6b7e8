#include "fma_peak.hpp"

#include <algorithm>
#include <chrono>

#include "online/vector_lanes.hpp"

namespace cfid::bench {
namespace {

using internal::kLanes;
using internal::Lanes;
// Independent accumulators: enough to cover FMA latency x units, few enough to stay in registers.
constexpr int kChains = internal::kVectorRegisters >= 32 ? 16 : 10;
constexpr long kInner = 1000;

// Runs `rounds` x kInner x kChains vector FMAs; returns a value that depends on all of them.
__attribute__((noinline)) double FmaRounds(long rounds, double seed) {
  Lanes acc[kChains];
  for (int c = 0; c < kChains; ++c) acc[c] = (seed + c) - Lanes{};
  const Lanes a = 0.999999 - Lanes{};
  const Lanes b = 1e-7 - Lanes{};
  for (long r = 0; r < rounds; ++r) {
    for (long i = 0; i < kInner; ++i) {
      for (int c = 0; c < kChains; ++c) acc[c] = acc[c] * a + b;
    }
  }
  Lanes sum = acc[0];
  for (int c = 1; c < kChains; ++c) sum += acc[c];
  double total = 0;
  for (int l = 0; l < kLanes; ++l) total += sum[l];
  return total;
}

}  // namespace

bool HasFusedMultiplyAdd() {
#if defined(__FMA__) || defined(__AVX512F__)
  return true;
#else
  return false;
#endif
}

double MeasureFmaGflops(double seconds) {
  using Clock = std::chrono::steady_clock;
  long rounds = 1;
  double best = 0;
  volatile double sink = 0;
  for (int attempt = 0; attempt < 5; ++attempt) {
    while (true) {
      const auto start = Clock::now();
      sink = sink + FmaRounds(rounds, 1.0 + attempt);
      const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      if (elapsed >= seconds / 5 || rounds > (1L << 40)) {
        const double flops = 2.0 * kLanes * kChains * kInner * static_cast<double>(rounds);
        best = std::max(best, flops / elapsed / 1e9);
        break;
      }
      rounds *= 2;
    }
  }
  return best;
}

}  // namespace cfid::bench
