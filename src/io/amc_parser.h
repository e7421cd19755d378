// Acclaim AMC: the motion file, read against the rig of its ASF. Private
// to fatgraph::core; asf_amc_reader.h is the public interface.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "asf_parser.h"
#include "fatgraph/core/error.h"
#include "fatgraph/core/motion.h"

namespace fg::acclaim {

// Appends the AMC text's frames to `motion` (whose skeleton is rig.skeleton
// and whose frame time is set); `name` names the errors (with their lines).
Status parse_amc(std::string_view text, const std::string& name, const AsfData& asf, const Rig& rig,
                 Motion& motion);

}  // namespace fg::acclaim
