// The layout of grain pictures (internal to src/figures): the margins around the axes box
// and the colour bar's place, shared by the frames that put the world on the page
// (grainFrame, grainPanelFrames) and by the drawing, which places the title and the segment
// key in them.
#pragma once

namespace polydem::figures_detail {

// Margins (pt): the y axis' labels on the left, the colour bar and its label on the
// right, the title above, the x axis' labels (and the segment key) below.
inline constexpr double kMarginLeft = 40.0;
inline constexpr double kMarginRight = 62.0;
inline constexpr double kMarginRightNoBar = 12.0;
inline constexpr double kMarginTop = 20.0;
inline constexpr double kMarginBottom = 30.0;
inline constexpr double kKeyRow = 14.0;
inline constexpr double kMinPlotHeight = 90.0;
inline constexpr double kBarGap = 10.0;
inline constexpr double kBarWidth = 9.0;

}  // namespace polydem::figures_detail
