// PNG text chunks (withPngText, page.hpp). Neither library here can write one: Cairo's PNG
// writer (cairo_surface_write_to_png*) has no metadata call (cairo_*_surface_set_metadata is
// for PDF only), and PLplot draws into our Cairo surface (extcairo) and never writes the
// file. So the chunk goes into Cairo's encoded bytes, after IHDR, as the PNG specification
// (section 11.3.4) allows a tEXt chunk anywhere between IHDR and IEND.
#include "figures/page.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace polydem {
namespace {

/// CRC-32 of the PNG specification (annex D): polynomial 0xedb88320, reflected, over the
/// chunk type and data.
std::uint32_t pngCrc(std::string_view bytes) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xedb88320U ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xffffffffU;
  for (const char byte : bytes) c = table[(c ^ static_cast<unsigned char>(byte)) & 0xffU] ^ (c >> 8);
  return c ^ 0xffffffffU;
}

void appendBigEndian(std::string& out, std::uint32_t value) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((value >> shift) & 0xffU));
}

}  // namespace

std::string withPngText(const std::string& png, const std::string& keyword, const std::string& text) {
  constexpr std::size_t kSignature = 8;
  constexpr std::size_t kIhdrEnd = kSignature + 4 + 4 + 13 + 4;  // length, type, data, CRC
  if (png.size() < kIhdrEnd || png.compare(kSignature + 4, 4, "IHDR") != 0)
    throw FigureError("not a PNG image (no IHDR chunk after the signature)");
  // Keywords are 1-79 Latin-1 characters; the text is Latin-1 without NUL (our text is ASCII).
  if (keyword.empty() || keyword.size() > 79 || keyword.find('\0') != std::string::npos ||
      text.find('\0') != std::string::npos)
    throw FigureError("PNG tEXt keyword '" + keyword + "' or its text is not allowed");
  const std::string typeAndData = "tEXt" + keyword + std::string(1, '\0') + text;
  std::string chunk;
  appendBigEndian(chunk, static_cast<std::uint32_t>(typeAndData.size() - 4));
  chunk += typeAndData;
  appendBigEndian(chunk, pngCrc(typeAndData));
  std::string out = png.substr(0, kIhdrEnd);
  out += chunk;
  out.append(png, kIhdrEnd, std::string::npos);
  return out;
}

}  // namespace polydem
