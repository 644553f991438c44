#include "geometry/fast_sincos.hpp"

#include "geometry/cpu_features.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define POLYDEM_SINCOS_AVX2 1
#endif

namespace polydem {
namespace {

#ifdef POLYDEM_SINCOS_AVX2
__attribute__((target("avx2"))) bool sinCosFourAvx2(const double* angle, double* sine, double* cosine) {
  const __m256d a = _mm256_loadu_pd(angle);
  const __m256d signBit = _mm256_set1_pd(-0.0);
  // !(|a| <= range) in any lane (NaN too): the scalar fallback decides.
  const __m256d inRange =
      _mm256_cmp_pd(_mm256_andnot_pd(signBit, a), _mm256_set1_pd(kFastSinCosRange), _CMP_LE_OQ);
  if (_mm256_movemask_pd(inRange) != 0xF) return false;
  // std::nearbyint: the current rounding mode, as the scalar call.
  const __m256d quadrant =
      _mm256_round_pd(_mm256_mul_pd(a, _mm256_set1_pd(detail::kTwoOverPi)), _MM_FROUND_CUR_DIRECTION);
  __m256d s, c;
  detail::sinCosOfReduced(a, quadrant, s, c);
  // The scalar switch on quadrant & 3: odd quadrants swap sine and cosine; the sine is
  // negated in quadrants 2 and 3, the cosine in 1 and 2. Negation flips the sign bit.
  const __m256i q = _mm256_cvtepi32_epi64(_mm256_cvtpd_epi32(quadrant));
  const __m256i oneBit = _mm256_set1_epi64x(1);
  const __m256i twoBit = _mm256_set1_epi64x(2);
  const __m256d odd = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(q, oneBit), oneBit));
  const __m256d high = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(q, twoBit), twoBit));
  const __m256d sineMagnitude = _mm256_blendv_pd(s, c, odd);
  const __m256d cosineMagnitude = _mm256_blendv_pd(c, s, odd);
  _mm256_storeu_pd(sine, _mm256_xor_pd(sineMagnitude, _mm256_and_pd(high, signBit)));
  _mm256_storeu_pd(cosine, _mm256_xor_pd(cosineMagnitude, _mm256_and_pd(_mm256_xor_pd(odd, high), signBit)));
  return true;
}
#endif

}  // namespace

bool sinCosFourVector(const double* angle, double* sine, double* cosine) {
#ifdef POLYDEM_SINCOS_AVX2
  return cpuHasAvx2() && sinCosFourAvx2(angle, sine, cosine);
#else
  (void)angle, (void)sine, (void)cosine;
  return false;
#endif
}

void sinCosFour(const double* angle, double* sine, double* cosine) {
  if (sinCosFourVector(angle, sine, cosine)) return;
  for (int k = 0; k < 4; ++k) sinCos(angle[k], sine[k], cosine[k]);
}

}  // namespace polydem
