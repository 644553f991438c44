// Colours: Rgb, and the colour maps of grain pictures as functions of a value over a range
// (viridis-like for porosity, blue-white-red for rotation, the paper's blue-green-yellow for
// v_y). The colour bar that shows a map is drawn with the grain picture; the line colours
// are the line plot's palette.
#pragma once

namespace polydem {

/// A colour, each channel in [0, 1].
struct Rgb {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;
};

enum class ColourMap {
  Sequential,  ///< viridis-like, dark purple (min) -> yellow (max); for porosity
  Diverging,   ///< blue (min) -> white (centre) -> red (max); for rotation
  CoMoving,    ///< blue (min) -> green (centre) -> yellow (max): the paper's key for v_y,
               ///< green moving with the plate, yellow faster, blue slower or downward
};

/// The colour of `value` in `map` over [valueMin, valueMax]; values outside are clamped.
/// Diverging: [valueMin, centre] maps to blue..white and [centre, valueMax] to white..red,
/// so the centre value (e.g. zero rotation) is white. CoMoving likewise with blue..green
/// and green..yellow, so the centre (v_plate) is green.
Rgb colourOf(ColourMap map, double value, double valueMin, double valueMax, double centre);

}  // namespace polydem
