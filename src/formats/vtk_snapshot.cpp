#include "formats/vtk_snapshot.hpp"

#include "formats/record_columns.hpp"
#include "io/files.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdint>
#include <new>
#include <string_view>
#include <system_error>

namespace polydem {
namespace {

/// Significant digits of every floating-point value: positions to 1e-9 m on a metre-sized
/// box, far below any overlap that matters for a picture.
constexpr int kDigits = 9;

// The appended section holds the arrays' bytes as they lie in memory, and the files say
// byte_order="LittleEndian".
static_assert(std::endian::native == std::endian::little, "binary VTK output assumes a little-endian host");

/// Bytes of uncompressed data per zlib block: VTK's own writers' default.
constexpr std::size_t kBlockBytes = std::size_t{1} << 15;
/// zlib's fastest level: doubles hardly compress at any level. On a 12000-grain bed's
/// grains file (4.5 MB of arrays) level 1 gave 2.43 MB in 87 ms, level 6 (zlib's
/// default) 2.41 MB in 218 ms, level 9 2.41 MB in 1.5 s.
constexpr int kZlibLevel = Z_BEST_SPEED;

/// `size` bytes at `data` appended to `out` as one compressed array of VTK's appended
/// section (VTK XML file format, "Compressed data", header_type UInt64): the header
///   [nblocks][blocksize][lastblocksize][compressed size of block 0]...[of block nblocks-1]
/// as UInt64 little-endian words, then the zlib streams of the blocks one after another.
/// Every block holds blocksize bytes of data but the last, which holds lastblocksize
/// (0 when the last block is full); no data is no block.
void appendCompressed(std::string& out, const unsigned char* data, std::size_t size) {
  const std::size_t blocks = (size + kBlockBytes - 1) / kBlockBytes;
  std::vector<std::uint64_t> header{blocks, kBlockBytes, size % kBlockBytes};
  std::string streams;
  std::vector<unsigned char> buffer(compressBound(static_cast<uLong>(std::min(size, kBlockBytes))));
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t from = b * kBlockBytes;
    const std::size_t bytes = std::min(kBlockBytes, size - from);
    uLongf compressed = static_cast<uLongf>(buffer.size());
    const int status =
        compress2(buffer.data(), &compressed, data + from, static_cast<uLong>(bytes), kZlibLevel);
    if (status != Z_OK) throw std::bad_alloc();  // the buffer holds compressBound bytes: only memory fails
    header.push_back(compressed);
    streams.append(reinterpret_cast<const char*>(buffer.data()), compressed);
  }
  out.append(reinterpret_cast<const char*>(header.data()), header.size() * sizeof(std::uint64_t));
  out += streams;
}

/// A VTK XML file built in one string: the XML and, in binary, the appended section
/// that the arrays' offsets point into.
class XmlText {
 public:
  explicit XmlText(VtkFormat format = VtkFormat::Ascii) : format_(format) {}

  void raw(std::string_view text) { text_ += text; }
  void number(double value) {
    char buffer[32];
    const auto result =
        std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::general, kDigits);
    text_.append(buffer, static_cast<std::size_t>(result.ptr - buffer));
  }
  template <class Integer>
  void integer(Integer value) {
    char buffer[24];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    text_.append(buffer, static_cast<std::size_t>(result.ptr - buffer));
  }
  bool binary() const { return format_ == VtkFormat::Binary; }

  /// The opening of a DataArray: in ASCII its data follows as text up to endArray();
  /// in binary `values` go to the appended section and the element closes at once.
  template <class T>
  void beginArray(const char* type, const char* name, int components, const std::vector<T>& values) {
    raw("        <DataArray type=\"");
    raw(type);
    raw("\" Name=\"");
    raw(name);
    raw("\" NumberOfComponents=\"");
    integer(components);
    if (!binary()) {
      raw("\" format=\"ascii\">\n");
      return;
    }
    raw("\" format=\"appended\" offset=\"");
    integer(appended_.size());
    raw("\"/>\n");
    appendCompressed(appended_, reinterpret_cast<const unsigned char*>(values.data()),
                     values.size() * sizeof(T));
  }
  void endArray() {
    if (!binary()) raw("        </DataArray>\n");
  }
  /// A one-component array; in ASCII one value per line.
  template <class T, class Write>
  void array(const char* type, const char* name, const std::vector<T>& values, Write write) {
    beginArray(type, name, 1, values);
    if (!binary()) {
      for (const T& value : values) {
        write(*this, value);
        raw("\n");
      }
    }
    endArray();
  }
  void doubles(const char* name, const std::vector<double>& values) {
    array("Float64", name, values, [](XmlText& out, double v) { out.number(v); });
  }
  /// A 3-component Float64 array with z = 0; in ASCII one tuple per line.
  void vectors(const char* name, const std::vector<Vec2>& values) {
    if (binary()) {
      std::vector<double> xyz;
      xyz.reserve(3 * values.size());
      for (const Vec2& v : values) xyz.insert(xyz.end(), {v.x, v.y, 0.0});
      beginArray("Float64", name, 3, xyz);
      return;
    }
    beginArray("Float64", name, 3, std::vector<double>{});
    for (const Vec2& v : values) {
      number(v.x);
      raw(" ");
      number(v.y);
      raw(" 0\n");
    }
    endArray();
  }
  template <class Integer>
  void integers(const char* type, const char* name, const std::vector<Integer>& values) {
    array(type, name, values, [](XmlText& out, Integer v) { out.integer(v); });
  }

