#pragma once
// The machine's double-precision FMA throughput on one core, measured (not looked up), as the
// limit the face-form kernel is compared with.

namespace cfid::bench {

/// GFLOP/s (an FMA counts two flops) of independent multiply-adds on the target's widest double
/// vectors (8 with AVX-512, 4 with AVX, 2 otherwise), enough chains to cover the latency, for
/// about `seconds` of wall time; the best of five tries. Fused when HasFusedMultiplyAdd, else a
/// multiply and an add.
[[nodiscard]] double MeasureFmaGflops(double seconds);

/// Whether the build targets fused multiply-add instructions (else the kernel, too, multiplies
/// and adds separately).
[[nodiscard]] bool HasFusedMultiplyAdd();

}  // namespace cfid::bench
