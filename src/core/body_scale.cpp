#include "fatgraph/core/body_scale.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "fatgraph/core/body_root.h"
#include "fatgraph/core/forward_kinematics.h"

namespace fg {

namespace {

bool is_head_name(const std::string& name) {
  std::string lower(name);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower.find("head") != std::string::npos && lower.find("forehead") == std::string::npos;
}

constexpr std::array<double, 5> kUnits{1.0, 0.01, 0.001, 0.0254, 0.0254 / 0.45};

}  // namespace

int find_head_joint(const Skeleton& s) {
  for (int j = 0; j < s.joint_count(); ++j)
    if (is_head_name(s.names[static_cast<std::size_t>(j)])) return j;
  return -1;
}

double measure_height(const Motion& m) {
  if (m.frame_count == 0 || m.joint_count() == 0) return 0.0;
  const Skeleton& s = m.skeleton;
  // The head, and the end sites below it.
  const int head = find_head_joint(s);

  // Scaffolding fixed in the world (a static root at the origin) is no part
  // of the body: it would stretch the height down to the origin.
  const std::vector<bool> fixed = joints_fixed_in_world(m);

  std::vector<Transform> globals(static_cast<std::size_t>(s.joint_count()));
  std::vector<Vec3> ends(s.end_sites.size());
  // Long clips: a few hundred evenly spread frames give the same median.
  const int step = std::max(1, m.frame_count / 400);
  std::vector<double> heights;
  for (int f = 0; f < m.frame_count; f += step) {
    forward_kinematics(m, f, globals);
    end_site_positions(s, globals, ends);
    double low = std::numeric_limits<double>::infinity(), high = -low;
    for (std::size_t j = 0; j < globals.size(); ++j) {
      if (fixed[j]) continue;
      low = std::min<double>(low, globals[j].translation.y);
      high = std::max<double>(high, globals[j].translation.y);
    }
    for (std::size_t e = 0; e < ends.size(); ++e) {
      if (fixed[static_cast<std::size_t>(s.end_sites[e].joint)]) continue;
      low = std::min<double>(low, ends[e].y);
      high = std::max<double>(high, ends[e].y);
    }
    if (head >= 0) {
      // Top of the head: the head joint or an end site hanging from it.
      double top = globals[static_cast<std::size_t>(head)].translation.y;
      for (std::size_t e = 0; e < s.end_sites.size(); ++e)
        if (s.end_sites[e].joint == head) top = std::max<double>(top, ends[e].y);
      high = top;
    }
    heights.push_back(high - low);
  }
  std::nth_element(heights.begin(),
                   heights.begin() + static_cast<std::ptrdiff_t>(heights.size() / 2),
                   heights.end());
  return heights[heights.size() / 2];
}

std::span<const double> candidate_units() { return kUnits; }

double detect_unit(double height) {
  if (!(height > 0.0) || !std::isfinite(height)) return 1.0;
  double best = 1.0, best_err = 1e300;
  for (double u : kUnits) {
    const double err = std::fabs(std::log(height * u / 1.7));
    if (err < best_err) {
      best_err = err;
      best = u;
    }
  }
  return best;
}

}  // namespace fg
