// The page of a figure and its three files. Sizes are those of a journal page, in points
// (1 pt = 1/72 in): one column is kSingleColumnPt (85 mm) wide, a figure of several panels
// or a picture of the bed kDoubleColumnPt (174 mm); no text is smaller than kMinTextPt at
// that size. The PNG is a raster of the same layout at kPngDpi (a column is 1004 px wide),
// the PDF and SVG lie beside it. Each PNG carries polydem's version and commit in a tEXt
// chunk "Software" (withPngText). FigureError is the one error of the figures.
#pragma once

#include <polydem/error.hpp>

#include <filesystem>
#include <string>

namespace polydem {

/// A figure could not be drawn or written; the message names the file.
class FigureError : public RunFailure {
 public:
  using RunFailure::RunFailure;
};

/// `png` (an encoded PNG image) with a tEXt chunk `keyword` = `text` right after its IHDR
/// chunk. FigureError when `png` does not start with a signature and IHDR, or when the
/// keyword is empty, longer than 79 characters, or either holds a NUL.
std::string withPngText(const std::string& png, const std::string& keyword, const std::string& text);

/// One column of a journal page: 85 mm (241 pt; whole points, as PLplot's page is).
inline constexpr int kSingleColumnPt = 241;
/// Two columns, for figures of several panels and pictures of the bed: 174 mm (493 pt).
inline constexpr int kDoubleColumnPt = 493;
/// The resolution of the PNG files: 300 dpi, so that 7 pt text is 29 px high.
inline constexpr double kPngDpi = 300.0;
/// The smallest text of any figure at its size in points.
inline constexpr double kMinTextPt = 7.0;
/// The PNG length (px) of `points` of a figure at kPngDpi, rounded.
int pngPixels(double points);
/// The PDF and SVG files written beside the PNG `png`: the same stem, ".pdf" and ".svg".
std::filesystem::path pdfBeside(const std::filesystem::path& png);
std::filesystem::path svgBeside(const std::filesystem::path& png);

}  // namespace polydem
