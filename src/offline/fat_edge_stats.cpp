#include "fatgraph/offline/fat_edge_stats.h"

#include <algorithm>
#include <cmath>

#include "fatgraph/core/forward_kinematics.h"

namespace fg {

namespace {

// End-site positions of every frame of a clip, frame-major.
std::vector<Vec3> end_site_track(const Motion& m) {
  const std::size_t sites = m.skeleton.end_sites.size();
  std::vector<Vec3> track(static_cast<std::size_t>(m.frame_count) * sites);
  std::vector<Transform> globals(static_cast<std::size_t>(m.skeleton.joint_count()));
  for (int f = 0; f < m.frame_count; ++f) {
    forward_kinematics(m, f, globals);
    end_site_positions(m.skeleton, globals,
                       std::span(track).subspan(static_cast<std::size_t>(f) * sites, sites));
  }
  return track;
}

double floor_height(const std::vector<Vec3>& track, std::size_t sites, int frames) {
  if (frames == 0 || sites == 0) return 0.0;
  std::vector<double> lowest(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    double low = track[static_cast<std::size_t>(f) * sites].y;
    for (std::size_t s = 1; s < sites; ++s)
      low = std::min(low, static_cast<double>(track[static_cast<std::size_t>(f) * sites + s].y));
    lowest[static_cast<std::size_t>(f)] = low;
  }
  const auto k = static_cast<std::size_t>(0.01 * static_cast<double>(frames - 1));
  std::nth_element(lowest.begin(), lowest.begin() + static_cast<std::ptrdiff_t>(k), lowest.end());
  return lowest[k];
}

}  // namespace

Result<std::vector<FatEdgeStats>> fat_edge_stats(const std::vector<const Motion*>& clips,
                                                 const FatGraph& g, double height) {
  if (!(height > 0.0) || !std::isfinite(height))
    return Error{"", 0, "the body height must be positive and finite", ErrorCode::kInvalidArgument,
                 "height"};
  std::vector<int> first(clips.size() + 1, 0);
  for (std::size_t c = 0; c < clips.size(); ++c) first[c + 1] = first[c] + clips[c]->frame_count;
  for (const Edge& e : g.edges) {
    const int last = e.end - 1;  // the end hub frame, which the message names
    if (e.clip < 0 || e.clip >= static_cast<int>(clips.size()) ||
        e.first < first[static_cast<std::size_t>(e.clip)] ||
        last >= first[static_cast<std::size_t>(e.clip) + 1] || last <= e.first)
      return Error{"", 0,
                   "an edge's frames " + std::to_string(e.first) + ".." + std::to_string(last) +
                       " are not inside its clip " + std::to_string(e.clip)};
  }

  // Tracks and floors per clip, computed once for every fat edge.
  std::vector<std::vector<Vec3>> tracks;
  std::vector<double> floors;
  std::vector<FeetEndSites> feet_of_clip;  // by name, once per clip rather than per segment
  for (const Motion* m : clips) {
    tracks.push_back(end_site_track(*m));
    floors.push_back(floor_height(tracks.back(), m->skeleton.end_sites.size(), m->frame_count));
    feet_of_clip.push_back(find_feet(m->skeleton));
  }

  std::vector<FatEdgeStats> out;
  for (const FatEdge& fe : g.fat_edges) {
    FatEdgeStats st;
    st.segments = static_cast<int>(fe.members.size());
    st.seconds_min = 1e300;
    int fastest = -1, fastest_clip = -1;
    for (int member : fe.members) {
      const Edge& e = g.edges[static_cast<std::size_t>(member)];
      const Motion& m = *clips[static_cast<std::size_t>(e.clip)];
      const std::size_t sites = m.skeleton.end_sites.size();
      const double fps = 1.0 / m.frame_time;
      // From the first frame to the last (end - 1): one frame time fewer than frames.
      const double seconds = (e.end - 1 - e.first) * m.frame_time;
      st.seconds_min = std::min(st.seconds_min, seconds);
      st.seconds_max = std::max(st.seconds_max, seconds);
      const auto& track = tracks[static_cast<std::size_t>(e.clip)];
      const double floor = floors[static_cast<std::size_t>(e.clip)];
      const int a = e.first - first[static_cast<std::size_t>(e.clip)];
      const int b = e.end - 1 - first[static_cast<std::size_t>(e.clip)];  // the last frame
      auto at = [&](int f, std::size_t s) {
        return track[static_cast<std::size_t>(f) * sites + s];
      };
      for (std::size_t s = 0; s < sites; ++s)
        for (int f = a; f < b; ++f) {
          const double speed = length(at(f + 1, s) - at(f, s)) * fps;
          if (speed > st.peak_speed) {
            st.peak_speed = speed;
            fastest = static_cast<int>(s);
            fastest_clip = e.clip;
          }
        }
      // Kicks: the higher foot of the segment, if above the bar.
      const FeetEndSites& feet = feet_of_clip[static_cast<std::size_t>(e.clip)];
      auto peak = [&](const std::vector<int>& foot) {
        double top = -1e300;
        for (int s : foot)
          for (int f = a; f <= b; ++f)
            top = std::max(top, static_cast<double>(at(f, static_cast<std::size_t>(s)).y));
        return (top - floor) / height;
      };
      const double left = feet.left.empty() ? 0.0 : peak(feet.left);
      const double right = feet.right.empty() ? 0.0 : peak(feet.right);
      if (std::max(left, right) > kKickFootHeight)
        (left >= right ? st.kicks_left : st.kicks_right)++;
    }
    if (fe.members.empty()) st.seconds_min = 0.0;
    if (fastest >= 0) {
      const Motion& m = *clips[static_cast<std::size_t>(fastest_clip)];
      const int joint = m.skeleton.end_sites[static_cast<std::size_t>(fastest)].joint;
      st.fastest_effector = m.skeleton.names[static_cast<std::size_t>(joint)];
      // Its peak height over every member.
      double top = 0.0;
      for (int member : fe.members) {
        const Edge& e = g.edges[static_cast<std::size_t>(member)];
        const Motion& mm = *clips[static_cast<std::size_t>(e.clip)];
        const std::size_t sites = mm.skeleton.end_sites.size();
        if (static_cast<std::size_t>(fastest) >= sites) continue;
        const int base = first[static_cast<std::size_t>(e.clip)];
        for (int f = e.first - base; f < e.end - base; ++f)
          top = std::max(
              top, (tracks[static_cast<std::size_t>(e.clip)]
                          [static_cast<std::size_t>(f) * sites + static_cast<std::size_t>(fastest)]
                              .y -
                    floors[static_cast<std::size_t>(e.clip)]) /
                       height);
      }
      st.peak_height = top;
    }
    out.push_back(st);
  }
  return out;
}

}  // namespace fg
