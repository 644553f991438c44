// Snapshots of a World for ParaView: VTK XML PolyData (.vtp) and the .pvd series index.
//
// Two files per snapshot, because a .vtp piece has one CellData set for all its cells:
//   grains    every body (grains, walls, the plate) as one polygon of its world corners,
//             with the cell data of columnsOf<SnapshotBody>() that VTK writes (velocity,
//             angular_velocity, angle, rotation, contact_count, tag, motion;
//             formats/record_columns.cpp says what each is)
//   contacts  the contact network, one polyline per contact with positive overlap:
//             centre of A -> contact point -> centre of B, with the cell data of
//             columnsOf<ContactRecord>() (normal_force, tangential_force, normal, area
//             and both tags). The end at a wall or the plate is the contact point itself
//             (a two-point line): their centroids lie far from the contact, and lines
//             drawn to them would fan out across the picture instead of showing a chain.
// Both go through polyDataVtp, which writes any table's columns as cell data in the
// table's order (a Vector column as a 3-component array with z = 0).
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

#include "formats/column_table.hpp"
#include "scenario/rotation_reference.hpp"
#include "scenario/vtk_format.hpp"
#include "world/world.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace polydem {

/// A piece of PolyData: cells of points (polygons or polylines) with cell data.
struct VtkPolyData {
  std::vector<Vec2> points;
  std::vector<std::int64_t> offsets;  ///< cell i has the points [offsets[i-1], offsets[i])
  bool lines = false;                 ///< the cells are polylines (<Lines>), else polygons (<Polys>)
  std::string scalars, vectors;       ///< CellData's active scalars and vectors (array names)
  std::vector<ColumnValues> cells;    ///< one value per cell; the columns VTK writes are written
};

/// The .vtp file of `data` (text, and in binary the appended bytes).
std::string polyDataVtp(const VtkPolyData& data, VtkFormat format = VtkFormat::Binary);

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
