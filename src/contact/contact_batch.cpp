#include "contact/contact_batch.hpp"

#include "geometry/cpu_features.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define POLYDEM_CONTACT_BATCH_AVX2 1
#endif

namespace polydem {
namespace {

/// One contact of the batch with contact_law.hpp's functions, as the pair loop calls them.
void evaluateOne(ContactBatch& b, int k, double dt, TangentialLawKind law) {
  const double lengthA = std::sqrt(b.squaredLengthA[k]);
  const double lengthB = std::sqrt(b.squaredLengthB[k]);
  const double length = characteristicLength(lengthA, lengthB);
  const ContactParams& p = *b.params[k];
  const double normalForce = OverlapAreaNormalLaw::evaluate(p.normal, b.area[k], b.previousArea[k], dt,
                                                            length, 1.0 / b.inverseMass[k]);
  CundallStrackTangentialLaw::Result tangential{};
  if (law == TangentialLawKind::HaffWerner) {
    tangential =
        HaffWernerTangentialLaw::evaluate(p.viscous, p.tangential.friction, b.sliding[k], normalForce);
  } else {
    const double inverseTangentialMass = b.inverseMass[k] + lengthA * lengthA * b.inverseInertiaA[k] +
                                         lengthB * lengthB * b.inverseInertiaB[k];
    tangential =
        CundallStrackTangentialLaw::evaluate(p.tangential, b.spring[k], b.sliding[k], dt, normalForce,
                                             1.0 / inverseTangentialMass, p.normal.youngModulus);
  }
  b.normalForce[k] = normalForce;
  b.tangentialForce[k] = tangential.force;
  b.spring[k] = tangential.spring;
}

#ifdef POLYDEM_CONTACT_BATCH_AVX2

// The scalar functions' comparisons, lane by lane. std::max(a, b) is (a < b) ? b : a and
// maxpd(x, y) is (x > y) ? x : y, else y (also for NaN and two zeros): so std::max(a, b)
// is maxpd(b, a), and likewise std::min(a, b) = (b < a) ? b : a is minpd(b, a).
// std::clamp(v, lo, hi) is std::min(std::max(v, lo), hi) in libstdc++.
__attribute__((target("avx2"))) inline __m256d maxLikeStd(__m256d a, __m256d b) {
  return _mm256_max_pd(b, a);
}
__attribute__((target("avx2"))) inline __m256d minLikeStd(__m256d a, __m256d b) {
  return _mm256_min_pd(b, a);
}
__attribute__((target("avx2"))) inline __m256d clampLikeStd(__m256d v, __m256d lo, __m256d hi) {
  return minLikeStd(maxLikeStd(v, lo), hi);
}

/// One parameter of contacts k..k+3's laws as four lanes: a broadcast where the four
/// share a law (one material pair, the usual case), else gathered.
template <class Field>
__attribute__((target("avx2"))) inline __m256d lanesOf(const ContactBatch& b, int k, Field field) {
  const ContactParams* const* p = b.params + k;
  if (p[0] == p[1] && p[0] == p[2] && p[0] == p[3]) return _mm256_set1_pd(field(*p[0]));
  return _mm256_setr_pd(field(*p[0]), field(*p[1]), field(*p[2]), field(*p[3]));
}

__attribute__((target("avx2"))) void evaluateFour(ContactBatch& b, int k, double dt, TangentialLawKind law) {
  const __m256d zero = _mm256_setzero_pd();
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d two = _mm256_set1_pd(2.0);
  const __m256d four = _mm256_set1_pd(4.0);
  const __m256d signBit = _mm256_set1_pd(-0.0);
  const __m256d step = _mm256_set1_pd(dt);
  const __m256d youngModulus = lanesOf(b, k, [](const ContactParams& p) { return p.normal.youngModulus; });
  const __m256d inverseMass = _mm256_loadu_pd(b.inverseMass + k);
  const __m256d area = _mm256_loadu_pd(b.area + k);
  const __m256d sliding = _mm256_loadu_pd(b.sliding + k);

  // characteristicLength
  const __m256d lengthA = _mm256_sqrt_pd(_mm256_loadu_pd(b.squaredLengthA + k));
  const __m256d lengthB = _mm256_sqrt_pd(_mm256_loadu_pd(b.squaredLengthB + k));
  const __m256d length = maxLikeStd(
      _mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(four, lengthA), lengthB), _mm256_add_pd(lengthA, lengthB)),
      _mm256_set1_pd(1e-12));

