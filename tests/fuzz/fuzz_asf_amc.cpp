// libFuzzer entry for the Acclaim reader. The input is an ASF and an AMC
// joined by a NUL byte (no NUL: the whole input is the AMC, read against a
// small fixed skeleton), so both parsers and their interplay get fuzzed.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fatgraph/io/asf_amc_reader.h"

namespace {
constexpr std::string_view kAsf =
    ":version 1.10\n:name fuzz\n:units\n  mass 1.0\n  length 0.45\n  angle deg\n:root\n"
    "  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n:bonedata\n"
    "  begin\n    id 1\n    name lfemur\n    direction 0 -1 0\n    length 7\n    axis 0 0 20 XYZ\n"
    "    dof rx ry rz\n    limits (-160 20) (-70 70) (-60 70)\n  end\n"
    "  begin\n    id 2\n    name ltibia\n    direction 0 -1 0\n    length 7\n    axis 0 0 20 XYZ\n"
    "    dof rx\n    limits (-10 170)\n  end\n:hierarchy\n  begin\n    root lfemur\n"
    "    lfemur ltibia\n  end\n";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = all.find('\0');
  const std::string_view asf = nul == std::string_view::npos ? kAsf : all.substr(0, nul);
  const std::string_view amc = nul == std::string_view::npos ? all : all.substr(nul + 1);
  auto clip = fg::parse_asf_amc(asf, "fuzz.asf", amc, "fuzz_120.amc");
  if (clip && !fg::validate_motion(clip->motion).ok()) std::abort();
  if (!clip && clip.error().message.empty()) std::abort();
  return 0;
}
