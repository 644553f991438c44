#include "world_arrays.hpp"

#include "io/files.hpp"
#include "world/byte_stream.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace py = pybind11;

namespace polydem::python {
namespace {

/// One row of World.contacts(): the fields of ContactRecord, vectors split in x and y
/// (a flat dtype reads the same in numpy and in pandas).
struct ContactRow {
  std::uint32_t a;
  std::uint32_t b;
  double area;
  double point_x;
  double point_y;
  double normal_x;
  double normal_y;
  double normal_force;
  double tangential_force;
  double tangential_spring;
};

std::vector<std::uint32_t> tagOrder(const World& world) {
  std::vector<std::uint32_t> tags = world.tags();
  std::sort(tags.begin(), tags.end());
  return tags;
}

/// An N x 2 array of one vector of every body, in tag order.
template <class Field>
py::array_t<double> vectors(const World& world, Field field) {
  const std::vector<std::uint32_t> tags = tagOrder(world);
  py::array_t<double> out({static_cast<py::ssize_t>(tags.size()), py::ssize_t{2}});
  auto view = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < tags.size(); ++i) {
    const Vec2 v = field(world.body(tags[i]));
    view(i, 0) = v.x;
    view(i, 1) = v.y;
  }
  return out;
}

/// An array of one number of every body, in tag order.
template <class Field>
py::array_t<double> scalars(const World& world, Field field) {
  const std::vector<std::uint32_t> tags = tagOrder(world);
  py::array_t<double> out(static_cast<py::ssize_t>(tags.size()));
  auto view = out.mutable_unchecked<1>();
  for (std::size_t i = 0; i < tags.size(); ++i) view(i) = field(world.body(tags[i]));
  return out;
}

py::array contactsOf(const World& world) {
  const std::vector<ContactRecord> contacts = world.contacts();
  py::array_t<ContactRow> out(static_cast<py::ssize_t>(contacts.size()));
  auto view = out.mutable_unchecked<1>();
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const ContactRecord& c = contacts[i];
    view(i) = ContactRow{c.tagA,     c.tagB,     c.area,        c.point.x,         c.point.y,
                         c.normal.x, c.normal.y, c.normalForce, c.tangentialForce, c.tangentialSpring};
  }
  return out;
}

py::list polygonsOf(const World& world) {
  py::list out;
  for (const std::uint32_t tag : tagOrder(world)) {
    const ConvexPolygon shape = world.worldShape(tag);
    py::array_t<double> corners({static_cast<py::ssize_t>(shape.vertices.size()), py::ssize_t{2}});
    auto view = corners.mutable_unchecked<2>();
    for (std::size_t k = 0; k < shape.vertices.size(); ++k) {
      view(k, 0) = shape.vertices[k].x;
      view(k, 1) = shape.vertices[k].y;
    }
    out.append(corners);
  }
  return out;
}

py::array_t<std::uint8_t> motionsOf(const World& world) {
  const std::vector<std::uint32_t> tags = tagOrder(world);
  py::array_t<std::uint8_t> out(static_cast<py::ssize_t>(tags.size()));
  auto view = out.mutable_unchecked<1>();
  for (std::size_t i = 0; i < tags.size(); ++i)
    view(i) = static_cast<std::uint8_t>(world.body(tags[i]).motion);
  return out;
}

py::dict energyOf(const World& world) {
  const EnergyBalance e = world.energyBalance();
  py::dict out;
  out["ledger"] = world.energyLedgerEnabled();
  out["kinetic"] = world.kineticEnergy();
  out["kinetic_translational"] = e.kineticTranslational;
  out["kinetic_rotational"] = e.kineticRotational;
  out["elastic_stored"] = e.elasticStored;
  out["work_gravity"] = e.workGravity;
  out["work_driven"] = e.workDriven;
  out["dissipated_damping"] = e.dissipatedDamping;
  out["dissipated_friction"] = e.dissipatedFriction;
  out["elastic_unreturned"] = e.elasticUnreturned;
  out["initial"] = e.initial;
  out["total"] = e.total();
  out["balance"] = e.balance();
  return out;
}

World loadWorld(const std::string& path) {
  const std::vector<char> bytes = readFile(path);
  try {
    return World::deserialize(bytes.data(), bytes.size(), 1);
  } catch (const FormatError& e) {
    throw FileError(path + ": " + e.what());
  }
}

}  // namespace

void bindWorld(py::module_& module) {
  PYBIND11_NUMPY_DTYPE(ContactRow, a, b, area, point_x, point_y, normal_x, normal_y, normal_force,
                       tangential_force, tangential_spring);
  py::class_<World>(module, "World",
                    "A world's bodies, read only: every array is in tag order (grains, then walls, then "
                    "driven bodies, as the scene numbers them).")
      .def_property_readonly("time", &World::time, "simulated time (s)")
      .def_property_readonly("step", &World::stepCount, "steps taken")
      .def_property_readonly(
          "tags", [](const World& w) { return py::array(py::cast(tagOrder(w))); }, "the bodies' tags")
      .def_property_readonly(
          "positions",
          [](const World& w) { return vectors(w, [](const BodyState& b) { return b.position; }); },
          "centres of mass (m), N x 2")
      .def_property_readonly(
          "angles", [](const World& w) { return scalars(w, [](const BodyState& b) { return b.angle; }); },
          "cumulative rotation (rad), never wrapped")
      .def_property_readonly(
          "velocities",
          [](const World& w) { return vectors(w, [](const BodyState& b) { return b.velocity; }); },
          "m/s, N x 2")
      .def_property_readonly(
          "angular_velocities",
          [](const World& w) { return scalars(w, [](const BodyState& b) { return b.angularVelocity; }); },
          "rad/s")
      .def_property_readonly(
          "forces", [](const World& w) { return vectors(w, [](const BodyState& b) { return b.force; }); },
          "N, N x 2: contacts (and gravity on dynamic bodies) of the last step")
      .def_property_readonly(
          "torques", [](const World& w) { return scalars(w, [](const BodyState& b) { return b.torque; }); },
          "N m")
      .def_property_readonly(
          "masses", [](const World& w) { return scalars(w, [](const BodyState& b) { return b.mass; }); },
          "kg (inf for walls and driven bodies)")
      .def_property_readonly("motions", &motionsOf, "0 dynamic, 1 fixed (walls), 2 driven")
      .def_property_readonly("polygons", &polygonsOf, "each body's corners in world coordinates (K x 2 each)")
      .def("contacts", &contactsOf,
           "Contacts with positive overlap, a structured array: a, b (tags, a < b), area (m^2), point_x, "
           "point_y (overlap centroid, m), normal_x, normal_y (unit, a to b), normal_force, "
           "tangential_force, tangential_spring (N).")
      .def("energy", &energyOf,
           "Kinetic energy and the energy ledger (J per unit depth; zero where it is off).")
      .def_property_readonly("grain_count", &World::grainCount, "dynamic bodies")
      .def_property_readonly("contact_count", &World::contactCount, "touching pairs")
      .def_property_readonly("candidate_pair_count", &World::candidatePairCount,
                             "pairs of the candidate list")
      .def_property_readonly("candidate_list_builds", &World::candidateListBuilds,
                             "builds of the candidate list so far")
      .def("state_hash", &World::stateHash, "FNV-1a over the whole dynamic state and contact history");
  module.def("load_world", &loadWorld, py::arg("path"), "The world of a state file (snapshots/state-*.pdw).");
}

}  // namespace polydem::python