  // OverlapAreaNormalLaw::evaluate
  const __m256d reducedMass = _mm256_div_pd(one, inverseMass);
  const __m256d elastic = _mm256_div_pd(_mm256_mul_pd(youngModulus, area), length);
  const __m256d areaRate = _mm256_div_pd(_mm256_sub_pd(area, _mm256_loadu_pd(b.previousArea + k)), step);
  __m256d dissipative = _mm256_div_pd(
      _mm256_mul_pd(_mm256_mul_pd(lanesOf(b, k, [](const ContactParams& p) { return p.normal.damping; }),
                                  _mm256_sqrt_pd(_mm256_mul_pd(reducedMass, youngModulus))),
                    areaRate),
      length);
  const __m256d capped = _mm256_cmp_pd(dissipative, _mm256_mul_pd(two, elastic), _CMP_GT_OQ);
  dissipative = _mm256_blendv_pd(dissipative, elastic, capped);
  const __m256d normalForce = maxLikeStd(zero, _mm256_add_pd(elastic, dissipative));
  _mm256_storeu_pd(b.normalForce + k, normalForce);

  const __m256d limit =
      _mm256_mul_pd(lanesOf(b, k, [](const ContactParams& p) { return p.tangential.friction; }), normalForce);
  if (law == TangentialLawKind::HaffWerner) {
    // HaffWernerTangentialLaw::evaluate: -copysign(min(gamma_t |v_t|, limit), v_t)
    const __m256d speed = _mm256_andnot_pd(signBit, sliding);
    const __m256d magnitude = minLikeStd(
        _mm256_mul_pd(lanesOf(b, k, [](const ContactParams& p) { return p.viscous.viscosity; }), speed),
        limit);
    const __m256d signed_ =
        _mm256_or_pd(_mm256_andnot_pd(signBit, magnitude), _mm256_and_pd(signBit, sliding));
    _mm256_storeu_pd(b.tangentialForce + k, _mm256_xor_pd(signed_, signBit));
    _mm256_storeu_pd(b.spring + k, zero);
    return;
  }
  // CundallStrackTangentialLaw::evaluate
  const __m256d inverseTangentialMass = _mm256_add_pd(
      _mm256_add_pd(inverseMass,
                    _mm256_mul_pd(_mm256_mul_pd(lengthA, lengthA), _mm256_loadu_pd(b.inverseInertiaA + k))),
      _mm256_mul_pd(_mm256_mul_pd(lengthB, lengthB), _mm256_loadu_pd(b.inverseInertiaB + k)));
  const __m256d tangentialMass = _mm256_div_pd(one, inverseTangentialMass);
  const __m256d stiffness = _mm256_mul_pd(
      lanesOf(b, k, [](const ContactParams& p) { return p.tangential.stiffnessRatio; }), youngModulus);
  const __m256d negativeLimit = _mm256_xor_pd(limit, signBit);
  __m256d spring =
      _mm256_sub_pd(_mm256_loadu_pd(b.spring + k), _mm256_mul_pd(_mm256_mul_pd(stiffness, sliding), step));
  spring = clampLikeStd(spring, negativeLimit, limit);
  __m256d force = _mm256_sub_pd(
      spring,
      _mm256_mul_pd(
          _mm256_mul_pd(lanesOf(b, k, [](const ContactParams& p) { return p.tangential.tangentialDamping; }),
                        _mm256_sqrt_pd(_mm256_mul_pd(stiffness, tangentialMass))),
          sliding));
  force = clampLikeStd(force, negativeLimit, limit);
  _mm256_storeu_pd(b.tangentialForce + k, force);
  _mm256_storeu_pd(b.spring + k, spring);
}

#endif

using BatchEvaluator = void (*)(ContactBatch&, double, TangentialLawKind);

BatchEvaluator chosenEvaluator() {
  return contactBatchVectorPathAvailable() ? evaluateContactBatchVector : evaluateContactBatchScalar;
}

}  // namespace

void evaluateContactBatchScalar(ContactBatch& batch, double dt, TangentialLawKind law) {
  for (int k = 0; k < batch.count; ++k) evaluateOne(batch, k, dt, law);
}

void evaluateContactBatchVector(ContactBatch& batch, double dt, TangentialLawKind law) {
  int k = 0;
#ifdef POLYDEM_CONTACT_BATCH_AVX2
  for (; k + 4 <= batch.count; k += 4) evaluateFour(batch, k, dt, law);
#endif
  for (; k < batch.count; ++k) evaluateOne(batch, k, dt, law);
}

bool contactBatchVectorPathAvailable() {
#ifdef POLYDEM_CONTACT_BATCH_AVX2
  return cpuHasAvx2();
#else
  return false;
#endif
}

void evaluateContactBatch(ContactBatch& batch, double dt, TangentialLawKind law) {
  static const BatchEvaluator evaluate = chosenEvaluator();
  evaluate(batch, dt, law);
}

}  // namespace polydem
