#pragma once
// The build target's widest vector of doubles (and of floats, twice as many in the same register),
// through GCC's vector extensions (portable C++ with an explicit width: on a narrower target GCC
// splits it), the size of its register file, which bounds how much a kernel can keep in
// registers, and the one way to load lanes from memory.

#include <cstring>

namespace cfid::internal {

#if defined(__AVX512F__)
inline constexpr int kLanes = 8;             // a zmm register
inline constexpr int kVectorRegisters = 32;
#elif defined(__AVX__)
inline constexpr int kLanes = 4;             // a ymm register
inline constexpr int kVectorRegisters = 16;
#else
inline constexpr int kLanes = 2;             // an xmm register
inline constexpr int kVectorRegisters = 16;
#endif

using Lanes = double __attribute__((vector_size(kLanes * sizeof(double))));
inline constexpr int kSingleLanes = 2 * kLanes;
using SingleLanes = float __attribute__((vector_size(kSingleLanes * sizeof(float))));
using SingleLaneMask = int __attribute__((vector_size(kSingleLanes * sizeof(int))));

// Lanes from memory of any alignment (a vector type's own loads assume its alignment). By
// reference: returning a vector type by value changes the ABI on targets without AVX-512.
template <typename V, typename Scalar>
void Load(const Scalar* p, V& v) {
  static_assert(sizeof(V) % sizeof(Scalar) == 0);
  std::memcpy(&v, p, sizeof v);
}

}  // namespace cfid::internal
