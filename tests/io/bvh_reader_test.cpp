#include "fatgraph/io/bvh_reader.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <utility>

#include "fatgraph/core/forward_kinematics.h"

namespace fg {
namespace {

std::string two_joint_bvh(const std::string& frame_time, const std::string& frames_text,
                          int frames = 2) {
  return "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition "
         "Zrotation "
         "Yrotation Xrotation\n\tJOINT Leg\n\t{\n\t\tOFFSET 0 -1 0\n\t\tCHANNELS 3 Zrotation "
         "Yrotation "
         "Xrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 -1 0\n\t\t}\n\t}\n}\nMOTION\nFrames: " +
         std::to_string(frames) + "\nFrame Time: " + frame_time + "\n" + frames_text;
}

TEST(BvhReader, RoundedFrameTimesMeanTheirRate) {
  const std::string frames = "0 1 0 0 0 0 0 0 0\n";
  for (const auto& [token, fps] :
       {std::pair{"0.0333333", 30.0}, std::pair{".0083333", 120.0}, std::pair{"0.033333", 30.0},
        std::pair{"0.0333667", 29.97}, std::pair{"0.04", 25.0}}) {
    auto m = parse_bvh(two_joint_bvh(token, frames, 1), "r.bvh");
    ASSERT_TRUE(m) << token << ": " << m.error().to_string();
    EXPECT_DOUBLE_EQ(m->frame_time, 1.0 / fps) << token;
  }
  // Digits that no round rate gives back are kept as they are.
  for (const char* token : {"0.3", "0.0123456", "1e-2"}) {
    auto m = parse_bvh(two_joint_bvh(token, frames, 1), "r.bvh");
    ASSERT_TRUE(m) << token;
    double t = 0.0;
    std::sscanf(token, "%lf", &t);
    EXPECT_EQ(m->frame_time, t) << token;
  }
}

TEST(BvhReader, CmuStyleCrlfTabsAndLeadingDotFrameTime) {
  std::string text =
      two_joint_bvh(".0083333", "0 1 0 0 0 0 0 0 0\n-0.00000 1.5 2 10 20 30 1 2 3\n");
  // CRLF everywhere, as in the CMU cgspeed files.
  std::string crlf;
  for (char c : text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  auto m = parse_bvh(crlf, "crlf.bvh");
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_EQ(m->frame_count, 2);
  // ".0083333" is 1/120 rounded by the header: read as exactly 1/120.
  EXPECT_DOUBLE_EQ(m->frame_time, 1.0 / 120.0);
  EXPECT_EQ(m->skeleton.rotation_orders[0], RotationOrder::kZYX);
  EXPECT_TRUE(m->skeleton.has_position_channels[0]);
  EXPECT_FALSE(m->skeleton.has_position_channels[1]);
  EXPECT_FLOAT_EQ(m->root_translation(1).y, 1.5f);
  EXPECT_FLOAT_EQ(m->root_translation(1).z, 2.0f);
}

TEST(BvhReader, MixedLineEndsBlankLinesAndTrailingSpaces) {
  const std::string text =
      "HIERARCHY  \r\nROOT Hips \n{\r  OFFSET 1 2 3\t\n  CHANNELS 3 Zrotation Xrotation "
      "Yrotation\n}\n\n"
      "MOTION\r\nFrames:\t2\nFrame Time:\t0.0333333  \n\n10 20 30   \r\n\n1 2 3\n\n";
  auto m = parse_bvh(text, "mixed.bvh");
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_EQ(m->frame_count, 2);
  EXPECT_EQ(m->skeleton.names[0], "Hips");
  // No position channels: the offset stays the root's translation.
  EXPECT_FLOAT_EQ(m->root_translation(0).x, 1.0f);
  EXPECT_EQ(m->skeleton.rotation_orders[0], RotationOrder::kZXY);
}

TEST(BvhReader, FrameTimeZeroNeedsARate) {
  const std::string text = two_joint_bvh("0.0", "0 1 0 0 0 0 0 0 0\n0 1 0 0 0 0 0 0 0\n");
  auto refused = parse_bvh(text, "zero.bvh");
  ASSERT_FALSE(refused);
  // The library names the parameter, never a command-line flag.
  EXPECT_NE(refused.error().message.find("give the file's own rate"), std::string::npos);
  EXPECT_EQ(refused.error().message.find("--"), std::string::npos) << refused.error().message;
  EXPECT_EQ(refused.error().field, "source_fps");
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(refused.error().line, 18);
  BvhReadOptions o;
  o.fps_if_unknown = 60.0;
  auto m = parse_bvh(text, "zero.bvh", o);
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_NEAR(m->fps(), 60.0, 1e-9);
}

TEST(BvhReader, PositionChannelsReplaceOffsetsOnAnyJoint) {
  const std::string text =
      "HIERARCHY\nROOT R\n{\nOFFSET 5 5 5\nCHANNELS 6 Xposition Yposition Zposition Xrotation "
      "Yrotation "
      "Zrotation\nJOINT C\n{\nOFFSET 9 9 9\nCHANNELS 6 Xposition Yposition Zposition Zrotation "
      "Xrotation Yrotation\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3 0 0 0 0.5 0 0 0 0 0\n";
  auto m = parse_bvh(text, "pos.bvh");
  ASSERT_TRUE(m) << m.error().to_string();
  std::vector<Transform> g(2);
  forward_kinematics(*m, 0, g);
  EXPECT_FLOAT_EQ(g[0].translation.x, 1.0f);  // non-zero ROOT OFFSET replaced
  EXPECT_FLOAT_EQ(g[1].translation.x, 1.5f);  // 1 + 0.5, the child's OFFSET 9 ignored
  EXPECT_FLOAT_EQ(g[1].translation.y, 2.0f);
  EXPECT_TRUE(m->skeleton.has_position_channels[1]);
}

TEST(BvhReader, PartialRotationChannelsAndChannelCase) {
  const std::string text =
      "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 4 XPOSITION yposition Zposition Yrotation\n"
      "JOINT C\n{\nOFFSET 1 0 0\nCHANNELS 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 90\n";
  auto m = parse_bvh(text, "partial.bvh");
  ASSERT_TRUE(m) << m.error().to_string();
  std::vector<Transform> g(2);
  forward_kinematics(*m, 0, g);
  // Ry(90) takes +X to -Z.
  EXPECT_NEAR(g[1].translation.z, -1.0f, 1e-6f);
}

struct BadCase {
  const char* name;
  std::string text;
  int line;
  const char* fragment;
};

TEST(BvhReader, MalformedInputNamesLineAndExpectation) {
  const std::string ok_head =
      "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\nMOTION\n";
  const BadCase cases[] = {
      {"empty", "", 1, "empty file"},
      {"not bvh", "hello world", 1, "HIERARCHY"},
      {"channel count", "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 7 X\n}\n", 5,
       "channel count"},
      {"bad channel", "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 1 Wrotation\n}\n", 5,
       "channel name"},
      {"offset nan", "HIERARCHY\nROOT R\n{\nOFFSET 0 nan 0\n}\n", 4, "finite number"},
      {"unbalanced", "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nJOINT C\n{\nOFFSET 1 0 0\n}\nMOTION\n", 9,
       "unbalanced"},
      {"extra brace", "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\n}\n}\nMOTION\n", 6, "unbalanced"},
      {"few values", ok_head + "Frames: 2\nFrame Time: 0.1\n1 2 3\n1 2\n", 11,
       "has 2 values, expected 3"},
      {"many values", ok_head + "Frames: 1\nFrame Time: 0.1\n1 2 3 4\n", 10, "more than the 3"},
      {"not a number", ok_head + "Frames: 1\nFrame Time: 0.1\n1 x 3\n", 10, "found 'x'"},
      {"inf", ok_head + "Frames: 1\nFrame Time: 0.1\n1 inf 3\n", 10, "finite number"},
      {"overflow", ok_head + "Frames: 1\nFrame Time: 0.1\n1 1e999 3\n", 10, "finite number"},
      {"truncated", ok_head + "Frames: 3\nFrame Time: 0.1\n1 2 3\n1 2 3\n", 9, "truncated"},
      {"truncated late",
       ok_head + "Frames: 3\nFrame Time: 0.1\n1.00000 2.00000 3.00000\n1.00000 2.00000 3.00000\n",
       12, "expected 3 frames, found 2"},
      {"truncated data", ok_head + "Frames: 3\nFrame Time: 0.1\n1 2 3\n1 2 3\n0 0 0 0 0 0 0 0\n",
       12, "more than the 3"},
      {"absurd frames", ok_head + "Frames: 999999999999\nFrame Time: 0.1\n", 8,
       "exceeds the limit"},
      {"huge claim", ok_head + "Frames: 40000000\nFrame Time: 0.1\n1 2 3\n", 9, "too short"},
      {"negative time", ok_head + "Frames: 1\nFrame Time: -1\n1 2 3\n", 9, "frame time"},
      {"missing motion", "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\n}\n", 6, "MOTION"},
      {"trailing data", ok_head + "Frames: 1\nFrame Time: 0.1\n1 2 3\n\n4 5 6\n", 12,
       "after the last"},
      {"binary", std::string("HIERARCHY\nROOT R\n{\nOFFSET \x01\xff\x80 0 0\n}\n"), 4, "\\x01"},
      {"duplicate name", "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nJOINT R\n{\nOFFSET 0 0 0\n}\n}\n", 5,
       "used twice"},
  };
  for (const BadCase& c : cases) {
    auto m = parse_bvh(c.text, "bad.bvh");
    ASSERT_FALSE(m) << c.name;
    EXPECT_EQ(m.error().file, "bad.bvh") << c.name;
    EXPECT_EQ(m.error().line, c.line) << c.name << ": " << m.error().to_string();
    EXPECT_NE(m.error().message.find(c.fragment), std::string::npos)
        << c.name << ": " << m.error().to_string();
  }
}

TEST(BvhReader, MissingFileIsAnError) {
  auto m = read_bvh("/nonexistent/file.bvh");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().to_string().find("/nonexistent/file.bvh"), std::string::npos);
}

}  // namespace
}  // namespace fg
