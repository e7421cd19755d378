#include "fatgraph/runtime/blend_job.h"

#include <cmath>

#include "pose_kernels.h"

namespace fg::rt {

namespace {

// Scratch layout: start pose, output pose and accumulator (structures of
// arrays, 4 * stride floats each), then per member its normalised weight and
// sampling fraction; the index scratch holds the asset-wide member and frame.
constexpr std::size_t kPoseBuffers = 3;

}  // namespace

std::size_t BlendJob::scratch_floats(const Asset& asset, std::size_t member_count) {
  return kPoseBuffers * 4 * static_cast<std::size_t>(asset.joint_stride()) + 2 * member_count;
}

Status BlendJob::validate() const {
  if (!asset) return Error{"", 0, "BlendJob: no asset", ErrorCode::kInvalidArgument};
  if (fat_edge < 0 || fat_edge >= static_cast<int>(asset->fat_edges().size()))
    return Error{"", 0, "BlendJob: fat edge " + std::to_string(fat_edge) + " does not exist",
                 ErrorCode::kInvalidArgument};
  const FatEdge& e = asset->fat_edges()[static_cast<std::size_t>(fat_edge)];
  if (members.empty() || members.size() != weights.size())
    return Error{"", 0, "BlendJob: members and weights must be non-empty and of one size",
                 ErrorCode::kInvalidArgument};
  float sum = 0.0f;
  for (std::size_t k = 0; k < members.size(); ++k) {
    if (members[k] < 0 || members[k] >= e.member_count)
      return Error{"", 0,
                   "BlendJob: member " + std::to_string(members[k]) + " is not one of edge " +
                       std::to_string(fat_edge) + "'s " + std::to_string(e.member_count),
                   ErrorCode::kInvalidArgument};
    if (!std::isfinite(weights[k]) || weights[k] < -1.0f)
      return Error{"", 0, "BlendJob: weights must be finite and >= -1",
                   ErrorCode::kInvalidArgument};
    sum += weights[k];
  }
  if (!(sum > 0.0f))
    return Error{"", 0, "BlendJob: the weights' sum must be positive", ErrorCode::kInvalidArgument};
  const int ref_last = asset->reference_segment(fat_edge).frame_count - 1;
  if (!(reference_frame >= 0.0f && reference_frame <= static_cast<float>(ref_last)))
    return Error{"", 0,
                 "BlendJob: the reference frame must lie in [0, " + std::to_string(ref_last) + "]",
                 ErrorCode::kInvalidArgument};
  if (iterations < 1 || iterations > kMaxBlendIterations)
    return Error{
        "", 0, "BlendJob: iterations must be between 1 and " + std::to_string(kMaxBlendIterations),
        ErrorCode::kInvalidArgument};
  const auto joints = static_cast<std::size_t>(asset->joint_count());
  if (!seed.empty() && seed.size() != joints)
    return Error{"", 0, "BlendJob: the seed must be empty or hold every joint's rotation",
                 ErrorCode::kInvalidArgument};
  if (rotations.size() != joints)
    return Error{
        "", 0,
        "BlendJob: the output must hold every joint's rotation (" + std::to_string(joints) + ")",
        ErrorCode::kInvalidArgument};
  if (scratch.size() < scratch_floats(*asset, members.size()) ||
      index_scratch.size() < scratch_indices(members.size()))
    return Error{"", 0,
                 "BlendJob: the scratch is smaller than scratch_floats() / scratch_indices()",
                 ErrorCode::kInvalidArgument};
  return Ok{};
}

Status BlendJob::run() const {
  if (Status s = validate(); !s) return s;
  const FatEdge& e = asset->fat_edges()[static_cast<std::size_t>(fat_edge)];
  const auto stride = static_cast<std::size_t>(asset->joint_stride());
  const std::size_t pose = 4 * stride, n = members.size();
  float* start = scratch.data();
  float* out = start + pose;
  float* accumulator = out + pose;
  float* weight = accumulator + pose;
  float* fraction = weight + n;
  std::int32_t* member = index_scratch.data();
  std::int32_t* frame = member + n;

  float sum = 0.0f;
  for (std::size_t k = 0; k < n; ++k) sum += weights[k];
  for (std::size_t k = 0; k < n; ++k) {
    member[k] = e.first_member + members[k];
    weight[k] = weights[k] / sum;
  }
  const int ref_last = asset->reference_segment(fat_edge).frame_count - 1;
  if (seed.empty()) {
    // The heaviest member's own pose, as the character seeds a new edge.
    detail::heaviest_member_pose(*asset, member, weight, n, reference_frame, ref_last, start,
                                 accumulator, frame, fraction);
  } else {
    for (std::size_t j = 0; j < seed.size(); ++j) {
      start[j] = seed[j].w;
      start[stride + j] = seed[j].x;
      start[2 * stride + j] = seed[j].y;
      start[3 * stride + j] = seed[j].z;
    }
    for (std::size_t j = seed.size(); j < stride; ++j) {  // padding lanes: identity
      start[j] = 1.0f;
      start[stride + j] = start[2 * stride + j] = start[3 * stride + j] = 0.0f;
    }
  }
  const float height = detail::blend_members(*asset, member, weight, n, reference_frame, ref_last,
                                             start, out, accumulator, frame, fraction, iterations);
  for (std::size_t j = 0; j < rotations.size(); ++j)
    rotations[j] = {out[j], out[stride + j], out[2 * stride + j], out[3 * stride + j]};
  if (root_height) *root_height = height;
  return Ok{};
}

}  // namespace fg::rt
