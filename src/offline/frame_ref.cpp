#include "fatgraph/offline/frame_ref.h"

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "fatgraph/offline/project.h"
#include "project_internal.h"
#include "utf8_text.h"

namespace fg {

namespace {

bool is_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}
bool parse_int(std::string_view s, int& out) {
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return !s.empty() && ec == std::errc() && ptr == s.data() + s.size();
}

}  // namespace

std::vector<int> clip_first_frames(const Project& project) {
  std::vector<int> first{0};
  for (const ProjectClip& c : project.clips) first.push_back(first.back() + std::max(0, c.frames));
  return first;
}

Status check_frame_ref_syntax(std::string_view text) {
  const auto bad = [](std::string message) {
    return Error{"", 0, std::move(message), ErrorCode::kInvalidArgument};
  };
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size())
    return bad(printable(text) + ": expected CLIP:FRAME (clip index or file stem, then a frame)");
  const std::string_view clip_text = text.substr(0, colon), frame_text = text.substr(colon + 1);
  int x = 0;
  if (is_digits(clip_text) && !parse_int(clip_text, x))
    return bad(printable(text) + ": clip index " + printable(clip_text) +
               " out of range (too large)");
  const bool negative = !frame_text.empty() && frame_text[0] == '-';
  if (is_digits(frame_text.substr(negative ? 1 : 0)) && (negative || !parse_int(frame_text, x)))
    return bad(printable(text) + ": frame " + printable(frame_text) +
               " out of range (frames count from 0 and fit an int)");
  if (!parse_int(frame_text, x))
    return bad(printable(text) + ": expected an integer frame after ':'");
  return Ok{};
}

Result<int> parse_frame_ref(const Project& project, std::string_view text) {
  if (Status syntax = check_frame_ref_syntax(text); !syntax) return syntax.error();
  const std::string quoted = printable(text);
  const auto colon = text.rfind(':');
  const std::string_view clip_text = text.substr(0, colon), frame_text = text.substr(colon + 1);
  const int clips = static_cast<int>(project.clips.size());
  // Every clip whose stem is clip_text: two make the stem ambiguous, and one
  // that is not the clip of that index makes a number ambiguous.
  std::vector<int> named;
  for (int c = 0; c < clips; ++c)
    if (clip_name(project.clips[static_cast<std::size_t>(c)]) == clip_text) named.push_back(c);
  if (named.size() > 1)
    return Error{"", 0,
                 quoted + ": clips " + std::to_string(named[0]) + " and " +
                     std::to_string(named[1]) + " both have the stem " + printable(clip_text) +
                     (is_digits(clip_text) ? "; rename one of the files" : "; use the clip index"),
                 ErrorCode::kInvalidArgument};
  int clip = -1;
  if (is_digits(clip_text)) {
    parse_int(clip_text, clip);
    if (!named.empty() && named[0] != clip)
      return Error{"", 0,
                   quoted + ": '" + std::string(clip_text) + "' is both clip index " +
                       std::string(clip_text) + " and the stem of clip " +
                       std::to_string(named[0]) + "; rename the file or give the other clip",
                   ErrorCode::kInvalidArgument};
    if (clip >= clips)
      return Error{"", 0,
                   quoted + ": clip index " + std::string(clip_text) + " out of range (" +
                       std::to_string(clips) + " clips)",
                   ErrorCode::kInvalidArgument};
  } else {
    if (named.empty()) {
      std::string stems;
      for (const ProjectClip& c : project.clips)
        stems += (stems.empty() ? "" : ", ") + clip_name(c);
      return Error{"", 0,
                   quoted + ": no clip named " + printable(clip_text) + " (clips: " + stems + ")",
                   ErrorCode::kNotFound};
    }
    clip = named[0];
  }
  int frame = 0;
  parse_int(frame_text, frame);
  const int frames = project.clips[static_cast<std::size_t>(clip)].frames;
  if (frame >= frames)
    return Error{"", 0,
                 quoted + ": frame " + std::to_string(frame) + " out of range for clip " +
                     std::to_string(clip) + " (" + std::to_string(frames) + " frames: 0.." +
                     std::to_string(frames - 1) + ")",
                 ErrorCode::kInvalidArgument};
  return clip_first_frames(project)[static_cast<std::size_t>(clip)] + frame;
}

std::string format_frame_ref(const Project& project, int frame) {
  const ClipFrames fr{clip_first_frames(project)};
  const int c = fr.clip_of(frame);
  const std::string stem = clip_name(project.clips[static_cast<std::size_t>(c)]);
  const bool unique =
      std::count_if(project.clips.begin(), project.clips.end(),
                    [&](const ProjectClip& o) { return clip_name(o) == stem; }) == 1;
  const bool usable =
      unique && !stem.empty() && stem.find(':') == std::string::npos &&
      !std::all_of(stem.begin(), stem.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
  return (usable ? stem : std::to_string(c)) + ":" +
         std::to_string(frame - fr.first[static_cast<std::size_t>(c)]);
}

}  // namespace fg