  /// The file: the XML text, and in binary the appended section after it.
  std::string finish() {
    if (binary()) {
      raw("  <AppendedData encoding=\"raw\">\n   _");
      text_ += appended_;
      raw("\n  </AppendedData>\n");
    }
    raw("</VTKFile>\n");
    return std::move(text_);
  }
  std::string& text() { return text_; }

 private:
  VtkFormat format_;
  std::string text_;
  std::string appended_;  ///< binary: the compressed arrays, in the order of their elements
};

void beginPolyData(XmlText& out, std::size_t points, std::size_t lines, std::size_t polys) {
  out.raw("<?xml version=\"1.0\"?>\n");
  // Binary needs file version 1.0: 0.1 has no header_type and so 32-bit block headers.
  out.raw(out.binary() ? "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
                         "header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n"
                       : "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
  out.raw("  <PolyData>\n");
  out.raw("    <Piece NumberOfPoints=\"");
  out.integer(points);
  out.raw("\" NumberOfVerts=\"0\" NumberOfLines=\"");
  out.integer(lines);
  out.raw("\" NumberOfStrips=\"0\" NumberOfPolys=\"");
  out.integer(polys);
  out.raw("\">\n");
}

std::string endPolyData(XmlText& out) {
  out.raw("    </Piece>\n");
  out.raw("  </PolyData>\n");
  return out.finish();
}

void writePoints(XmlText& out, const std::vector<Vec2>& points) {
  out.raw("      <Points>\n");
  out.vectors("Points", points);
  out.raw("      </Points>\n");
}

/// <Polys> or <Lines>: cell i has the points [offsets[i-1], offsets[i]) in order.
void writeCells(XmlText& out, const char* section, const std::vector<std::int64_t>& offsets) {
  out.raw("      <");
  out.raw(section);
  out.raw(">\n");
  if (out.binary()) {
    std::vector<std::int64_t> connectivity(static_cast<std::size_t>(offsets.empty() ? 0 : offsets.back()));
    for (std::size_t i = 0; i < connectivity.size(); ++i) connectivity[i] = static_cast<std::int64_t>(i);
    out.beginArray("Int64", "connectivity", 1, connectivity);
  } else {
    out.beginArray("Int64", "connectivity", 1, std::vector<std::int64_t>{});
    std::int64_t point = 0;
    for (std::int64_t end : offsets) {
      for (; point < end; ++point) {
        out.integer(point);
        out.raw(point + 1 < end ? " " : "\n");
      }
    }
  }
  out.endArray();
  out.integers("Int64", "offsets", offsets);
  out.raw("      </");
  out.raw(section);
  out.raw(">\n");
}

/// The VTK type's name of a column, and its values as that type.
template <class T>
std::vector<T> integersAs(const std::vector<std::int64_t>& values) {
  std::vector<T> converted(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) converted[i] = static_cast<T>(values[i]);
  return converted;
}

/// One column as a DataArray: its VTK name and type (a table's type where VTK has no
/// other); Text has no VTK array and is left out.
void writeCellArray(XmlText& out, const ColumnValues& column) {
  const char* name = column.vtkName.c_str();
  switch (column.vtkType) {
    case ColumnType::Float64:
      out.doubles(name, column.numbers);
      break;
    case ColumnType::Vector:
      out.vectors(name, column.vectors);
      break;
    case ColumnType::Int64:
      out.integers("Int64", name, column.integers);
      break;
    case ColumnType::Int32:
      out.integers("Int32", name, integersAs<std::int32_t>(column.integers));
      break;
    case ColumnType::UInt32:
      out.integers("UInt32", name, integersAs<std::uint32_t>(column.integers));
      break;
    case ColumnType::Text:
      break;
  }
}

void escapeXml(XmlText& out, const std::string& text) {
  for (char c : text) {
    switch (c) {
      case '&':
        out.raw("&amp;");
        break;
      case '<':
        out.raw("&lt;");
        break;
      case '>':
        out.raw("&gt;");
        break;
      case '"':
        out.raw("&quot;");
        break;
      case '\'':
        out.raw("&apos;");
        break;
      default:
        out.raw(std::string_view(&c, 1));
    }
  }
}

}  // namespace

