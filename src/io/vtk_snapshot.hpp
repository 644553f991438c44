// Snapshots of a World for ParaView: VTK XML PolyData (.vtp) and the .pvd series index.
//
// Two files per snapshot, because a .vtp piece has one CellData set for all its cells:
//   grains    every body (grains, walls, the plate) as one polygon of its world corners,
//             with CellData velocity (3 components, z = 0), angular_velocity, angle
//             (the world's integrated angle, never wrapped, placement angle included),
//             rotation (with a RotationReference: angle - angle at the reference, i.e.
//             the turn since the pull started, 0 for bodies the reference does not hold
//             and before the pull; without one: the angle), contact_count, tag and
//             motion (0 dynamic, 1 fixed, 2 driven)
//   contacts  the contact network, one polyline per contact with positive overlap:
//             centre of A -> contact point -> centre of B, with CellData normal_force
//             (F_N), tangential_force (F_T), normal (unit, A to B, z = 0), area and both
//             tags. The end at a wall or the plate is the contact point itself (a
//             two-point line): their centroids lie far from the contact, and lines
//             drawn to them would fan out across the picture instead of showing a chain.
// A .pvd collection lists the files of a series with their times, so ParaView opens the
// series as one time-dependent data set (one .pvd per series: grains.pvd, contacts.pvd).
//
// Two encodings (scenario/vtk_format.hpp, the key output.vtk_format):
//   binary  the default: VTK XML "appended" data, raw, every array compressed with zlib
//           in blocks of 32 KiB as VTK's own writers do (file version 1.0,
//           header_type="UInt64", compressor="vtkZLibDataCompressor"; each array's
//           offset points past the '_' into [nblocks][blocksize][lastblocksize]
//           [compressed sizes...] and the blocks' zlib streams). Doubles are their own
//           8 bytes: what ParaView reads is the World bit for bit.
//   ascii   readable and diffable; numbers with 9 significant digits (locale-independent).
//           About 360 bytes per grain and 170 per contact (a 12000-grain bed: 4.6 MB of
//           grains per snapshot and 3.4 MB of contacts, against 2.4 MB and 1.5 MB binary).
// Bodies are written in tag order in both, so a snapshot does not depend on the storage
// order. Rejected: base64-encoded binary (a third larger, and no reader needs text),
// uncompressed raw data (the connectivity 0, 1, 2, ... and z = 0 compress to nearly
// nothing; the doubles themselves hardly at all) and Float32 (not the World's values).
// Only World's public API is used: tags(), body(tag), worldShape(tag), contacts().
// Every file is written with writeFileAtomically: a reader never sees a partial file.
#pragma once

#include "scenario/rotation_reference.hpp"
#include "scenario/vtk_format.hpp"
#include "world/world.hpp"

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace polydem {

/// The grains file (text, and in binary the appended bytes): every body as a polygon, in tag order;
/// `rotation` measured from `reference` when one is given.
std::string grainsVtp(const World& world, const RotationReference* reference = nullptr,
                      VtkFormat format = VtkFormat::Binary);
/// The contacts file's text: one polyline per contact of world.contacts(), in key order.
std::string contactsVtp(const World& world, VtkFormat format = VtkFormat::Binary);
/// A .pvd collection of (time in s, file name relative to the .pvd's folder), in the given order.
std::string pvdCollection(const std::vector<std::pair<double, std::string>>& entries);

/// grainsVtp(world, reference, format), written atomically to `path`; FileError on failure.
void writeGrainsVtp(const World& world, const std::filesystem::path& path,
                    const RotationReference* reference = nullptr, VtkFormat format = VtkFormat::Binary);
/// contactsVtp(world, format), written atomically to `path`; FileError on failure.
void writeContactsVtp(const World& world, const std::filesystem::path& path,
                      VtkFormat format = VtkFormat::Binary);
/// pvdCollection(entries), written atomically to `path`; FileError on failure.
void writePvd(const std::filesystem::path& path, const std::vector<std::pair<double, std::string>>& entries);

}  // namespace polydem
