// report.html: one self-contained page per run or sweep (every image and the video are
// embedded as data: URIs, so the page can be mailed or archived alone).
//
// The page checks itself when it loads: a script waits for every image and the video to
// decode and writes what it found into the body's data-report-check attribute
// ("ok images=N video=ok|none", or "failed: ..."), so that a headless browser can tell a
// page that shows everything from one that does not (tests/cli/test_report.sh).
// The video's time/dh readout follows the frame being shown.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace polydem {

/// A table of name-value rows, or of columns (header non-empty).
struct ReportTable {
  std::string title;
  std::vector<std::string> header;  ///< empty: two columns, name and value
  std::vector<std::vector<std::string>> rows;
};

struct ReportImage {
  std::string caption;
  std::string png;            ///< the PNG file's bytes
  bool beforeVideos = false;  ///< shown before the section's videos (e.g. the force curve)
};

/// The pullout animated: an H.264 MP4 and, per frame, its readout line.
struct ReportVideo {
  std::string mp4;
  double framesPerSecond = 4.0;
  std::vector<std::string> frameLabels;  ///< e.g. "t = 0.012 s, dh = 1.20 mm"
};

struct ReportSection {
  std::string title;
  std::vector<std::string> notes;  ///< paragraphs (plain text)
  std::vector<ReportTable> tables;
  std::vector<ReportVideo> videos;
  std::vector<ReportImage> images;
};

/// The page of `sections`, titled `title`, with `provenance` (polydem's version and commit)
/// in its footer. A section shows its notes, tables, the images marked beforeVideos, its
/// videos, then its other images, each group in its order.
std::string reportHtml(const std::string& title, const std::vector<ReportSection>& sections,
                       const std::string& provenance);

/// RFC 4648 base64 of `bytes` (for data: URIs).
std::string base64(const std::string& bytes);
/// `text` with &, <, >, " escaped for HTML.
std::string htmlEscaped(const std::string& text);

}  // namespace polydem
