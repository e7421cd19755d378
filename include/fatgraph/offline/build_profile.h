// Build profiles: measured settings for kinds of corpora where the general
// defaults do not hold.
//
// `kicks` is for martial-arts sparring (../shared/mocap/kicks/
// snu_martial_arts): fighters keep their guard arms anywhere and rarely come
// back to one whole-body pose, so whole-body hubs never form between the
// kicks. A stance is what the legs do: the pose metric looks at the body
// root and the chains from it to the feet only, with wider thresholds for
// the legs' larger spread. docs/graph.md has the measurements behind it and
// the alternatives tried.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "fatgraph/core/skeleton.h"
#include "fatgraph/offline/graph_builder.h"

namespace fg {

enum class BuildProfile { kGeneral, kKicks };

// "general" or "kicks"; nullopt for anything else.
std::optional<BuildProfile> parse_build_profile(std::string_view name);
const char* build_profile_name(BuildProfile profile);

struct BuildProfileSettings {
  double pose_threshold = kDefaultPoseThreshold;  // GraphBuildOptions::pose_threshold
  double edge_threshold = kDefaultEdgeThreshold;  // GraphBuildOptions::edge_threshold
  bool legs_only = false;                         // weight the body root and leg chains only
  bool match_contacts = true;                     // GraphBuildOptions::match_contacts
};

BuildProfileSettings build_profile_settings(BuildProfile profile);

// Pose-metric weights for a legs-only metric: 1 on `body_root` and on every
// joint of a chain from it down to a foot end site (see feet.h), 0 elsewhere.
// Returns an empty vector (use the defaults) when the skeleton has no feet
// it can name on both sides.
std::vector<double> leg_chain_weights(const Skeleton& skeleton, int body_root);

}  // namespace fg
