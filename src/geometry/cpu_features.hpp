// What the CPU running this process offers to the step's vector paths (contact/
// contact_batch, geometry/fast_sincos): asked once, since a process never changes CPU.
// The vector paths give the scalar bits, so the answer changes speed only.
#pragma once

namespace polydem {

/// Whether the CPU runs AVX2 (false where the build is not for x86).
inline bool cpuHasAvx2() {
#if defined(__x86_64__) || defined(__i386__)
  static const bool available = __builtin_cpu_supports("avx2");
  return available;
#else
  return false;
#endif
}

}  // namespace polydem
