// The contact law (contact_law.hpp) over a batch of touching pairs at once.
//
// The pair loop finds each pair's overlap one pair at a time (branchy geometry), then
// hands up to ContactBatch::kCapacity touching pairs to evaluateContactBatch. The law is
// a chain of square roots and divisions: evaluated one pair at a time between two
// overlaps, each pair paid the chain's whole latency; in a batch the contacts are
// independent, so they keep the divider busy, and where the CPU has AVX2 four contacts
// share each instruction.
//
// Bits: every lane does the scalar law's operations in the scalar law's order (no fused
// multiply-add, build option -ffp-contract=off; max, min and clamp with the scalar
// code's operand order, so NaN and signed zeros come out the same), so the vector path
// gives the scalar path's results bit for bit on any machine and thread count
// (tests/contact/test_contact_batch.cpp compares them on random and edge-case contacts).
// Rejected: reciprocal and reciprocal-square-root approximations (faster, not the same
// bits); AVX-512 (eight lanes, but not on every machine a run may move to, and the four
// lanes already leave the batch's cost below the overlap's).
#pragma once

#include "contact/contact_law.hpp"

namespace polydem {

/// Touching pairs whose law is evaluated together: the inputs the pair loop gathers
/// (per contact, structure of arrays), the results the law writes back.
struct ContactBatch {
  static constexpr int kCapacity = 16;
  int count = 0;

  // Inputs, per contact.
  double squaredLengthA[kCapacity];        ///< m^2: dot(r_A, r_A), r_A from A's centre to the contact point
  double squaredLengthB[kCapacity];        ///< m^2
  double area[kCapacity];                  ///< m^2: overlap area now
  double previousArea[kCapacity];          ///< m^2: at the previous step (0 when it just closed)
  double inverseMass[kCapacity];           ///< 1/kg: 1/m_A + 1/m_B
  double inverseInertiaA[kCapacity];       ///< 1/(kg m^2)
  double inverseInertiaB[kCapacity];       ///< 1/(kg m^2)
  double sliding[kCapacity];               ///< m/s: v_t, the relative velocity along the tangent
  double spring[kCapacity];                ///< N: Cundall-Strack S before the step; after it on return
  const ContactParams* params[kCapacity];  ///< its materials' pair in the contact table

  // Results, per contact.
  double normalForce[kCapacity];      ///< F_N (N), >= 0
  double tangentialForce[kCapacity];  ///< F_T (N), along t

  bool full() const { return count == kCapacity; }
  /// Appends a contact of the law `parameters`; the caller fills its inputs at the
  /// index returned.
  int add(const ContactParams& parameters) {
    params[count] = &parameters;
    return count++;
  }
};

/// The law on every contact of `batch` (dt in s): normalForce, tangentialForce and the
/// updated spring. On the vector path where the CPU has one, else contact by contact;
/// the same bits either way.
void evaluateContactBatch(ContactBatch& batch, double dt, TangentialLawKind law);

/// Contact by contact with contact_law.hpp's functions: the reference the vector path
/// matches, and the path of a CPU without AVX2.
void evaluateContactBatchScalar(ContactBatch& batch, double dt, TangentialLawKind law);

/// Four contacts per instruction (AVX2); the remainder contact by contact. Callable
/// only where contactBatchVectorPathAvailable().
void evaluateContactBatchVector(ContactBatch& batch, double dt, TangentialLawKind law);

/// Whether this CPU runs the vector path (AVX2).
bool contactBatchVectorPathAvailable();

/// The characteristic length of the paper, l = 4 |r_A||r_B| / (|r_A| + |r_B|), kept away
/// from 0 so that a pathological overlap stays finite for the blow-up diagnosis; as the
/// pair loop computes it (the energy ledger recomputes it the same way).
inline double characteristicLength(double lengthA, double lengthB) {
  return std::max(4.0 * lengthA * lengthB / (lengthA + lengthB), 1e-12);
}

}  // namespace polydem
