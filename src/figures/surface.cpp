// The drawing surface (surface.hpp): one drawing into a PDF, an SVG and a PNG surface, each
// encoded into memory with its metadata, then the three files written, the PNG last. Also
// the page's sizes in pixels and the names of the files beside the PNG.
#include "figures/surface.hpp"

#include "figures/page.hpp"
#include "io/files.hpp"
#include "io/report_html.hpp"  // htmlEscaped: the same five characters as XML
#include "version/version.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <cmath>
#include <cstdio>
#include <exception>

namespace polydem::figures_detail {

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& why) {
  throw FigureError("cannot write figure " + file.string() + ": " + why);
}

void checkSize(double widthPt, double heightPt, const std::filesystem::path& png) {
  constexpr int kMin = 100;
  constexpr int kMax = 16000;
  const int width = pngPixels(widthPt);
  const int height = pngPixels(heightPt);
  if (width < kMin || height < kMin || width > kMax || height > kMax) {
    char size[160];
    std::snprintf(size, sizeof(size), "figure size %.0f x %.0f pt (%d x %d px at %.0f dpi)", widthPt,
                  heightPt, width, height, kPngDpi);
    fail(png,
         std::string(size) + " is outside [" + std::to_string(kMin) + ", " + std::to_string(kMax) + "] px");
  }
}

namespace {

Surface makeSurface(int width, int height, const std::filesystem::path& png) {
  Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    fail(png, std::string("cairo surface: ") + cairo_status_to_string(cairo_surface_status(surface.get())));
  }
  return surface;
}

cairo_status_t appendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

/// Encodes the surface as PNG in memory, with polydem's version and commit in a tEXt
/// chunk "Software" (the specification's keyword for the program that made the image).
std::string encodePng(cairo_surface_t* surface, const std::filesystem::path& png) {
  cairo_surface_flush(surface);
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    fail(png, std::string("drawing: ") + cairo_status_to_string(cairo_surface_status(surface)));
  }
  std::string bytes;
  const cairo_status_t status = cairo_surface_write_to_png_stream(surface, appendToString, &bytes);
  if (status != CAIRO_STATUS_SUCCESS) {
    fail(png, std::string("PNG encoding: ") + cairo_status_to_string(status));
  }
  try {
    return withPngText(bytes, "Software", polydemProvenance());
  } catch (const std::exception& e) {
    fail(png, e.what());
  }
}

/// `svg` with <title> and <desc> as the first children of its root element (SVG 1.1,
/// section 5.4), which viewers show and search, and which a test can read.
std::string withSvgText(const std::string& svg, const std::string& title, const std::string& description,
                        const std::filesystem::path& file) {
  const std::size_t root = svg.find("<svg");
  const std::size_t end = root == std::string::npos ? root : svg.find('>', root);
  if (end == std::string::npos) fail(file, "Cairo's SVG has no <svg> element");
  return svg.substr(0, end + 1) + "\n<title>" + htmlEscaped(title) + "</title>\n<desc>" +
         htmlEscaped(description) + "</desc>" + svg.substr(end + 1);
}

/// Writes one file of the figure `png`; a failure names the figure and the file.
void writeOrFail(const std::filesystem::path& png, const std::filesystem::path& file,
                 const std::string& bytes) {
  try {
    writeFileAtomically(file, bytes);
  } catch (const std::exception& e) {
    fail(png, e.what());
  }
}

}  // namespace

void renderFigure(const std::filesystem::path& png, double widthPt, double heightPt, const FigureText& text,
                  const std::function<void(cairo_t*)>& draw) {
  checkSize(widthPt, heightPt, png);
  auto paint = [&](cairo_surface_t* surface, double scale, const std::filesystem::path& file) {
    Context context(cairo_create(surface));
    cairo_t* cr = context.get();
    cairo_scale(cr, scale, scale);
    cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
    cairo_paint(cr);
    draw(cr);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS) {
      fail(file, std::string("drawing: ") + cairo_status_to_string(cairo_status(cr)));
    }
  };
  auto finishVector = [&](cairo_surface_t* surface, const std::filesystem::path& file) {
    cairo_surface_finish(surface);
    if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
      fail(file, std::string("encoding: ") + cairo_status_to_string(cairo_surface_status(surface)));
    }
  };

  const std::filesystem::path pdf = pdfBeside(png);
  std::string pdfBytes;
  {
    Surface surface(cairo_pdf_surface_create_for_stream(appendToString, &pdfBytes, widthPt, heightPt));
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_TITLE, text.title.c_str());
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_CREATOR, polydemProvenance().c_str());
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_SUBJECT, text.description.c_str());
    paint(surface.get(), 1.0, pdf);
    finishVector(surface.get(), pdf);
  }
  const std::filesystem::path svg = svgBeside(png);
  std::string svgBytes;
  {
    Surface surface(cairo_svg_surface_create_for_stream(appendToString, &svgBytes, widthPt, heightPt));
    cairo_svg_surface_set_document_unit(surface.get(), CAIRO_SVG_UNIT_PT);
    paint(surface.get(), 1.0, svg);
    finishVector(surface.get(), svg);
  }
  Surface image = makeSurface(pngPixels(widthPt), pngPixels(heightPt), png);
  paint(image.get(), kPngDpi / 72.0, png);
  const std::string pngBytes = encodePng(image.get(), png);
  writeOrFail(png, pdf, pdfBytes);
  writeOrFail(png, svg, withSvgText(svgBytes, text.title, text.description, svg));
  writeOrFail(png, png, pngBytes);
}

void setColour(cairo_t* cr, Rgb c, double alpha) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

}  // namespace polydem::figures_detail

namespace polydem {

int pngPixels(double points) { return static_cast<int>(std::lround(points * kPngDpi / 72.0)); }

std::filesystem::path pdfBeside(const std::filesystem::path& png) {
  return std::filesystem::path(png).replace_extension(".pdf");
}
std::filesystem::path svgBeside(const std::filesystem::path& png) {
  return std::filesystem::path(png).replace_extension(".svg");
}

}  // namespace polydem
