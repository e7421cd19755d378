#include "fatgraph/io/bvh_writer.h"

#include <charconv>
#include <string>
#include <vector>

#include "fatgraph/core/assert.h"
#include "fatgraph/core/atomic_file.h"
#include "fatgraph/io/rest_pose.h"

namespace fg {

namespace {

// Shortest text that reads back as the same float: exact round trips, and
// no more digits than needed.
void put_float(std::string& out, double v) {
  char buf[32];
  const float f = static_cast<float>(v);
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, f == 0.0f ? 0.0f : f);
  out.append(buf, ptr);
}

void indent(std::string& out, int depth) { out.append(static_cast<std::size_t>(depth), '\t'); }

void put_offset(std::string& out, int depth, Vec3 v, double scale) {
  indent(out, depth);
  out += "OFFSET ";
  put_float(out, v.x * scale);
  out += ' ';
  put_float(out, v.y * scale);
  out += ' ';
  put_float(out, v.z * scale);
  out += '\n';
}

bool writes_positions(const Skeleton& s, int j) {
  return j == 0 || (static_cast<std::size_t>(j) < s.has_position_channels.size() &&
                    s.has_position_channels[static_cast<std::size_t>(j)]);
}

RotationOrder order_of(const Skeleton& s, int j) {
  return static_cast<std::size_t>(j) < s.rotation_orders.size()
             ? s.rotation_orders[static_cast<std::size_t>(j)]
             : RotationOrder::kZYX;
}

}  // namespace

void write_bvh(std::ostream& stream, const Motion& motion, const BvhWriteOptions& options) {
  FG_ASSERT(validate_motion(motion).ok(), "write_bvh: the motion must be valid (validate_motion)");
  // BVH has no rest pose but its zero pose: a rig's own (a glTF or FBX rig
  // with bone-aligned axes) becomes it, so that the file reads back as the
  // same body at rest and in motion.
  const Motion rezeroed =
      motion.skeleton.rest_rotations.empty() ? Motion{} : with_rest_as_zero_pose(motion);
  const Motion& m = motion.skeleton.rest_rotations.empty() ? motion : rezeroed;
  const Skeleton& s = m.skeleton;
  const int n = s.joint_count();
  const double scale = options.unit_scale;
  std::string out;
  out.reserve(1u << 16);
  out += "HIERARCHY\n";

  // Children lists, so the hierarchy can be written as nested blocks.
  std::vector<std::vector<int>> children(static_cast<std::size_t>(n));
  for (int j = 1; j < n; ++j)
    children[static_cast<std::size_t>(s.parents[static_cast<std::size_t>(j)])].push_back(j);
  std::vector<std::vector<Vec3>> ends(static_cast<std::size_t>(n));
  for (const EndSite& e : s.end_sites) ends[static_cast<std::size_t>(e.joint)].push_back(e.offset);

  std::vector<int> depth(static_cast<std::size_t>(n), 0);
  for (int j = 1; j < n; ++j)
    depth[static_cast<std::size_t>(j)] =
        depth[static_cast<std::size_t>(s.parents[static_cast<std::size_t>(j)])] + 1;

  // Iterative pre-order walk; a negative entry closes joint ~entry.
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const int top = stack.back();
    stack.pop_back();
    if (top < 0) {
      const int j = ~top;
      for (const Vec3& e : ends[static_cast<std::size_t>(j)]) {
        const int d = depth[static_cast<std::size_t>(j)] + 1;
        indent(out, d);
        out += "End Site\n";
        indent(out, d);
        out += "{\n";
        put_offset(out, d + 1, e, scale);
        indent(out, d);
        out += "}\n";
      }
      indent(out, depth[static_cast<std::size_t>(j)]);
      out += "}\n";
      continue;
    }
    const int j = top;
    const int d = depth[static_cast<std::size_t>(j)];
    indent(out, d);
    out += (j == 0 ? "ROOT " : "JOINT ");
    out += s.names[static_cast<std::size_t>(j)];
    out += '\n';
    indent(out, d);
    out += "{\n";
    put_offset(out, d + 1, s.offsets[static_cast<std::size_t>(j)], scale);
    indent(out, d + 1);
    const std::string_view order = to_string(order_of(s, j));
    if (writes_positions(s, j))
      out += "CHANNELS 6 Xposition Yposition Zposition";
    else
      out += "CHANNELS 3";
    for (char a : order) {
      out += ' ';
      out += a;
      out += "rotation";
    }
    out += '\n';
    stack.push_back(~j);
    const auto& kids = children[static_cast<std::size_t>(j)];
    for (auto it = kids.rbegin(); it != kids.rend(); ++it) stack.push_back(*it);
  }
  out += "MOTION\nFrames: " + std::to_string(m.frame_count) + "\nFrame Time: ";
  {
    char buf[32];
    const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, m.frame_time);
    out.append(buf, ptr);
  }
  out += '\n';
  stream << out;
  out.clear();

  for (int f = 0; f < m.frame_count; ++f) {
    const auto rot = m.frame_rotations(f);
    const auto tr = m.frame_translations(f);
    for (int j = 0; j < n; ++j) {
      if (writes_positions(s, j)) {
        const Vec3 t = tr[j];
        for (float c : {t.x, t.y, t.z}) {
          put_float(out, c * scale);
          out += ' ';
        }
      }
      const RotationOrder order = order_of(s, j);
      const Vec3 e = quat_to_euler(rot[j], order);
      const float by_axis[3] = {e.x, e.y, e.z};
      for (int i = 0; i < 3; ++i) {
        put_float(out, by_axis[axis_of(order, i)]);
        out += (j == n - 1 && i == 2) ? '\n' : ' ';
      }
    }
    if (out.size() > (1u << 16)) {
      stream << out;
      out.clear();
    }
  }
  stream << out;
}

Status save_bvh(const std::string& path, const Motion& motion, const BvhWriteOptions& options) {
  return write_file_atomically(path, [&](std::ostream& out) -> Status {
    write_bvh(out, motion, options);
    return Ok{};
  });
}

}  // namespace fg
