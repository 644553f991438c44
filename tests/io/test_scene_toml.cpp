// Scene files: every form of body, material and table parsed as documented, errors
// naming file, line and key, and the resolved run.toml a fixed point that rebuilds the
// same world bit for bit.
#include "io/config_toml.hpp"
#include "io/presets.hpp"
#include "io/scene_keys.hpp"
#include "io/scene_toml.hpp"
#include "scenario/pullout.hpp"
#include "scenario/scene.hpp"
#include "scenario/time_step.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace polydem {
namespace {

namespace fs = std::filesystem;

const char* const kScene = R"(
[scene]
name = "all forms"
duration = 0.001
dt = 1e-6
gravity = [0.0, -4.0]

[output]
trajectory_period = 1e-6

[[material]]
name = "sand"
density = 2500.0

[[material]]
name = "steel"
density = 7800.0

[[contact]]
youngs_modulus = 1e8
mu = 0.4

[[contact]]
materials = ["steel", "sand"]
mu = 0.1

[[grain]]
vertices = [[0.0, 0.0], [0.01, 0.0], [0.0, 0.01]]
position = [0.0, 0.05]
angle = 0.5
velocity = [0.1, 0.2]
omega = 3.0
material = "sand"

[[grain]]
frame = "world"
vertices = [[0.03, 0.04], [0.03, 0.05], [0.04, 0.05], [0.04, 0.04]]   # clockwise: turned round

[[grain]]
corners = 5
radius = 0.004
phase = 0.2
position = [0.06, 0.05]
material = "steel"

[[wall]]
segment = [[-0.1, 0.0], [0.1, 0.0]]
thickness = 0.02
material = "steel"

[[wall]]
rectangle = [[0.1, 0.0], [0.12, 0.1]]

[[driven]]
rectangle = [[-0.05, 0.08], [-0.03, 0.09]]
velocity = [[0.0, 0.0, 0.0], [0.0005, 0.0, 1.0], [0.0008, 0.0, 1.0]]
omega = [[0.0, 0.0], [0.001, 2.0]]
interpolation = "constant"
material = "steel"

[[driven]]
corners = 6
radius = 0.01
position = [0.0, 0.2]
angle = 0.3
velocity = [0.0, -1.0]
)";

SceneConfig parse(const std::string& text, const fs::path& base = ".") {
  return parseScene(text, "scene.toml", base);
}

