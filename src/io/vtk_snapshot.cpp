#include "io/vtk_snapshot.hpp"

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

std::vector<std::uint32_t> tagsInOrder(const World& world) {
  std::vector<std::uint32_t> tags = world.tags();
  std::sort(tags.begin(), tags.end());
  return tags;
}

int motionCode(Motion motion) {
  switch (motion) {
    case Motion::Dynamic:
      return 0;
    case Motion::Fixed:
      return 1;
    case Motion::Driven:
      return 2;
  }
  return -1;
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

std::string grainsVtp(const World& world, const RotationReference* reference, VtkFormat format) {
  const std::vector<std::uint32_t> tags = tagsInOrder(world);
  const std::size_t bodies = tags.size();

  std::vector<std::int32_t> contactCount(bodies, 0);
  const auto slotOf = [&](std::uint32_t tag) {
    return static_cast<std::size_t>(std::lower_bound(tags.begin(), tags.end(), tag) - tags.begin());
  };
  for (const ContactRecord& contact : world.contacts()) {
    ++contactCount[slotOf(contact.tagA)];
    ++contactCount[slotOf(contact.tagB)];
  }

  std::vector<Vec2> points, velocity;
  std::vector<std::int64_t> offsets;
  std::vector<double> angularVelocity, angle, rotation;
  std::vector<std::uint32_t> tagValues;
  std::vector<std::int32_t> motion;
  velocity.reserve(bodies);
  offsets.reserve(bodies);
  angularVelocity.reserve(bodies);
  angle.reserve(bodies);
  rotation.reserve(bodies);
  motion.reserve(bodies);
  for (std::uint32_t tag : tags) {
    const BodyState state = world.body(tag);
    const ConvexPolygon shape = world.worldShape(tag);
    points.insert(points.end(), shape.vertices.begin(), shape.vertices.end());
    offsets.push_back(static_cast<std::int64_t>(points.size()));
    velocity.push_back(state.velocity);
    angularVelocity.push_back(state.angularVelocity);
    angle.push_back(state.angle);
    rotation.push_back(reference != nullptr ? reference->rotation(tag, state.angle).value_or(0.0)
                                            : state.angle);
    tagValues.push_back(tag);
    motion.push_back(motionCode(state.motion));
  }

  XmlText out(format);
  out.text().reserve(format == VtkFormat::Ascii ? 64 * points.size() + 128 * bodies + 2048 : 4096);
  beginPolyData(out, points.size(), 0, bodies);
  writePoints(out, points);
  out.raw("      <CellData Scalars=\"contact_count\" Vectors=\"velocity\">\n");
  out.vectors("velocity", velocity);
  out.doubles("angular_velocity", angularVelocity);
  out.doubles("angle", angle);
  out.doubles("rotation", rotation);
  out.integers("Int32", "contact_count", contactCount);
  out.integers("UInt32", "tag", tagValues);
  out.integers("Int32", "motion", motion);
  out.raw("      </CellData>\n");
  writeCells(out, "Polys", offsets);
  return endPolyData(out);
}

std::string contactsVtp(const World& world, VtkFormat format) {
  const std::vector<ContactRecord> contacts = world.contacts();
  const std::size_t count = contacts.size();

  std::vector<Vec2> points, normal;
  std::vector<std::int64_t> offsets;
  std::vector<double> normalForce, tangentialForce, area;
  std::vector<std::uint32_t> tagA, tagB;
  points.reserve(3 * count);
  offsets.reserve(count);
  for (const ContactRecord& contact : contacts) {
    const BodyState a = world.body(contact.tagA);
    const BodyState b = world.body(contact.tagB);
    if (a.motion == Motion::Dynamic) points.push_back(a.position);
    points.push_back(contact.point);
    if (b.motion == Motion::Dynamic) points.push_back(b.position);
    offsets.push_back(static_cast<std::int64_t>(points.size()));
    normal.push_back(contact.normal);
    normalForce.push_back(contact.normalForce);
    tangentialForce.push_back(contact.tangentialForce);
    area.push_back(contact.area);
    tagA.push_back(contact.tagA);
    tagB.push_back(contact.tagB);
  }

  XmlText out(format);
  out.text().reserve(format == VtkFormat::Ascii ? 32 * points.size() + 160 * count + 2048 : 4096);
  beginPolyData(out, points.size(), count, 0);
  writePoints(out, points);
  out.raw("      <CellData Scalars=\"normal_force\" Vectors=\"normal\">\n");
  out.doubles("normal_force", normalForce);
  out.doubles("tangential_force", tangentialForce);
  out.vectors("normal", normal);
  out.doubles("area", area);
  out.integers("UInt32", "tag_a", tagA);
  out.integers("UInt32", "tag_b", tagB);
  out.raw("      </CellData>\n");
  writeCells(out, "Lines", offsets);
  return endPolyData(out);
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
