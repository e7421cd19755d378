// libFuzzer entry for the event scripts (issue 20): any bytes given to the
// synth script parser and to the viewer's must give events or one error
// naming a line, never a crash, hang or huge allocation; every parsed time
// and value is finite.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "fatgraph/offline/synthesize.h"
#include "viewer_script.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (auto events = fg::parse_script(text, "fuzz.txt")) {
    for (const fg::ScriptEvent& e : *events) {
      if (!std::isfinite(e.time)) std::abort();
      for (const float w : e.weights)
        if (!std::isfinite(w)) std::abort();
    }
  } else if (events.error().line < 1) {
    std::abort();  // an error names its line
  }
  if (auto events = fg::viewer::parse_viewer_script(text, "fuzz.txt")) {
    for (const fg::viewer::ViewerEvent& e : *events)
      if (!std::isfinite(e.time) || !std::isfinite(e.a) || !std::isfinite(e.b) ||
          !std::isfinite(e.c))
        std::abort();
  } else if (events.error().line < 1) {
    std::abort();
  }
  return 0;
}