std::string errorOf(const std::string& text, const fs::path& base = ".") {
  try {
    parse(text, base);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneToml, EveryFormOfBodyMaterialAndTable) {
  const SceneConfig c = parse(kScene);
  EXPECT_EQ(c.name, "all forms");
  EXPECT_EQ(c.gravity, (Vec2{0.0, -4.0}));
  EXPECT_EQ(c.output.trajectoryPeriod, 1e-6);
  EXPECT_EQ(c.outputSteps().trajectory, 1);
  EXPECT_EQ(c.outputSteps().energy, 10);  // default: a hundredth of the 1000 steps
  ASSERT_EQ(c.materials.size(), 3U);      // sand, steel and the implicit default
  EXPECT_EQ(c.materials[2].name, "default");
  const std::vector<ContactParams> table = c.contactTable();
  EXPECT_EQ(table[0 * 3 + 1].tangential.friction, 0.1);  // sand-steel
  EXPECT_EQ(table[1 * 3 + 0].tangential.friction, 0.1);
  EXPECT_EQ(table[0 * 3 + 1].normal.youngModulus, 1e8);  // the pair starts from the default
  EXPECT_EQ(table[0 * 3 + 0].tangential.friction, 0.4);

  ASSERT_EQ(c.grains.size(), 3U);
  EXPECT_EQ(c.grains[0].position, (Vec2{0.0, 0.05}));
  EXPECT_EQ(c.grains[0].angle, 0.5);
  EXPECT_EQ(c.grains[0].angularVelocity, 3.0);
  EXPECT_EQ(c.grains[1].material, 2U);
  EXPECT_TRUE(isStrictlyConvexCounterClockwise(c.grains[1].shape));
  EXPECT_NEAR(c.grains[1].position.x, 0.035, 1e-15);
  EXPECT_NEAR(c.grains[1].position.y, 0.045, 1e-15);
  EXPECT_EQ(c.grains[2].shape.vertices.size(), 5U);

  ASSERT_EQ(c.walls.size(), 2U);
  // The segment's wall lies on its right-hand side: below y = 0, 0.02 m thick.
  double lowest = 0.0, highest = -1.0;
  for (Vec2 v : c.walls[0].shape.vertices) lowest = std::min(lowest, v.y), highest = std::max(highest, v.y);
  EXPECT_NEAR(lowest, -0.02, 1e-15);
  EXPECT_EQ(highest, 0.0);

  ASSERT_EQ(c.driven.size(), 2U);
  EXPECT_FALSE(c.driven[0].velocity.linear);
  EXPECT_EQ(c.driven[0].velocity.at(0.0004).y, 0.0);  // held until the next time
  EXPECT_EQ(c.driven[0].velocity.at(0.0006).y, 1.0);
  EXPECT_EQ(c.driven[0].angularVelocity.at(0.002), 2.0);  // held after the last time
  EXPECT_TRUE(c.driven[1].velocity.linear);
  EXPECT_EQ(c.driven[1].velocity.at(0.5), (Vec2{0.0, -1.0}));
  const MassProperties hexagon = massProperties(c.driven[1].shape);
  EXPECT_NEAR(hexagon.centroid.x, 0.0, 1e-15);
  EXPECT_NEAR(hexagon.centroid.y, 0.2, 1e-15);
}

TEST(SceneToml, PiecewiseLinearTableInterpolatesAndHolds) {
  PiecewiseTable<double> t{{1.0, 2.0, 4.0}, {10.0, 20.0, 0.0}, true};
  EXPECT_EQ(t.at(0.0), 10.0);
  EXPECT_EQ(t.at(1.5), 15.0);
  EXPECT_EQ(t.at(3.0), 10.0);
  EXPECT_EQ(t.at(9.0), 0.0);
  t.linear = false;
  EXPECT_EQ(t.at(1.5), 10.0);
  EXPECT_EQ(t.at(2.0), 20.0);
  EXPECT_EQ(t.at(3.9), 20.0);
}

TEST(SceneToml, ResolvedSceneIsAFixedPointAndRebuildsTheSameWorld) {
  const SceneConfig c = parse(kScene);
  const std::string resolved = writeScene(c);
  const SceneConfig again = parse(resolved);
  EXPECT_EQ(writeScene(again), resolved);
  Scene one(c, 1);
  Scene two(again, 1);
  one.advance(500);
  two.advance(500);
  EXPECT_EQ(one.world().stateHash(), two.world().stateHash());
}

TEST(SceneToml, BodiesGetTheirMaterialsAndDensities) {
  const SceneConfig c = parse(kScene);
  const Scene scene(c, 1);
  const World& w = scene.world();
  EXPECT_EQ(w.materialCount(), 3U);
  EXPECT_EQ(w.material(0), 0U);  // sand
  EXPECT_EQ(w.material(2), 1U);  // steel
  EXPECT_DOUBLE_EQ(w.body(0).mass, 2500.0 * 0.5 * 0.01 * 0.01);
  EXPECT_EQ(w.body(3).motion, Motion::Fixed);
  EXPECT_EQ(w.body(5).motion, Motion::Driven);
  EXPECT_EQ(scene.drivenTags(), (std::vector<std::uint32_t>{5, 6}));
  EXPECT_EQ(scene.sourceOf(1), "grain[1]");
  EXPECT_EQ(scene.sourceOf(4), "wall[1]");
  EXPECT_EQ(w.contactParams(0, 1).tangential.friction, 0.1);
}

TEST(SceneToml, GrainsFromCsvAnyOrientationInOrderOfFirstAppearance) {
  const fs::path folder = fs::temp_directory_path() / ("polydem-scene-csv-" + std::to_string(::getpid()));
  fs::create_directories(folder);
  {
    std::ofstream csv(folder / "grains.csv");
    csv << "x,y,tag,colour\n"
        << "0.0,0.0,b,red\n0.01,0.0,b,red\n0.01,0.01,b,red\n"     // counter-clockwise
        << "0.1,0.0,a,blue\n0.1,0.01,a,blue\n0.11,0.0,a,blue\n";  // clockwise
  }
  const SceneConfig c = parse(
      "[scene]\nduration = 0.001\ndt = 1e-6\n[[grains_csv]]\nfile = \"grains.csv\"\n"
      "velocity = [0.5, 0.0]\n",
      folder);
  ASSERT_EQ(c.grains.size(), 2U);
  EXPECT_EQ(c.grains[0].source, "grains.csv:2 tag b");
  EXPECT_EQ(c.grains[1].source, "grains.csv:5 tag a");
  EXPECT_TRUE(isStrictlyConvexCounterClockwise(c.grains[1].shape));
  EXPECT_EQ(c.grains[1].velocity, (Vec2{0.5, 0.0}));
  std::ofstream(folder / "short.csv") << "tag,x,y\n1,0,0\n1,1,0\n";
  EXPECT_NE(errorOf("[scene]\nduration = 0.001\ndt = 1e-6\n[[grains_csv]]\nfile = \"short.csv\"\n", folder)
                .find("short.csv:2: grain '1' has 2 corners"),
            std::string::npos);
  fs::remove_all(folder);
}

TEST(SceneToml, ErrorsNameFileLineAndKey) {
  const std::string head = "[scene]\nduration = 0.001\ndt = 1e-6\n";
  const std::string grain = "[[grain]]\ncorners = 6\nradius = 0.01\nposition = [0.0, 0.0]\n";
  EXPECT_NE(errorOf("[scene]\ndt = 1e-6\n" + grain).find("scene needs the key 'scene.duration'"),
            std::string::npos);
  EXPECT_NE(errorOf(head + "[[material]]\nname = \"a\"\n[[material]]\nname = \"a\"\n" + grain)
                .find("scene.toml:7:8: key 'material[1].name' = \"a\" names a material twice"),
            std::string::npos);
  EXPECT_NE(errorOf(head + "[[contact]]\nmu = 0.1\n[[contact]]\nmu = 0.2\n" + grain)
                .find("only one default is allowed"),
            std::string::npos);
  EXPECT_NE(
      errorOf(head + "[[grain]]\nframe = \"world\"\nvertices = [[0, 0], [1, 0], [0, 1]]\nposition = [1, 1]\n")
          .find("'grain[0].position' does not apply with frame = \"world\""),
      std::string::npos);
  EXPECT_NE(errorOf(head + "[[grain]]\nvertices = [[0, 0], [1, 0], [0, 1]]\n").find("needs a 'position'"),
            std::string::npos);
  EXPECT_NE(errorOf(head + "[[grain]]\ncorners = 6\nvertices = [[0, 0], [1, 0], [0, 1]]\nposition = [0, 0]\n")
                .find("exactly one of 'vertices'"),
            std::string::npos);
  EXPECT_NE(errorOf(head + grain + "[[driven]]\nrectangle = [[0, 0], [1, 1]]\nvelocity = [1.0]\n")
                .find("scene.toml:10:12: key 'driven[0].velocity' must be a list of 2 numbers"),
            std::string::npos);
  EXPECT_NE(errorOf(head + grain + "[[wall]]\nsegment = [[0, 0], [0, 0]]\n").find("two different points"),
            std::string::npos);
  EXPECT_NE(errorOf(head + grain + "[[deposit]]\ngrains = 10\nleft = 0.0\nright = 0.01\nbottom = 0.0\n")
                .find("narrower than two grains"),
            std::string::npos);
  EXPECT_NE(errorOf(head + grain + "[[grains_from_run]]\nrun = \"no/such/run\"\n").find("is not a directory"),
            std::string::npos);
  EXPECT_NE(errorOf(head + grain + "[output]\nenergy_period = 0\n")
                .find("scene.toml:9:17: key 'output.energy_period' = 0.0 is out of range: it must be > 0.0"),
            std::string::npos);
  EXPECT_TRUE(isSceneText(head, "x.toml"));
  EXPECT_FALSE(isSceneText("[contact]\nmu = 0.2\n", "x.toml"));
}

// A [[deposit]] and a [[stage]] of kind "deposit" read into the one DepositSettings, and
// a file without [[stage]] runs its [[deposit]] as that stage (a gap of 1e-4 m, the
// kinetic energy per grain, allowed unsettled).
TEST(SceneToml, ADepositTableAndADepositStageReadIntoOneDepositSettings) {
  const std::string head = "[scene]\nduration = 0.001\ndt = 1e-6\n";
  const std::string keys =
      "grains = 30\nseed = 4\nmean_radius = 0.004\nleft = 0.01\nright = 0.1\nbottom = 0.02\n"
      "max_settle_time = 0.2\n";
  const SceneConfig table =
      parseScene(head + "[[deposit]]\n" + keys + "settle_energy = 1e-5\n", "a.toml", ".");
  const SceneConfig staged =
      parseScene(head + "[[stage]]\nkind = \"deposit\"\n" + keys +
                     "settle_threshold = 1e-5\n[[stage]]\nkind = \"hold\"\nduration = 0.001\n",
                 "b.toml", ".");
  ASSERT_EQ(table.deposits.size(), 1U);
  const DepositSettings& read = table.deposits[0];
  EXPECT_EQ(read.settleThreshold, 1e-5);
  const DepositSettings run = std::get<DepositStage>(sceneProtocol(table).stages.at(0)).settings;
  const DepositSettings& stage = std::get<DepositStage>(staged.protocol.stages.at(0)).settings;
  for (const DepositSettings* d : {&run, &stage}) {
    EXPECT_EQ(d->grains, read.grains);
    EXPECT_EQ(d->seed, read.seed);
    EXPECT_EQ(d->firstIndex, 0);
    EXPECT_EQ(d->shape.meanRadius, read.shape.meanRadius);
    EXPECT_EQ(d->left, read.left);
    EXPECT_EQ(d->right, read.right);
    EXPECT_EQ(d->bottom, read.bottom);
    EXPECT_EQ(d->gap, 1e-4);
    EXPECT_EQ(d->measure, SettleMeasure::EnergyPerGrain);
    EXPECT_EQ(d->settleThreshold, read.settleThreshold);
    EXPECT_EQ(d->maxSettleTime, read.maxSettleTime);
    EXPECT_TRUE(d->allowUnsettled);
  }
}

// The scene file and the pullout's configuration read their keys through one key table
// (io/key_table): the same messages, ranges and suggestions in both.
TEST(SceneToml, MessagesAreThoseOfThePulloutConfiguration) {
  const std::string head = "[scene]\nduration = 0.001\ndt = 1e-6\n";
  const std::string grain = "[[grain]]\ncorners = 6\nradius = 0.01\nposition = [0.0, 0.0]\n";
  // Unknown keys, with the nearest known one, in [scene] and in an element.
  EXPECT_NE(errorOf(head + "dtt = 1e-6\n" + grain)
                .find("scene.toml:4:7: unknown key 'scene.dtt'; did you mean 'scene.dt'?"),
            std::string::npos);
  EXPECT_NE(errorOf(head + grain + "[[contact]]\nmue = 0.3\n")
                .find("scene.toml:9:7: unknown key 'contact[0].mue'; did you mean 'contact[0].mu'?"),
            std::string::npos);
  // Out of range, naming the key and the range, as the pullout says it of the same key.
  const std::string scene = errorOf(
      head + "[[deposit]]\ngrains = 10\nradius_spread = 0.95\nleft = 0.0\nright = 0.2\nbottom = 0.0\n");
  EXPECT_NE(
      scene.find("scene.toml:6:17: key 'deposit[0].radius_spread' = 0.95 is out of range: it must be >= "
                 "0.0 and <= 0.9"),
      std::string::npos)
      << scene;
  PulloutConfig pullout = parseConfig("[grains]\nradius_spread = 0.95\n", "run.toml", PulloutConfig{});
  try {
    validateConfig(pullout);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "key 'grains.radius_spread' = 0.95 is out of range: it must be >= 0.0 and <= 0.9");
  }
  // A word that is not one of the choices: the same message for [grains] and [[deposit]].
  EXPECT_NE(
      errorOf(head + "[[deposit]]\ngrains = 10\nshape = \"round\"\nleft = 0.0\nright = 0.2\nbottom = 0.0\n")
          .find("key 'deposit[0].shape' = \"round\" must be one of \"ellipse\", \"random-angles\""),
      std::string::npos);
  try {
    parseConfig("[grains]\nshape = \"round\"\n", "run.toml", PulloutConfig{});
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "run.toml:2:9: key 'grains.shape' = \"round\" must be one of \"ellipse\", \"random-angles\"");
  }
  // Wrong types.
  EXPECT_NE(errorOf("[scene]\nduration = 0.001\ndt = \"small\"\n" + grain)
                .find("scene.toml:3:6: key 'scene.dt' must be a number"),
            std::string::npos);
}

