// The steps shared out over mpirun's ranks (world/domain_decomposition.hpp) give the
// bits of one process. Run by ctest under `mpirun -np 2` and `-np 3` (label mpi); the
// reference is the same world stepped by World::step, which one process always takes.
// Without mpirun the shared path is the plain one and the tests only check that.
#include "geometry/convex_polygon.hpp"
#include "parallel/communicator.hpp"
#include "scenario/packing.hpp"
#include "world/domain_decomposition.hpp"
#include "world/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace polydem {
namespace {

constexpr double kWidth = 0.12;  // m: the grains fill the left half of a box twice as wide

/// Grains dropped in rows into the left half of a box, with friction 0.5 and gravity
/// tilted to the right: the bed slides sideways while its grains touch.
World slidingBed(int grains) {
  WorldSettings settings;
  settings.threads = 2;  // two threads per rank, every loop in parallel however short
  settings.minParallelIterations = 1;
  settings.timeStep = 2e-5;
  settings.contact.normal.youngModulus = 1e7;
  settings.contact.tangential.friction = 0.5;
  settings.verletSkin = 1e-3;
  settings.gravity = {4.0, -9.0};
  World world(settings);
  addBox(world, 2.0 * kWidth, 4.0 * kWidth, 0.05);
  DepositSettings fill;
  fill.grains = grains;
  fill.right = kWidth;
  fill.velocityJitter = 0.2;
  addGrainsInRows(world, fill, 5000.0);
  return world;
}

/// A row of hexagons resting on a floor and a shorter row sliding over it at 0.5 m/s,
/// with friction: the sliders overtake the grains below them in x while pressed on
/// them, so they cross the slab edges (cut by grain count) with loaded springs.
World slidersOverARow() {
  WorldSettings settings;
  settings.timeStep = 2e-5;
  settings.contact.normal.youngModulus = 1e7;
  settings.contact.tangential.friction = 0.5;
  settings.verletSkin = 1e-3;
  World world(settings);
  constexpr double kRadius = 0.005;
  const double halfHeight = kRadius * std::sqrt(3.0) / 2.0;  // flat faces up and down
  world.addWall(rectangle({-0.3, -0.01}, {0.3, 0.0}));
  const ConvexPolygon hexagon = regularPolygon(6, kRadius);
  for (int k = 0; k < 24; ++k)
    world.addGrain(hexagon, {-0.12 + k * (2.0 * kRadius + 1e-4), halfHeight - 2e-6}, 0.0, 5000.0);
  for (int k = 0; k < 6; ++k)
    world.addGrain(hexagon, {-0.03 + k * (2.0 * kRadius + 1e-3), 3.0 * halfHeight - 4e-6}, 0.0, 5000.0,
                   {0.5, 0.0});
  return world;
}

/// One process's steps: World::step is never shared out.
void stepAlone(World& world, long steps, const World::BeforeStep& beforeEachStep = {}) {
  for (long s = 0; s < steps; ++s) {
    if (beforeEachStep) beforeEachStep(world);
    world.step();
  }
}

/// The same contacts, with the same springs and forces, bit for bit.
void expectSameContacts(const World& alone, const World& shared) {
  const std::vector<ContactRecord> a = alone.contacts();
  const std::vector<ContactRecord> b = shared.contacts();
  ASSERT_EQ(a.size(), b.size());
  std::size_t springs = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].tagA, b[k].tagA);
    EXPECT_EQ(a[k].tagB, b[k].tagB);
    EXPECT_EQ(a[k].tangentialSpring, b[k].tangentialSpring) << "contact " << a[k].tagA << "-" << a[k].tagB;
    EXPECT_EQ(a[k].normalForce, b[k].normalForce);
    springs += a[k].tangentialSpring != 0.0 ? 1 : 0;
  }
  EXPECT_GT(springs, 0U);  // friction is at work
}

TEST(DomainDecomposition, SharedStepsGiveTheBitsOfOneProcess) {
  World alone = slidingBed(120);
  stepAlone(alone, 1);  // forces of the first state
  World shared = alone;
  for (int chunk = 1; chunk <= 6; ++chunk) {
    stepAlone(alone, 300);
    shared.advance(300);
    ASSERT_EQ(alone.stateHash(), shared.stateHash()) << "after chunk " << chunk;
  }
  expectSameContacts(alone, shared);
  EXPECT_EQ(alone.candidateListBuilds(), shared.candidateListBuilds());
}

/// The counters of all ranks added up (each rank counts the grains it gave away).
DomainCounters summed(const std::vector<DomainCounters>& ranks) {
  DomainCounters sum;
  for (const DomainCounters& c : ranks) {
    sum.decompositions += c.decompositions;
    sum.grainsMoved += c.grainsMoved;
    sum.grainsMovedInContact += c.grainsMovedInContact;
  }
  return sum;
}

