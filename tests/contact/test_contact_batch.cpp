// The batched contact law: the vector path gives the scalar law's bits on every contact,
// random ones and the edge cases where max, min and clamp meet signed zeros.
#include "contact/contact_batch.hpp"

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cstdint>
#include <random>

namespace polydem {
namespace {

constexpr double kDt = 2.5e-6;

/// The laws a batch's contacts point to, one per contact.
using Laws = std::array<ContactParams, ContactBatch::kCapacity>;

/// A batch of `count` random contacts of the paper's scale: overlaps of 1e-9 to 1e-6
/// m^2 opening or closing, arms of a grain's size, sliding either way, springs up to
/// beyond the friction limit; every fourth one frictionless (limit 0).
/// With `shared`, every contact has the first's law (the vector path's broadcast), else
/// each its own (gathered).
ContactBatch randomBatch(std::mt19937_64& random, int count, Laws& laws, bool shared) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ContactBatch batch;
  for (int i = 0; i < count; ++i) {
    ContactParams& law = laws[static_cast<std::size_t>(i)];
    law.tangential.friction = i % 4 == 3 ? 0.0 : unit(random);
    law.viscous.viscosity = 1e3 * unit(random);
    law.normal.damping = unit(random);
    const int k = batch.add(shared ? laws[0] : law);
    batch.squaredLengthA[k] = 1e-5 * unit(random);
    batch.squaredLengthB[k] = 1e-5 * unit(random);
    batch.area[k] = 1e-6 * unit(random);
    batch.previousArea[k] = i % 5 == 0 ? 0.0 : batch.area[k] * (0.5 + unit(random));
    batch.inverseMass[k] = 1.0 / (0.01 + unit(random));
    batch.inverseInertiaA[k] = i % 7 == 0 ? 0.0 : 1e4 * unit(random);  // a wall's arm: 0
    batch.inverseInertiaB[k] = 1e4 * unit(random);
    batch.sliding[k] = (unit(random) - 0.5) * (i % 3 == 0 ? 1e-6 : 1.0);
    batch.spring[k] = (unit(random) - 0.5) * 100.0;
  }
  return batch;
}

/// Contacts where the comparisons decide: no sliding, signed zeros, a spring at the
/// limit, an overlap that just closed (the damping cap), one that opens fast (F_N = 0).
ContactBatch edgeBatch(Laws& laws) {
  ContactBatch batch;
  const double slidings[] = {0.0, -0.0, 1e-300, -1e-300, 0.3, -0.3, 0.0, 5.0};
  const double springs[] = {0.0, -0.0, 10.0, -10.0, 1e9, -1e9, -0.0, 0.0};
  for (int i = 0; i < 16; ++i) {
    ContactParams& law = laws[static_cast<std::size_t>(i)];
    law.tangential.friction = i % 2 == 0 ? 0.0 : 0.5;
    law.viscous.viscosity = i % 3 == 0 ? 0.0 : 100.0;
    const int k = batch.add(law);
    batch.squaredLengthA[k] = 2.5e-5;
    batch.squaredLengthB[k] = i % 4 == 0 ? 0.0 : 1e-5;  // an arm of length 0: l at its floor
    batch.area[k] = i < 8 ? 1e-7 : 1e-9;
    batch.previousArea[k] = i < 4 ? 0.0 : (i < 12 ? 1e-7 : 1e-6);
    batch.inverseMass[k] = 2.0;
    batch.inverseInertiaA[k] = 1e3;
    batch.inverseInertiaB[k] = 0.0;
    batch.sliding[k] = slidings[i % 8];
    batch.spring[k] = springs[(i + 3) % 8];
  }
  return batch;
}

void expectSameBits(const ContactBatch& scalar, const ContactBatch& vector) {
  for (int k = 0; k < scalar.count; ++k) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(scalar.normalForce[k]),
              std::bit_cast<std::uint64_t>(vector.normalForce[k]))
        << "contact " << k << ": " << scalar.normalForce[k] << " vs " << vector.normalForce[k];
    EXPECT_EQ(std::bit_cast<std::uint64_t>(scalar.tangentialForce[k]),
              std::bit_cast<std::uint64_t>(vector.tangentialForce[k]))
        << "contact " << k << ": " << scalar.tangentialForce[k] << " vs " << vector.tangentialForce[k];
    EXPECT_EQ(std::bit_cast<std::uint64_t>(scalar.spring[k]), std::bit_cast<std::uint64_t>(vector.spring[k]))
        << "contact " << k << ": " << scalar.spring[k] << " vs " << vector.spring[k];
  }
}

