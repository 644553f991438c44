// PLplot as a canvas (internal to src/figures): a stream of PLplot's extcairo device that
// draws the lines and fills of a plot with axes into our own Cairo context and never writes a
// file. PLplot keeps global state: its calls are serialised by a mutex, each figure in its
// own stream (plmkstrm/plend1), so figures may be drawn from several threads. Owns the
// colour-map-0 entries every PLplot figure shares.
#pragma once

#include "figures/colour_map.hpp"

#include <cairo.h>
#include <plplot.h>

#include <filesystem>
#include <mutex>

namespace polydem::figures_detail {

// Colour-map-0 indices of this module's PLplot figures.
inline constexpr PLINT kPlWhite = 0;
inline constexpr PLINT kPlBlack = 1;
inline constexpr PLINT kPlGrid = 2;
inline constexpr PLINT kPlFirstFree = 3;

/// A PLplot stream drawing into `cr` on a page of widthPt x heightPt points from the
/// context's current origin; ends the stream and restores the context on destruction.
/// PLplot draws lines and fills only: every text is Cairo's (drawText), so that one
/// font at exact sizes and the markup serve all figures alike.
class PlplotCanvas {
 public:
  PlplotCanvas(cairo_t* cr, int widthPt, int heightPt, PLINT colours, const std::filesystem::path& png);
  PlplotCanvas(const PlplotCanvas&) = delete;
  PlplotCanvas& operator=(const PlplotCanvas&) = delete;
  ~PlplotCanvas() { end(); }

  /// Ends the PLplot stream (flushing its drawing); the context is as before it.
  void end();

 private:
  std::lock_guard<std::mutex> lock_;
  cairo_t* cr_;
  PLINT previousStream_ = 0;
  bool ended_ = false;
};

void setPlColour(PLINT index, Rgb c, double alpha = 1.0);

}  // namespace polydem::figures_detail