TEST(DomainDecomposition, GrainCrossingASlabEdgeInContactKeepsItsSpring) {
  World alone = slidersOverARow();
  stepAlone(alone, 200);  // the sliders pressed on the row, sliding: springs at mu F_N
  World shared = alone;
  const DomainCounters before = summed(domainCountersOfAllRanks());
  // Long calls: a call's first cut puts the edges where the counts say and the rebuilds
  // move them only to even the counts out, so it is the sliders (11 mm apart, 15 mm
  // in a call) that cross an edge while pressed on the row.
  for (int chunk = 1; chunk <= 2; ++chunk) {
    stepAlone(alone, 1500);
    shared.advance(1500);
    ASSERT_EQ(alone.stateHash(), shared.stateHash()) << "after chunk " << chunk;
    expectSameContacts(alone, shared);
  }
  if (Communicator::instance().distributed()) {
    const DomainCounters after = summed(domainCountersOfAllRanks());
    EXPECT_GT(after.decompositions - before.decompositions, 1);
    EXPECT_GT(after.grainsMovedInContact - before.grainsMovedInContact, 0)
        << "no grain changed ranks while touching (" << after.grainsMoved - before.grainsMoved << " moved in "
        << after.decompositions - before.decompositions << " cuts): the test does not test the migration";
  }
}

TEST(DomainDecomposition, ARebuildMigratesGrainsToNeighboursWithoutTheWholeState) {
  World alone = slidingBed(160);
  stepAlone(alone, 1);
  World shared = alone;
  const std::vector<DomainCounters> before = domainCountersOfAllRanks();
  stepAlone(alone, 900);
  shared.advance(900);
  ASSERT_EQ(alone.stateHash(), shared.stateHash());
  const Communicator& comm = Communicator::instance();
  if (!comm.distributed()) return;
  const std::vector<DomainCounters> after = domainCountersOfAllRanks();
  ASSERT_EQ(after.size(), static_cast<std::size_t>(comm.size()));
  const auto wholeState = static_cast<double>(shared.serialize().size());
  long moved = 0;
  for (std::size_t r = 0; r < after.size(); ++r) {
    const long rebuilds = after[r].rebuilds - before[r].rebuilds;
    const long steps = after[r].steps - before[r].steps;
    ASSERT_GT(rebuilds, 2) << "rank " << r;
    // What a rebuild sends: the grains that crossed an edge and the new ghost lists, a
    // small part of the state (the whole state gathered would be `wholeState` per rank).
    const double perRebuild = static_cast<double>(after[r].migration.bytes - before[r].migration.bytes +
                                                  after[r].halo.bytes - before[r].halo.bytes) /
                              static_cast<double>(rebuilds);
    EXPECT_LT(perRebuild, 0.25 * wholeState) << "rank " << r;
    // Ghosts go to the neighbour slabs only, one message each per step.
    const double messages = static_cast<double>(after[r].ghosts.messages - before[r].ghosts.messages) /
                            static_cast<double>(steps);
    EXPECT_LE(messages, r == 0 || r + 1 == after.size() ? 1.0 : 2.0) << "rank " << r;
    EXPECT_GT(after[r].ghostsAtCuts - before[r].ghostsAtCuts, 0) << "rank " << r;
    moved += after[r].grainsMoved - before[r].grainsMoved;
  }
  EXPECT_GT(moved, 0) << "no grain crossed an edge: the test does not test the migration";
  const std::string lines = describeDomainTraffic(before, after);
  EXPECT_NE(lines.find("rank 0 of"), std::string::npos) << lines;
}

TEST(DomainDecomposition, DrivenBodyForcesAndTheEnergyLedgerMatchOneProcess) {
  World alone = slidingBed(80);
  stepAlone(alone, 1200);
  const std::uint32_t plate = alone.addDrivenBody(rectangle({0.01, 0.06}, {0.11, 0.065}), {0.0, -0.05});
  alone.enableEnergyLedger();
  // A velocity that changes every step, read from the world that takes the step.
  const World::BeforeStep press = [plate](World& w) {
    w.setDrivenVelocity(plate, {0.01, -0.05 - 1e-3 * static_cast<double>(w.stepCount() % 7)});
  };
  World shared = alone;
  stepAlone(alone, 900, press);
  shared.advance(900, press);
  EXPECT_EQ(alone.stateHash(), shared.stateHash());
  const BodyState a = alone.body(plate);
  const BodyState b = shared.body(plate);
  EXPECT_EQ(a.force.x, b.force.x);
  EXPECT_EQ(a.force.y, b.force.y);
  EXPECT_EQ(a.torque, b.torque);
  EXPECT_NE(a.force.y, 0.0);  // the plate touches the bed
  EXPECT_EQ(alone.energyBalance().workDriven, shared.energyBalance().workDriven);
  EXPECT_EQ(alone.energyBalance().workGravity, shared.energyBalance().workGravity);
  EXPECT_EQ(alone.energyBalance().dissipatedFriction, shared.energyBalance().dissipatedFriction);
}

}  // namespace
}  // namespace polydem

int main(int argc, char** argv) {
  polydem::Communicator::initialize(argc, argv);
  if (!polydem::Communicator::instance().isRoot()) {
    polydem::serveDecomposedSteps();
    polydem::Communicator::finalize();
    return 0;
  }
  ::testing::InitGoogleTest(&argc, argv);
  const int status = RUN_ALL_TESTS();
  polydem::endDecomposedSteps();
  polydem::Communicator::finalize();
  return status;
}
