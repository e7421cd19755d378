// libFuzzer entry: any bytes given to the BVH parser must give a Motion that
// validates or an Error — never a crash, hang, or huge allocation.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fatgraph/io/bvh_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fg::BvhReadOptions options;
  options.fps_if_unknown = 30.0;
  auto motion = fg::parse_bvh(text, "fuzz.bvh", options);
  if (motion) {
    const fg::Status valid = fg::validate_motion(*motion);
    if (!valid) {
      std::fprintf(stderr, "accepted an invalid motion: %s\n", valid.error().message.c_str());
      std::abort();
    }
  }
  if (!motion && motion.error().message.empty()) std::abort();
  return 0;
}
