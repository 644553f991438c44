// SceneConfig back to TOML (io/scene_toml.hpp's writeScene): the resolved scene file of a
// run, run.toml, with every setting and every body written out (corners in the body frame,
// 17 digits) and stages, bodies and records referred to by name where they have one, so
// that `polydem run` of it builds the same scene. The keys are io/scene_keys', the same
// that the reader reads.
#include "io/scene_toml.hpp"

#include "io/key_table.hpp"
#include "io/scene_keys.hpp"

#include <sstream>
#include <variant>

namespace polydem {
namespace {

/// A driven body's motion as readMotion reads it.
std::string motionText(const PiecewiseTable<Vec2>& velocity, const PiecewiseTable<double>& angularVelocity) {
  std::ostringstream out;
  out << "interpolation = \"" << (velocity.linear ? "linear" : "constant") << "\"\n";
  out << "velocity = [";
  for (std::size_t k = 0; k < velocity.times.size(); ++k)
    out << (k ? ", " : "") << "[" << formatTomlDouble(velocity.times[k]) << ", "
        << formatTomlDouble(velocity.values[k].x) << ", " << formatTomlDouble(velocity.values[k].y) << "]";
  out << "]   # [t (s), vx, vy (m/s)]\n";
  out << "omega = [";
  for (std::size_t k = 0; k < angularVelocity.times.size(); ++k)
    out << (k ? ", " : "") << "[" << formatTomlDouble(angularVelocity.times[k]) << ", "
        << formatTomlDouble(angularVelocity.values[k]) << "]";
  out << "]   # [t (s), omega (rad/s)]\n";
  return out.str();
}

/// A reference to element `index` of `names` as a scene file writes it: by its name when
/// it has one, else by its index (a negative index, "none", as it is).
std::string referenceText(const std::vector<std::string>& names, std::int64_t index) {
  const std::string name = index >= 0 ? SceneNames::of(names, static_cast<std::size_t>(index)) : "";
  return name.empty() ? std::to_string(index) : tomlBasicString(name);
}

/// "KEY = \"NAME\"\n" when `name` is given, else nothing.
std::string nameLine(const std::string& key, const std::string& name) {
  return name.empty() ? std::string() : key + " = " + tomlBasicString(name) + "\n";
}

/// The [[stage]] list and the [[record]] tables of a staged scene, referring to stages and
/// bodies by name where they have one.
std::string protocolText(const SceneConfig& c) {
  std::ostringstream out;
  const auto material = [&](std::uint32_t m) {
    return "material = " + tomlBasicString(c.materials[m].name) + "\n";
  };
  const std::vector<std::string>& bodies = c.names.driven;
  std::size_t placed = c.driven.size();
  for (std::size_t k = 0; k < c.protocol.stages.size(); ++k) {
    const ProtocolStage& stage = c.protocol.stages[k];
    out << "\n[[stage]]\n" << nameLine("name", SceneNames::of(c.names.stages, k));
    out << "kind = " << tomlBasicString(stageKindName(stage)) << "\n";
    const KeyTable<ProtocolStage>& keys = stageKeys(stage);
    // Each kind's keys, and what the reader reads by hand: material and body names, motions.
    out << std::visit(
        Overloaded{
            [&](const DepositStage& d) {
              return keys.write(stage, "", {{"on_top_of", referenceText(bodies, d.onTopOfDriven)}}) +
                     material(d.settings.material);
            },
            [&](const LevelAndPlaceStage& l) {
              return keys.write(stage) + material(l.material) +
                     nameLine("body_name", SceneNames::of(bodies, placed++));  // the body it places
            },
            [&](const DriveStage& d) {
              std::ostringstream text;
              text << keys.write(stage);
              for (const DrivenMotion& m : d.motions)
                text << "\n[[stage.motion]]\nbody = " << referenceText(bodies, m.driven) << "\n"
                     << motionText(m.velocity, m.angularVelocity);
              return text.str();
            },
            // A kind whose settings are its keys alone (set_friction, hold).
            [&](const auto&) { return keys.write(stage); },
        },
        stage);
  }
  if (const auto& b = c.protocol.bodyRecords)
    out << "\n[[record]]   # pullout.csv and boxes.csv: the force on one driven body in one drive stage\n"
        << "kind = \"body\"\n"
        << bodyRecordKeys().write(*b, "",
                                  {{"stage", referenceText(c.names.stages, b->stage)},
                                   {"body", referenceText(bodies, b->driven)}});
  if (const auto& b = c.protocol.bedReport)
    out << "\n[[record]]   # the bed report at the end of the deposits\n"
        << "kind = \"bed\"\n"
        << bedRecordKeys().write(*b, "", {{"body", referenceText(bodies, b->driven)}});
  return out.str();
}

std::string point(Vec2 p) {
  // Appended piece by piece: GCC 12 at -O3 takes "[" + std::string, inlined into
  // writeScene, for an overlapping memcpy (a false -Wrestrict, an error with -Werror).
  std::string s = "[";
  s.append(formatTomlDouble(p.x)).append(", ").append(formatTomlDouble(p.y)).append("]");
  return s;
}

std::string points(const std::vector<Vec2>& corners) {
  std::string s = "[";
  for (std::size_t i = 0; i < corners.size(); ++i) s += (i ? ", " : "") + point(corners[i]);
  return s + "]";
}

}  // namespace

std::string writeScene(const SceneConfig& c) {
  std::ostringstream out;
  out << "# polydem scene, fully resolved: `polydem run FILE` runs it again. Every body is written out.\n";
  out << "\n[scene]\n" << sceneKeys().write(c, "scene.");
  out << "\n[output]\n" << sceneKeys().write(c, "output.");
  for (const SceneMaterial& m : c.materials) out << "\n[[material]]\n" << materialKeys().write(m);
  out << "\n[[contact]]   # the default of every pair of materials\n"
      << contactLawKeys().write(c.defaultContact);
  for (const SceneContactPair& p : c.contactPairs) {
    out << "\n[[contact]]\n";
    out << "materials = [" << tomlBasicString(c.materials[p.materialA].name) << ", "
        << tomlBasicString(c.materials[p.materialB].name) << "]\n";
    out << contactLawKeys().write(p.params);
  }
  for (const SceneGrain& g : c.grains) {
    out << "\n[[grain]]\n";
    out << "source = " << tomlBasicString(g.source) << "\n";
    out << "vertices = " << points(g.shape.vertices) << "\n";
    out << "position = " << point(g.position) << "\n";
    out << "angle = " << formatTomlDouble(g.angle) << "\n";
    out << "velocity = " << point(g.velocity) << "\n";
    out << "omega = " << formatTomlDouble(g.angularVelocity) << "\n";
    out << "material = " << tomlBasicString(c.materials[g.material].name) << "\n";
  }
  for (const SceneWall& w : c.walls) {
    out << "\n[[wall]]\n";
    out << "source = " << tomlBasicString(w.source) << "\n";
    out << "vertices = " << points(w.shape.vertices) << "\n";
    out << "material = " << tomlBasicString(c.materials[w.material].name) << "\n";
  }
  for (std::size_t k = 0; k < c.driven.size(); ++k) {
    const SceneDriven& d = c.driven[k];
    out << "\n[[driven]]\n" << nameLine("name", SceneNames::of(c.names.driven, k));
    out << "source = " << tomlBasicString(d.source) << "\n";
    out << "vertices = " << points(d.shape.vertices) << "\n";
    out << motionText(d.velocity, d.angularVelocity);
    out << "material = " << tomlBasicString(c.materials[d.material].name) << "\n";
  }
  for (std::size_t k = 0; k < c.deposits.size(); ++k) {
    const DepositSettings& d = c.deposits[k];
    out << "\n[[deposit]]\n" << nameLine("name", SceneNames::of(c.names.deposits, k));
    out << depositKeys().write(d);
    out << "material = " << tomlBasicString(c.materials[d.material].name) << "\n";
  }
  out << protocolText(c);
  if (c.protocol.bodyRecords)
    out << "\n[analysis]   # how the body records are measured\n" << sceneKeys().write(c, "analysis.");
  return out.str();
}

}  // namespace polydem