void compareTheTwoPaths(const ContactBatch& input, TangentialLawKind law) {
  ContactBatch scalar = input;
  ContactBatch vector = input;
  evaluateContactBatchScalar(scalar, kDt, law);
  evaluateContactBatchVector(vector, kDt, law);
  expectSameBits(scalar, vector);
}

class ContactBatchTest : public ::testing::TestWithParam<TangentialLawKind> {
 protected:
  void SetUp() override {
    if (!contactBatchVectorPathAvailable())
      GTEST_SKIP() << "this CPU has no AVX2: the scalar path runs alone";
  }
};

TEST_P(ContactBatchTest, VectorPathGivesTheScalarBitsOnRandomContacts) {
  std::mt19937_64 random(20261224);
  Laws laws;
  for (int round = 0; round < 2000; ++round)
    compareTheTwoPaths(randomBatch(random, 1 + round % 16, laws, round % 3 == 0), GetParam());
}

TEST_P(ContactBatchTest, VectorPathGivesTheScalarBitsWhereTheComparisonsDecide) {
  Laws laws;
  compareTheTwoPaths(edgeBatch(laws), GetParam());
}

INSTANTIATE_TEST_SUITE_P(BothTangentialLaws, ContactBatchTest,
                         ::testing::Values(TangentialLawKind::CundallStrack, TangentialLawKind::HaffWerner),
                         [](const ::testing::TestParamInfo<TangentialLawKind>& law) {
                           return law.param == TangentialLawKind::HaffWerner ? "HaffWerner" : "CundallStrack";
                         });

TEST(ContactBatch, ScalarPathIsTheContactLaw) {
  // One contact through contact_law.hpp's functions by hand, against the batch.
  ContactBatch batch;
  ContactParams params;
  const int k = batch.add(params);
  batch.squaredLengthA[k] = 2.5e-5;
  batch.squaredLengthB[k] = 1.6e-5;
  batch.area[k] = 2e-7;
  batch.previousArea[k] = 1.9e-7;
  batch.inverseMass[k] = 3.0;
  batch.inverseInertiaA[k] = 800.0;
  batch.inverseInertiaB[k] = 900.0;
  batch.sliding[k] = 0.01;
  batch.spring[k] = 1.5;
  evaluateContactBatch(batch, kDt, TangentialLawKind::CundallStrack);

  const double lengthA = 0.005, lengthB = 0.004;
  const double length = 4.0 * lengthA * lengthB / (lengthA + lengthB);
  const double normal = OverlapAreaNormalLaw::evaluate(params.normal, 2e-7, 1.9e-7, kDt, length, 1.0 / 3.0);
  const double inverseTangentialMass = 3.0 + lengthA * lengthA * 800.0 + lengthB * lengthB * 900.0;
  const auto tangential = CundallStrackTangentialLaw::evaluate(
      params.tangential, 1.5, 0.01, kDt, normal, 1.0 / inverseTangentialMass, params.normal.youngModulus);
  EXPECT_DOUBLE_EQ(batch.normalForce[0], normal);
  EXPECT_DOUBLE_EQ(batch.tangentialForce[0], tangential.force);
  EXPECT_DOUBLE_EQ(batch.spring[0], tangential.spring);
  EXPECT_GT(batch.normalForce[0], 0.0);
}

}  // namespace
}  // namespace polydem
