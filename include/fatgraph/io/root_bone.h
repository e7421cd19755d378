// Root motion on a root bone, as game engines take it (issue 19): the
// body's path on the floor and its heading on a joint of their own above
// the hips, the hips below it moving only relative to it.
//
// Reading needs nothing here: find_body_root() (core/body_root.h) takes a
// moving joint whose one child branches for such a bone, and the clip's
// body starts below it, so a take with a root bone and a take without one
// build as one corpus.
#pragma once

#include <span>
#include <string>

#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"

namespace fg {

// `motion` (its root the hips, with position channels) with a root bone
// named `name` above it: in frame f the bone stands on the floor under the
// hips (their world position with y = 0) turned by `headings[f]` about +Y
// (radians; a heading h faces (sin h, 0, cos h)), and the hips hang below
// it with their position and rotation relative to it, so every joint's
// world transform is the one of `motion`. Errors (naming `file`): a name
// that is empty, holds a space or a control character, or is already a
// joint's; headings that are not one finite value per frame; a motion
// whose root has no position channels.
[[nodiscard]] Result<Motion> with_root_bone(const Motion& motion, const std::string& name,
                                            std::span<const float> headings,
                                            const std::string& file);

}  // namespace fg