TEST(SceneToml, UnreadableFilesAreNamed) {
  try {
    loadSceneFile("no/such/scene.toml");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "no/such/scene.toml: cannot open the scene file");
  }
  const fs::path folder = fs::temp_directory_path() / ("polydem-scene-dir-" + std::to_string(::getpid()));
  fs::create_directories(folder);
  try {
    loadSceneFile(folder.string());
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(": is a directory, not a scene file"), std::string::npos)
        << e.what();
  }
  fs::remove_all(folder);
}

TEST(SceneToml, OutputIntervalsAreSecondsAndStepCountsAreRefused) {
  const std::string head = "[scene]\nduration = 0.001\ndt = 1e-6\n";
  const std::string grain = "[[grain]]\ncorners = 6\nradius = 0.01\nposition = [0.0, 0.0]\n";
  const SceneConfig c = parse(head + grain + "[output]\nenergy_period = 2e-5\ncheckpoint_period = 5e-4\n");
  EXPECT_EQ(c.outputSteps().energy, 20);
  EXPECT_EQ(c.outputSteps().checkpoint, 500);
  EXPECT_EQ(c.outputSteps().trajectory, 10);  // a hundredth of the duration
  EXPECT_EQ(c.outputSteps().snapshot, 100);   // a tenth
  const std::string message = errorOf(head + grain + "[output]\nenergy_interval = 20\n");
  EXPECT_NE(message.find("scene.toml:9:19: key 'output.energy_interval' counted steps and is no longer read"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("write 'output.energy_period' (s) instead"), std::string::npos) << message;
  EXPECT_NE(message.find("energy_period = 2e-05"), std::string::npos) << message;
  EXPECT_NE(errorOf(head + grain + "[output]\ncheckpoint_interval = 0.5\n")
                .find("key 'output.checkpoint_interval' counted steps and is no longer read"),
            std::string::npos);
}

TEST(SceneToml, SetChangesAnyKeyOfTheSceneWithTheFilesChecks) {
  const std::string text = std::string(kScene);
  auto withSet = [&](std::vector<std::string> overrides) {
    return parseScene(text, "scene.toml", ".", overrides);
  };
  auto errorWithSet = [&](std::vector<std::string> overrides) {
    try {
      withSet(std::move(overrides));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const SceneConfig c =
      withSet({"scene.dt=5e-7", "output.energy_period=1e-5", "contact[1].mu=0.2",
               "grain[0].velocity=[1.0, 2.0]", "material[0].density = 3000", "scene.name=changed"});
  EXPECT_EQ(c.dt, 5e-7);
  EXPECT_EQ(c.output.energyPeriod, 1e-5);
  EXPECT_EQ(c.contactPairs[0].params.tangential.friction, 0.2);
  EXPECT_EQ(c.grains[0].velocity, (Vec2{1.0, 2.0}));
  EXPECT_EQ(c.materials[0].density, 3000.0);
  EXPECT_EQ(c.name, "changed");
  // The written scene records the values set, and reads back as itself.
  const std::string written = writeScene(c);
  EXPECT_NE(written.find("dt = 5e-07 "), std::string::npos);
  EXPECT_EQ(writeScene(parse(written)), written);

  EXPECT_EQ(errorWithSet({"scene.dtt=1e-6"}), "--set: unknown key 'scene.dtt'; did you mean 'scene.dt'?");
  EXPECT_EQ(errorWithSet({"contact[0].mue=0.1"}),
            "--set: unknown key 'contact[0].mue'; did you mean 'contact[0].mu'?");
  EXPECT_NE(errorWithSet({"contact[5].mu=0.1"}).find("--set: unknown key 'contact[5].mu'"),
            std::string::npos);
  EXPECT_EQ(errorWithSet({"contact[0].mu=-1"}),
            "--set contact[0].mu: key 'contact[0].mu' = -1.0 is out of range: it must be >= 0.0");
  EXPECT_EQ(errorWithSet({"scene.dt=small"}), "--set scene.dt: key 'scene.dt' must be a number");
  EXPECT_EQ(errorWithSet({"scene.dt"}), "--set scene.dt: expected key=value");
  EXPECT_NE(errorWithSet({"output.energy_interval=10"})
                .find("--set: key 'output.energy_interval' counted steps and is no longer read"),
            std::string::npos);
}

// One stable-step bound for both kinds of run: sqrt(m_min / Y).
TEST(SceneToml, StableTimeStepIsThePulloutsBound) {
  const std::string grain = "[[grain]]\ncorners = 4\nradius = 0.01\nposition = [0.0, 0.0]\n";
  // A square of circum-radius 0.01 m has area 2e-4 m^2, mass 1 kg at 5000 kg/m^2.
  const double bound = stableTimeStep(5000.0 * 2e-4, 1e9);
  EXPECT_NO_THROW(
      parse("[scene]\nduration = 0.001\ndt = " + formatTomlDouble(bound * (1 - 1e-9)) + "\n" + grain));
  const std::string message =
      errorOf("[scene]\nduration = 0.001\ndt = " + formatTomlDouble(bound * (1 + 1e-9)) + "\n" + grain);
  EXPECT_NE(message.find("key 'scene.dt' = "), std::string::npos) << message;
  EXPECT_NE(message.find("is above the stable bound " + formatTomlDouble(bound) + " s = sqrt(m_min / Y)"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("grain[0], m_min = "), std::string::npos) << message;
}

TEST(SceneToml, ThePulloutAsASceneFileIsAFixedPointWithItsProtocol) {
  const PulloutConfig tiny = *presetConfig("tiny");
  const std::string text = writeScene(pulloutAsScene(tiny));
  const SceneConfig parsed = parseScene(text, "tiny.toml", ".");
  EXPECT_EQ(writeScene(parsed), text);
  const Protocol expected = pulloutScenario(tiny).protocol;
  ASSERT_EQ(parsed.protocol.stages.size(), expected.stages.size());
  for (std::size_t k = 0; k < expected.stages.size(); ++k)
    EXPECT_EQ(parsed.protocol.stages[k].index(), expected.stages[k].index()) << "stage " << k;
  const auto& above = std::get<DepositStage>(parsed.protocol.stages[2]);
  EXPECT_EQ(above.onTopOfDriven, 0);
  EXPECT_EQ(above.settings.firstIndex, tiny.deposition.grainsBelow);
  EXPECT_EQ(above.settings.measure, SettleMeasure::EnergyRatio);
  ASSERT_TRUE(parsed.protocol.bodyRecords);
  EXPECT_EQ(parsed.protocol.bodyRecords->stage, 5U);
  EXPECT_EQ(parsed.protocol.bodyRecords->interval, tiny.pull.recordInterval);
  ASSERT_TRUE(parsed.protocol.bedReport);
  // The measurements of the records see the pullout's plate, box and grains.
  const RecordSettings settings = bodyRecordSettings(parsed);
  const RecordSettings pullout = recordSettingsOf(tiny);
  EXPECT_EQ(settings.plateWidth, pullout.plateWidth);
  EXPECT_EQ(settings.boxWidth, pullout.boxWidth);
  EXPECT_EQ(settings.meanRadius, pullout.meanRadius);
}

TEST(SceneToml, StagesAndRecordsAreChecked) {
  const std::string text = writeScene(pulloutAsScene(*presetConfig("tiny")));
  const auto refused = [&](const std::string& from, const std::string& to, const std::string& message) {
    std::string changed = text;
    const std::size_t at = changed.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    changed.replace(at, from.size(), to);
    try {
      parseScene(changed, "tiny.toml", ".");
      ADD_FAILURE() << "accepted: " << to;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  refused("kind = \"hold\"", "kind = \"wait\"", "must be one of");
  refused("on_top_of = \"plate\"", "on_top_of = 1", "stage[2].on_top_of");
  refused("kind = \"hold\"\nduration = 0.01", "kind = \"hold\"\nduration = 0.07", "scene.duration");
  refused("stage = \"pull\"", "stage = 4", "of kind \"drive\"");
  refused("kind = \"set_friction\"\nmu", "kind = \"set_friction\"\nfriction",
          "stage[3] needs the key 'stage[3].mu'");
  refused("[[record]]   # pullout.csv", "[[recorded]]   # pullout.csv", "unknown key 'recorded'");
}

// --- Names: stages, driven bodies and deposits referred to by name or by position ---

/// The tiny preset's pullout as a scene file, with each `from` replaced by its `to`
/// (every occurrence).
std::string tinySceneWith(const std::vector<std::pair<std::string, std::string>>& changes) {
  std::string text = writeScene(pulloutAsScene(*presetConfig("tiny")));
  for (const auto& [from, to] : changes) {
    std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    for (; at != std::string::npos; at = text.find(from, at + to.size())) text.replace(at, from.size(), to);
  }
  return text;
}

/// The 1-based line of the first `needle` in `text`, as "FILE:LINE:".
std::string lineOf(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return "tiny.toml:" + std::to_string(1 + std::count(text.begin(), text.begin() + at, '\n')) + ":";
}

std::string errorOfTiny(const std::string& text) {
  try {
    parseScene(text, "tiny.toml", ".");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(SceneNames, ThePresetRefersByNameAndTheNamesStandForThePositions) {
  const std::string text = tinySceneWith({});
  for (const char* line : {"name = \"pull\"\nkind = \"drive\"", "body_name = \"plate\"",
                           "on_top_of = \"plate\"", "stage = \"pull\"", "[[stage.motion]]\nbody = \"plate\""})
    EXPECT_NE(text.find(line), std::string::npos) << line;
  const SceneConfig c = parseScene(text, "tiny.toml", ".");
  EXPECT_EQ(c.names.stages,
            (std::vector<std::string>{"deposit below plate", "place plate", "deposit above plate",
                                      "set friction", "relax", "pull"}));
  EXPECT_EQ(c.names.driven, std::vector<std::string>{"plate"});
  ASSERT_TRUE(c.protocol.bodyRecords);
  EXPECT_EQ(c.protocol.bodyRecords->stage, 5U);
  EXPECT_EQ(c.protocol.bodyRecords->driven, 0U);
  EXPECT_EQ(c.protocol.bedReport->driven, 0U);
  EXPECT_EQ(std::get<DepositStage>(c.protocol.stages[2]).onTopOfDriven, 0);
  EXPECT_EQ(std::get<DriveStage>(c.protocol.stages[5]).motions.at(0).driven, 0U);
  // run.toml keeps the names and the references by name.
  EXPECT_EQ(writeScene(c), text);
}

TEST(SceneNames, PositionsAreStillAcceptedAndGiveTheSameScene) {
  const SceneConfig byName = parseScene(tinySceneWith({}), "tiny.toml", ".");
  const std::string byPosition = tinySceneWith({{"stage = \"pull\"", "stage = 5"},
                                                {"body = \"plate\"", "body = 0"},
                                                {"on_top_of = \"plate\"", "on_top_of = 0"}});
  EXPECT_EQ(byPosition.find("body = \"plate\""), std::string::npos);
  EXPECT_EQ(byPosition.find("on_top_of = \"plate\""), std::string::npos);
  const SceneConfig c = parseScene(byPosition, "tiny.toml", ".");
  EXPECT_EQ(c.protocol.bodyRecords->stage, byName.protocol.bodyRecords->stage);
  EXPECT_EQ(c.protocol.bodyRecords->driven, byName.protocol.bodyRecords->driven);
  EXPECT_EQ(std::get<DepositStage>(c.protocol.stages[2]).onTopOfDriven, 0);
  // Written back, a reference to an element with a name is by its name.
  EXPECT_EQ(writeScene(c), writeScene(byName));
  // Without names, the references are positions again.
  const std::string unnamed = tinySceneWith({{"stage = \"pull\"", "stage = 5"},
                                             {"body = \"plate\"", "body = 0"},
                                             {"on_top_of = \"plate\"", "on_top_of = 0"},
                                             {"body_name = \"plate\"\n", ""}});
  const std::string written = writeScene(parseScene(unnamed, "tiny.toml", "."));
  EXPECT_NE(written.find("\nbody = 0 "), std::string::npos);
  EXPECT_NE(written.find("\non_top_of = 0 "), std::string::npos);
}

TEST(SceneNames, ADuplicateNameIsAnErrorNamingBoth) {
  const std::string stages = tinySceneWith({{"name = \"relax\"", "name = \"pull\""}});
  std::string message = errorOfTiny(stages);
  EXPECT_NE(message.find(lineOf(stages, "name = \"pull\"\nkind = \"drive\"") +
                         "8: key 'stage[5].name' = \"pull\" names a second stage: 'stage[4].name' at " +
                         lineOf(stages, "name = \"pull\"\nkind = \"hold\"") + "8 has that name already"),
            std::string::npos)
      << message;

  // A [[driven]] body and a placed one share the names of driven bodies.
  const std::string bodies =
      tinySceneWith({{"\n[[stage]]\nname = \"deposit below plate\"",
                      "\n[[driven]]\nname = \"plate\"\nrectangle = [[0.0, 0.5], [0.01, 0.51]]\n"
                      "\n[[stage]]\nname = \"deposit below plate\""}});
  message = errorOfTiny(bodies);
  EXPECT_NE(
      message.find("key 'stage[1].body_name' = \"plate\" names a second driven body: 'driven[0].name' at " +
                   lineOf(bodies, "name = \"plate\"\nrectangle")),
      std::string::npos)
      << message;

  const std::string deposit =
      "[[deposit]]\nname = \"bed\"\ngrains = 10\nleft = 0.0\nright = 0.1\nbottom = 0.0\n";
  message = errorOf("[scene]\nduration = 0.001\ndt = 1e-6\n" + deposit + deposit);
  EXPECT_NE(message.find("key 'deposit[1].name' = \"bed\" names a second deposit: 'deposit[0].name' at "),
            std::string::npos)
      << message;
  EXPECT_NE(errorOf("[scene]\nduration = 0.001\ndt = 1e-6\n[[deposit]]\nname = \"\"\ngrains = 10\n"
                    "left = 0.0\nright = 0.1\nbottom = 0.0\n")
                .find("key 'deposit[0].name' must not be empty"),
            std::string::npos);
}

TEST(SceneNames, AnUnknownNameIsAnErrorNamingTheChoicesThere) {
  std::string text = tinySceneWith({{"stage = \"pull\"", "stage = \"pul\""}});
  EXPECT_EQ(errorOfTiny(text), lineOf(text, "stage = \"pul\"") +
                                   "9: key 'record[0].stage' = \"pul\" is not the name of a drive stage; the "
                                   "names here are \"pull\"; did you mean 'pull'?");
  // A stage that is not a drive is not among the choices of a body record's stage.
  text = tinySceneWith({{"stage = \"pull\"", "stage = \"relax\""}});
  EXPECT_NE(
      errorOfTiny(text).find("'record[0].stage' = \"relax\" is not the name of a drive stage; the names "
                             "here are \"pull\""),
      std::string::npos);
  text = tinySceneWith({{"[[stage.motion]]\nbody = \"plate\"", "[[stage.motion]]\nbody = \"plat\""}});
  EXPECT_NE(
      errorOfTiny(text).find("key 'stage[5].motion[0].body' = \"plat\" is not the name of a driven body; "
                             "the names here are \"plate\"; did you mean 'plate'?"),
      std::string::npos);
  // Before the plate is placed, no driven body has a name.
  text = tinySceneWith({{"on_top_of = -1", "on_top_of = \"plate\""}});
  EXPECT_NE(
      errorOfTiny(text).find("key 'stage[0].on_top_of' = \"plate\" is not the name of a driven body: no "
                             "driven body has a name here"),
      std::string::npos);
  text =
      tinySceneWith({{"column_width = 0.02                         # the surface's columns (m)\nbody = "
                      "\"plate\"",
                      "column_width = 0.02\nbody = \"lid\""}});
  EXPECT_NE(errorOfTiny(text).find("key 'record[1].body' = \"lid\" is not the name of a body placed by a "
                                   "level_and_place stage; the names here are \"plate\""),
            std::string::npos);
}

}  // namespace
}  // namespace polydem

namespace polydem {
namespace {

// What resume --set may change is the key table's mark, of the scene's own keys, of a
// [[contact]]'s and of a stage's kind: a deposit's settle limit, not its grains.
TEST(SceneKeys, ResumableIsAMarkOfEachKey) {
  const SceneConfig scene = pulloutAsScene(*presetConfig("tiny"));
  ASSERT_TRUE(std::holds_alternative<DepositStage>(scene.protocol.stages[0]));
  EXPECT_TRUE(sceneKeyResumable(scene, "scene.dt"));
  EXPECT_TRUE(sceneKeyResumable(scene, "scene.name"));
  EXPECT_TRUE(sceneKeyResumable(scene, "output.snapshot_period"));
  EXPECT_TRUE(sceneKeyResumable(scene, "analysis.box_side"));
  EXPECT_TRUE(sceneKeyResumable(scene, "contact[0].mu"));
  EXPECT_TRUE(sceneKeyResumable(scene, "stage[0].max_settle_time"));
  EXPECT_TRUE(sceneKeyResumable(scene, "stage[0].allow_unsettled"));
  EXPECT_FALSE(sceneKeyResumable(scene, "stage[0].grains"));
  EXPECT_FALSE(sceneKeyResumable(scene, "scene.gravity"));
  EXPECT_FALSE(sceneKeyResumable(scene, "scene.duration"));
  EXPECT_FALSE(sceneKeyResumable(scene, "stage[99].max_settle_time"));  // no such stage
  EXPECT_FALSE(sceneKeyResumable(scene, "grain[0].density"));
  EXPECT_FALSE(sceneKeyResumable(scene, "nonsense"));
  const std::string listed = sceneResumableKeys();
  for (const char* part :
       {"scene.dt", "output.*", "analysis.*", "contact[N].*", "a deposit stage's max_settle_time"})
    EXPECT_NE(listed.find(part), std::string::npos) << part << " in " << listed;
}

}  // namespace
}  // namespace polydem
