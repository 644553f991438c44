// Small scenes shared by the world tests.
#pragma once

#include "scenario/packing.hpp"
#include "world/world.hpp"

#include <cmath>

namespace polydem::testing {

/// Paper-like grains dropped in rows into a box and compacted under gravity with
/// friction 0.5 for 0.24 s: a dense packing, still moving, with more than one contact
/// per grain and plenty of sliding. The contact law is 100 times softer than the
/// paper's (Y = 1e7 N/m, dt = 2e-5 s, 0.2 of the stable step) so that it forms in
/// 12000 steps; what the tests check (bit identity) does not depend on the stiffness.
inline World densePacking(int threads, int grains = 400) {
  WorldSettings settings;
  settings.threads = threads;
  settings.minParallelIterations = 1;  // small scene: force the parallel loops anyway
  settings.timeStep = 2e-5;
  settings.contact.normal.youngModulus = 1e7;
  settings.verletSkin = 1e-3;
  World world(settings);
  const double width = std::sqrt(grains * meanGrainArea({}, 1) / 0.82);
  addBox(world, width, 3.0 * width, 0.05);
  DepositSettings fill;
  fill.grains = grains;
  fill.right = width;
  fill.velocityJitter = 0.2;
  addGrainsInRows(world, fill, 5000.0);
  world.advance(12000);
  return world;
}

}  // namespace polydem::testing
