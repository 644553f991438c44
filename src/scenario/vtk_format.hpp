// How the ParaView snapshot files (formats/vtk_snapshot) are encoded: a setting of the
// pullout's [output] and of a scene's [output] alike (output.vtk_format).
//
// Binary is VTK XML with every array in one appended section, raw bytes compressed by
// zlib block by block, as VTK's own writers do by default: read bit for bit, and about
// half the text's size (a 12000-grain bed: grains 4.6 MB of text, 2.4 MB binary;
// contacts 3.4 MB and 1.5 MB). ASCII stays for reading and diffing the files by eye.
#pragma once

namespace polydem {

enum class VtkFormat {
  Binary,  ///< appended raw data, zlib-compressed (header_type UInt64)
  Ascii,   ///< inline text, 9 significant digits
};

}  // namespace polydem
