#include "fatgraph/offline/build_profile.h"

#include "fatgraph/offline/feet.h"

namespace fg {

std::optional<BuildProfile> parse_build_profile(std::string_view name) {
  if (name == "general") return BuildProfile::kGeneral;
  if (name == "kicks") return BuildProfile::kKicks;
  return std::nullopt;
}

const char* build_profile_name(BuildProfile profile) {
  return profile == BuildProfile::kKicks ? "kicks" : "general";
}

BuildProfileSettings build_profile_settings(BuildProfile profile) {
  BuildProfileSettings s;
  if (profile == BuildProfile::kKicks) {
    // Measured on the 20 SNU sparring takes (docs/graph.md, "Kicks in
    // sparring"): with the legs alone, stances of the same footing sit
    // within about 0.1 of each other, and kicks of one foot within 0.1 along
    // their DTW correspondence.
    s.pose_threshold = 0.12;
    s.edge_threshold = 0.10;
    s.legs_only = true;
    // A stance between kicks is planted on either foot or on both, and a
    // kick's chamber lifts the standing heel: matching the labels split
    // the HDM05 kicks' one hub into four and raised their hub acceleration
    // 1.78 -> 4.51x their takes' p99 (docs/quality.md, "Hubs whose feet
    // agree").
    s.match_contacts = false;
  }
  return s;
}

std::vector<double> leg_chain_weights(const Skeleton& skeleton, int body_root) {
  const FeetEndSites feet = find_feet(skeleton);
  if (feet.left.empty() || feet.right.empty()) return {};
  std::vector<double> w(static_cast<std::size_t>(skeleton.joint_count()), 0.0);
  auto mark_chain = [&](int site) {
    // From the foot's joint up to the body root; a chain that never reaches
    // it (a foot outside the body) marks nothing.
    std::vector<int> chain;
    for (int j = skeleton.end_sites[static_cast<std::size_t>(site)].joint; j >= 0;
         j = skeleton.parents[static_cast<std::size_t>(j)]) {
      chain.push_back(j);
      if (j == body_root) {
        for (int c : chain) w[static_cast<std::size_t>(c)] = 1.0;
        return;
      }
    }
  };
  for (int s : feet.left) mark_chain(s);
  for (int s : feet.right) mark_chain(s);
  if (body_root < 0 || body_root >= skeleton.joint_count() ||
      w[static_cast<std::size_t>(body_root)] == 0.0)
    return {};
  return w;
}

}  // namespace fg
