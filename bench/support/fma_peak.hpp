#pragma once
// The machine's double-precision FMA throughput on one core, measured (not looked up), as the
// limit the face-form kernel is compared with.

namespace cfid::bench {

/// GFLOP/s (an FMA counts two flops) of independent fused multiply-adds on 8-double vectors,
/// enough chains to cover the FMA latency, for about `seconds` of wall time; the best of five
/// tries.
[[nodiscard]] double MeasureFmaGflops(double seconds);

}  // namespace cfid::bench
