// The figures layer: line plots, grain pictures and force-direction roses for publication,
// each written as PNG and, beside it, as PDF and SVG (same stem). Plain data in, three files
// out: it never sees the World or the run directory. Callers include this header, which
// gathers the public ones. Cairo draws; PLplot (extcairo device, into our own Cairo context)
// draws the lines and fills of plots with axes.
// Text markup in titles, labels and legend entries: "_{...}" is a subscript, "^{...}" a
// superscript, everything else is literal UTF-8 (Greek letters as they are: "Δh (mm)",
// "μ_{eff}"); a "_" or "^" without a brace stays as it is.
// Rejected: gnuplot or matplotlib as child processes, because a figure would then depend on
// a program found at run time.
#pragma once

#include "figures/colour_map.hpp"
#include "figures/grain_picture.hpp"
#include "figures/line_plot.hpp"
#include "figures/page.hpp"
#include "figures/rose_plot.hpp"
