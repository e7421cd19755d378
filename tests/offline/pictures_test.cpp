// The report pictures carry their own labels: the timeline's layout names
// every clip, hub and fat edge and has a time axis in seconds; both pictures
// write as PNG and SVG.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "fatgraph/offline/heatmap.h"
#include "fatgraph/offline/timeline_image.h"

namespace fg {
namespace {

namespace fs = std::filesystem;

// Two clips of 300 and 150 frames at 30 fps; one hub; a fat edge "walk" of
// two segments (30 and 36 frame times long) and one fat edge of a single segment.
FatGraph small_graph() {
  FatGraph g;
  g.hubs.push_back(Hub{310, {20, 50, 86, 310}, {}, {}, false});
  g.edges.push_back(Edge{0, 20, 51, 0, 0});
  g.edges.push_back(Edge{0, 50, 87, 0, 0});
  g.edges.push_back(Edge{0, 86, 291, 0, 0});
  g.fat_edges.push_back(FatEdge{0, 0, {0, 1}, "walk"});
  g.fat_edges.push_back(FatEdge{0, 0, {2}, ""});
  return g;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Width and height from a PNG's IHDR chunk.
std::pair<int, int> png_size(const std::string& bytes) {
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(bytes[at]) << 24) |
           (static_cast<unsigned char>(bytes[at + 1]) << 16) |
           (static_cast<unsigned char>(bytes[at + 2]) << 8) |
           static_cast<unsigned char>(bytes[at + 3]);
  };
  return {be32(16), be32(20)};
}

TEST(TimelinePicture, NamesClipsHubsAndFatEdgesWithATimeAxisInSeconds) {
  const std::vector<ClipLabel> clips{{"walk_a", 300}, {"walk_b", 150}};
  TimelineOptions o;
  o.width = 1000;
  const TimelineLayout l = layout_timeline(clips, small_graph(), o);
  ASSERT_EQ(l.names.size(), 2u);
  EXPECT_EQ(l.names[0], "walk_a");
  EXPECT_EQ(l.names[1], "walk_b");
  ASSERT_EQ(l.bar_top.size(), 2u);
  EXPECT_GT(l.bar_top[1], l.bar_top[0] + o.bar_height);
  EXPECT_GT(l.axis_y, l.bar_top[1] + o.bar_height);

  // The longest clip (10 s) spans the plot; ticks are round seconds.
  EXPECT_NEAR(l.plot_left + 300 * l.px_per_frame, l.plot_right, 1e-9);
  ASSERT_GE(l.ticks.size(), 3u);
  EXPECT_EQ(l.ticks.front().label, "0 s");
  EXPECT_DOUBLE_EQ(l.ticks.front().x, l.plot_left);
  bool five = false;
  for (const auto& t : l.ticks)
    if (t.label == "5 s") {
      five = true;
      EXPECT_NEAR(t.x, l.plot_left + 150 * l.px_per_frame, 1e-9);
    }
  EXPECT_TRUE(five);
  for (std::size_t i = 1; i < l.ticks.size(); ++i) EXPECT_GE(l.ticks[i].x - l.ticks[i - 1].x, 70.0);

  ASSERT_EQ(l.legend.size(), 4u);
  EXPECT_TRUE(l.legend[0].hub);
  EXPECT_EQ(l.legend[0].text, "hub 0: base walk_b:10, 4 matches");
  EXPECT_EQ(l.legend[1].text,
            "fat edge 0 'walk': hub 0 \u2192 hub 0, 2 segments of 1.0\u20131.2 s");
  EXPECT_EQ(l.legend[1].colour, fat_edge_colour(small_graph(), 0));
  EXPECT_EQ(l.legend[2].text, "1 fat edge of one segment");
  EXPECT_EQ(l.legend[3].text, "in no edge");
  for (const auto& e : l.legend) {
    EXPECT_GT(e.y, l.axis_y);
    EXPECT_LT(e.y, l.height);
    EXPECT_GE(e.x, 0.0);
    EXPECT_LT(e.x, l.width);
  }
}

TEST(TimelinePicture, LongNamesAreCutToTheirColumn) {
  const std::string longest(200, 'x');
  const std::vector<ClipLabel> clips{{longest, 300}, {"b", 150}};
  TimelineOptions o;
  o.width = 800;
  const TimelineLayout l = layout_timeline(clips, small_graph(), o);
  EXPECT_LT(l.names[0].size(), longest.size());
  EXPECT_EQ(l.names[0].substr(l.names[0].size() - 3), "\u2026");
  EXPECT_LE(l.plot_left, 0.25 * o.width + 12.0 + 1e-9);  // the column is at most a quarter
}

TEST(TimelinePicture, WritesPngAndSvgAndRefusesBadOptions) {
  const fs::path dir = fs::temp_directory_path() / ("fg_pictures_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::vector<ClipLabel> clips{{"walk_a", 300}, {"walk_b", 150}};
  TimelineOptions o;
  o.width = 900;
  ASSERT_TRUE(write_timeline((dir / "t.png").string(), clips, small_graph(), o));
  ASSERT_TRUE(write_timeline((dir / "t.svg").string(), clips, small_graph(), o));
  const std::string png = slurp(dir / "t.png");
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_EQ(png_size(png).first, 900);
  EXPECT_EQ(png_size(png).second, layout_timeline(clips, small_graph(), o).height);
  EXPECT_NE(slurp(dir / "t.svg").find("<svg"), std::string::npos);
  o.width = 100;
  const Status refused = write_timeline((dir / "bad.png").string(), clips, small_graph(), o);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().to_string().find("width 320..16384"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "bad.png"));
  fs::remove_all(dir);
}

TEST(DistancePicture, LabelledPictureFramesTheMatrixAndSurvivesNaN) {
  const fs::path dir = fs::temp_directory_path() / ("fg_heat_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  DistanceImage image(4, 4);
  const float values[16] = {0, 1, 2, 3, 1, 0, 1, 2, 2, 1, 0, std::nanf(""), 3, 2, 1, 0};
  DistanceBlock block;
  block.first_row = 0;
  block.first_col = 0;
  block.row_count = 4;
  block.col_count = 4;
  block.values = values;
  block.stride = 4;
  image.add(block);
  ASSERT_TRUE(image.write_picture((dir / "d.png").string(), {{"a", 2}, {"b", 2}}, 30.0));
  const auto [w, h] = png_size(slurp(dir / "d.png"));
  EXPECT_GT(w, 4 + 18);  // names, the matrix and the colour bar
  EXPECT_GT(h, 4 + 40);  // the axis and the caption below
  ASSERT_TRUE(image.write_picture((dir / "d.svg").string(), {{"a", 4}}, 30.0, std::nan("")));
  EXPECT_NE(slurp(dir / "d.svg").find("<svg"), std::string::npos);
  // Clips that do not sum to the matrix: drawn without names, not refused.
  EXPECT_TRUE(image.write_picture((dir / "e.png").string(), {{"a", 3}}, 30.0));
  EXPECT_FALSE(image.write_picture((dir / "f.png").string(), {{"a", 4}}, 0.0));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fg
