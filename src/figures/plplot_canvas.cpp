// PLplot as a canvas (plplot_canvas.hpp): the one lock, the check that the extcairo device
// is installed (once, by its name among PLplot's devices), and a stream set up on a page in
// points, as our Cairo context is.
#include "figures/plplot_canvas.hpp"

#include "figures/surface.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

namespace polydem::figures_detail {
namespace {

std::mutex& plplotMutex() {
  static std::mutex mutex;
  return mutex;
}

bool extcairoAvailable() {
  static const bool available = [] {
    constexpr int kMaxDevices = 128;
    std::array<const char*, kMaxDevices> menu{};
    std::array<const char*, kMaxDevices> names{};
    int count = kMaxDevices;
    const char** menuPtr = menu.data();
    const char** namesPtr = names.data();
    plgDevs(&menuPtr, &namesPtr, &count);
    for (int i = 0; i < count && i < kMaxDevices; ++i) {
      if (names[static_cast<std::size_t>(i)] != nullptr &&
          std::string_view(names[static_cast<std::size_t>(i)]) == "extcairo") {
        return true;
      }
    }
    return false;
  }();
  return available;
}

PLINT channel(double v) { return static_cast<PLINT>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); }

}  // namespace

PlplotCanvas::PlplotCanvas(cairo_t* cr, int widthPt, int heightPt, PLINT colours,
                           const std::filesystem::path& png)
    : lock_(plplotMutex()), cr_(cr) {
  if (!extcairoAvailable()) {
    fail(png,
         "PLplot's extcairo device was not found (install plplot-driver-cairo, or point "
         "PLPLOT_DRV_DIR at the folder holding cairo.so)");
  }
  // extcairo multiplies its own y flip into the context's matrix and leaves it there.
  cairo_save(cr_);
  plgstrm(&previousStream_);
  PLINT stream = 0;
  plmkstrm(&stream);
  plsdev("extcairo");
  // The cairo driver's page is in device units of 1/72 in: points, as our context is.
  plspage(0.0, 0.0, widthPt, heightPt, 0, 0);
  plscolbg(255, 255, 255);
  plscmap0n(std::max<PLINT>(16, colours));
  plinit();
  pl_cmd(PLESC_DEVINIT, cr_);
  plscol0(kPlWhite, 255, 255, 255);
  plscol0(kPlBlack, 0, 0, 0);
  plscol0(kPlGrid, 215, 215, 215);
  pladv(0);
}

void PlplotCanvas::end() {
  if (!ended_) {
    plend1();
    plsstrm(previousStream_);
    cairo_restore(cr_);
    ended_ = true;
  }
}

void setPlColour(PLINT index, Rgb c, double alpha) {
  plscol0a(index, channel(c.r), channel(c.g), channel(c.b), alpha);
}

}  // namespace polydem::figures_detail