std::string polyDataVtp(const VtkPolyData& data, VtkFormat format) {
  const std::size_t cells = data.offsets.size();
  XmlText out(format);
  // ASCII: about 32 bytes per point and 25 per cell and array.
  out.text().reserve(format == VtkFormat::Ascii
                         ? 32 * data.points.size() + 25 * cells * (data.cells.size() + 2) + 2048
                         : 4096);
  beginPolyData(out, data.points.size(), data.lines ? cells : 0, data.lines ? 0 : cells);
  writePoints(out, data.points);
  out.raw("      <CellData Scalars=\"");
  out.raw(data.scalars);
  out.raw("\" Vectors=\"");
  out.raw(data.vectors);
  out.raw("\">\n");
  for (const ColumnValues& column : data.cells)
    if (column.in(kVtkColumn)) writeCellArray(out, column);
  out.raw("      </CellData>\n");
  writeCells(out, data.lines ? "Lines" : "Polys", data.offsets);
  return endPolyData(out);
}

std::string grainsVtp(const World& world, const RotationReference* reference, VtkFormat format) {
  const std::vector<SnapshotBody> bodies = snapshotBodies(world, reference);
  VtkPolyData data;
  data.offsets.reserve(bodies.size());
  for (const SnapshotBody& body : bodies) {
    const ConvexPolygon shape = world.worldShape(body.state.tag);
    data.points.insert(data.points.end(), shape.vertices.begin(), shape.vertices.end());
    data.offsets.push_back(static_cast<std::int64_t>(data.points.size()));
  }
  data.scalars = "contact_count";
  data.vectors = "velocity";
  data.cells = columnValues(columnsOf<SnapshotBody>(), bodies);
  return polyDataVtp(data, format);
}

std::string contactsVtp(const World& world, VtkFormat format) {
  const std::vector<ContactRecord> contacts = world.contacts();
  VtkPolyData data;
  data.lines = true;
  data.points.reserve(3 * contacts.size());
  data.offsets.reserve(contacts.size());
  for (const ContactRecord& contact : contacts) {
    const BodyState a = world.body(contact.tagA);
    const BodyState b = world.body(contact.tagB);
    if (a.motion == Motion::Dynamic) data.points.push_back(a.position);
    data.points.push_back(contact.point);
    if (b.motion == Motion::Dynamic) data.points.push_back(b.position);
    data.offsets.push_back(static_cast<std::int64_t>(data.points.size()));
  }
  data.scalars = "normal_force";
  data.vectors = "normal";
  data.cells = columnValues(columnsOf<ContactRecord>(), contacts);
  return polyDataVtp(data, format);
}

std::string pvdCollection(const std::vector<std::pair<double, std::string>>& entries) {
  XmlText out;
  out.raw("<?xml version=\"1.0\"?>\n");
  out.raw("<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
  out.raw("  <Collection>\n");
  for (const auto& [time, file] : entries) {
    out.raw("    <DataSet timestep=\"");
    // Shortest text that reads back as the same double: times never collide by rounding.
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), time);
    out.raw(std::string_view(buffer, static_cast<std::size_t>(result.ptr - buffer)));
    out.raw("\" group=\"\" part=\"0\" file=\"");
    escapeXml(out, file);
    out.raw("\"/>\n");
  }
  out.raw("  </Collection>\n");
  out.raw("</VTKFile>\n");
  return std::move(out.text());
}

void writeGrainsVtp(const World& world, const std::filesystem::path& path, const RotationReference* reference,
                    VtkFormat format) {
  writeFileAtomically(path, grainsVtp(world, reference, format));
}

void writeContactsVtp(const World& world, const std::filesystem::path& path, VtkFormat format) {
  writeFileAtomically(path, contactsVtp(world, format));
}

void writePvd(const std::filesystem::path& path, const std::vector<std::pair<double, std::string>>& entries) {
  writeFileAtomically(path, pvdCollection(entries));
}

}  // namespace polydem
