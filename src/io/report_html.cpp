#include "io/report_html.hpp"

#include "io/summary_json.hpp"

namespace polydem {
namespace {

constexpr const char* kStyle = R"(
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 2em auto; max-width: 1100px;
       color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { font-size: 1.3em; border-bottom: 1px solid #ccc; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: left; }
th { background: #f0f0f0; }
figure { display: inline-block; margin: 0.5em; vertical-align: top; max-width: min(100%, 520px); }
figure img { max-width: 520px; width: 100%; border: 1px solid #eee; }
figure.wide { max-width: 100%; }
figure.wide img, figure video { max-width: 1050px; }
figcaption { font-size: 0.85em; color: #555; }
.readout { font-family: "DejaVu Sans Mono", monospace; }
footer { margin-top: 3em; font-size: 0.8em; color: #777; }
)";

// Waits for every image and video to decode, then says what it found in
// body[data-report-check]; also drives each video's readout from its frame labels.
constexpr const char* kScript = R"(
function polydemCheck() {
  const images = Array.from(document.images);
  const videos = Array.from(document.querySelectorAll('video'));
  // After the load event every image has loaded or failed (img.decode() would wait for a
  // rendering that a headless browser may never do).
  const imageLoads = images.map(img => Promise.resolve(img.complete && img.naturalWidth > 0 &&
                                                       img.naturalHeight > 0));
  // A video counts once its first frame is decoded (HAVE_CURRENT_DATA), so that whoever
  // reads the check (a test's screenshot) sees the frame, not an empty box.
  const videoLoads = videos.map(v => new Promise(resolve => {
    const done = () => resolve(v.videoWidth > 0 && v.duration > 0);
    if (v.readyState >= 2) done();
    else { v.addEventListener('loadeddata', done); v.addEventListener('error', () => resolve(false)); }
  }));
  Promise.all([Promise.all(imageLoads), Promise.all(videoLoads)]).then(([im, vi]) => {
    const badImages = im.filter(ok => !ok).length, badVideos = vi.filter(ok => !ok).length;
    document.body.dataset.reportCheck = (badImages === 0 && badVideos === 0)
        ? 'ok images=' + im.length + ' video=' + (vi.length ? 'ok' : 'none')
        : 'failed: ' + badImages + ' of ' + im.length + ' images, ' + badVideos + ' of ' + vi.length + ' videos';
  });
  for (const v of videos) {
    const labels = JSON.parse(v.dataset.labels), fps = Number(v.dataset.fps);
    const readout = document.getElementById(v.id + '-readout');
    const show = () => { readout.textContent =
        labels[Math.min(labels.length - 1, Math.floor(v.currentTime * fps + 1e-6))] || ''; };
    v.addEventListener('timeupdate', show); v.addEventListener('seeked', show); show();
  }
}
window.addEventListener('load', polydemCheck);
)";

void appendTable(std::string& html, const ReportTable& table) {
  if (!table.title.empty()) html += "<h3>" + htmlEscaped(table.title) + "</h3>\n";
  html += "<table>\n";
  if (!table.header.empty()) {
    html += "<tr>";
    for (const std::string& h : table.header) html += "<th>" + htmlEscaped(h) + "</th>";
    html += "</tr>\n";
  }
  for (const std::vector<std::string>& row : table.rows) {
    html += "<tr>";
    for (std::size_t i = 0; i < row.size(); ++i) {
      const bool name = table.header.empty() && i == 0;  // the name column of a name-value table
      html.append(name ? "<th>" : "<td>");
      html.append(htmlEscaped(row[i]));
      html.append(name ? "</th>" : "</td>");
    }
    html += "</tr>\n";
  }
  html += "</table>\n";
}

/// The images of `section` whose beforeVideos is `beforeVideos`, in their order.
void appendImages(std::string& html, const ReportSection& section, bool beforeVideos) {
  for (const ReportImage& image : section.images)
    if (image.beforeVideos == beforeVideos)
      html += "<figure><img alt=\"" + htmlEscaped(image.caption) + "\" src=\"data:image/png;base64," +
              base64(image.png) + "\">\n<figcaption>" + htmlEscaped(image.caption) +
              "</figcaption></figure>\n";
}

}  // namespace

std::string base64(const std::string& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[v >> 18 & 63], out += kAlphabet[v >> 12 & 63], out += kAlphabet[v >> 6 & 63],
        out += kAlphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += kAlphabet[v >> 18 & 63], out += kAlphabet[v >> 12 & 63], out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 | static_cast<unsigned char>(bytes[i + 1])
                                                                        << 8;
    out += kAlphabet[v >> 18 & 63], out += kAlphabet[v >> 12 & 63], out += kAlphabet[v >> 6 & 63], out += '=';
  }
  return out;
}

std::string htmlEscaped(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string reportHtml(const std::string& title, const std::vector<ReportSection>& sections,
                       const std::string& provenance) {
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
                     htmlEscaped(title) + "</title>\n<style>" + kStyle + "</style>\n<script>" + kScript +
                     "</script>\n</head>\n<body data-report-check=\"pending\">\n<h1>" + htmlEscaped(title) +
                     "</h1>\n";
  int videoIndex = 0;
  for (const ReportSection& section : sections) {
    html += "<section>\n<h2>" + htmlEscaped(section.title) + "</h2>\n";
    for (const std::string& note : section.notes) html += "<p>" + htmlEscaped(note) + "</p>\n";
    for (const ReportTable& table : section.tables) appendTable(html, table);
    appendImages(html, section, true);
    for (const ReportVideo& video : section.videos) {
      const std::string id = "video" + std::to_string(videoIndex++);
      std::string labels = "[";
      for (std::size_t i = 0; i < video.frameLabels.size(); ++i) {
        if (i > 0) labels += ',';
        labels += Json(video.frameLabels[i]).dump();
      }
      labels += "]";
      html += "<figure class=\"wide\"><video id=\"" + id +
              "\" controls loop muted playsinline preload=\"auto\" data-fps=\"" +
              std::to_string(video.framesPerSecond) + "\" data-labels=\"" + htmlEscaped(labels) +
              "\" src=\"data:video/mp4;base64," + base64(video.mp4) +
              "\"></video>\n<figcaption>The pullout: grains coloured by v<sub>y</sub> / v<sub>plate</sub>, "
              "force chains as lines. <span class=\"readout\" id=\"" +
              id + "-readout\"></span></figcaption></figure>\n";
    }
    appendImages(html, section, false);
    html += "</section>\n";
  }
  html += "<footer>Written by " + htmlEscaped(provenance) + ".</footer>\n</body>\n</html>\n";
  return html;
}

}  // namespace polydem
