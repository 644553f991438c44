// report.html's building blocks (io/report_html): base64 as RFC 4648 gives it, HTML
// escaping, and a page that embeds everything and carries its own load check.
#include "io/report_html.hpp"

#include <gtest/gtest.h>

namespace polydem {
namespace {

TEST(ReportHtml, Base64OfTheRfc4648TestVectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\x00\x80", 3)), "/wCA");
}

TEST(ReportHtml, TextIsEscaped) {
  EXPECT_EQ(htmlEscaped("a < b & \"c\" > d"), "a &lt; b &amp; &quot;c&quot; &gt; d");
}

TEST(ReportHtml, ThePageEmbedsItsImagesAndVideoAndChecksItself) {
  ReportSection section;
  section.title = "Run <r>";
  section.tables.push_back({"Results", {}, {{"peak force F_y (N)", "108.2"}}});
  section.images.push_back({"force_displacement.png", "PNG"});
  ReportVideo video;
  video.mp4 = "MP4";
  video.frameLabels = {"t = 0 s", "t = \"1\" s"};
  section.videos.push_back(video);
  const std::string html = reportHtml("polydem report", {section}, "polydem 0.1.0");
  EXPECT_NE(html.find("data-report-check=\"pending\""), std::string::npos);
  EXPECT_NE(html.find("src=\"data:image/png;base64," + base64("PNG") + "\""), std::string::npos);
  EXPECT_NE(html.find("src=\"data:video/mp4;base64," + base64("MP4") + "\""), std::string::npos);
  EXPECT_NE(html.find("<h2>Run &lt;r&gt;</h2>"), std::string::npos);
  EXPECT_NE(html.find("<th>peak force F_y (N)</th><td>108.2</td>"), std::string::npos);
  EXPECT_NE(html.find("id=\"video0-readout\""), std::string::npos);
  // The frame labels go into an attribute as JSON, quotes escaped twice over.
  EXPECT_NE(html.find("data-labels=\"[&quot;t = 0 s&quot;,&quot;t = \\&quot;1\\&quot; s&quot;]\""),
            std::string::npos);
  EXPECT_NE(html.find("Written by polydem 0.1.0."), std::string::npos);
}

}  // namespace
}  // namespace polydem
