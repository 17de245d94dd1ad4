// libFuzzer: the runtime's own contract parsers without ONNX Runtime in the loop (so millions of
// executions fit in minutes): metadata text as "key=value" lines, and SWKD domain data.
#include <stdint.h>
#include <stdlib.h>

#include <string>

#include "domain.h"
#include "error.h"
#include "metadata.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  try {
    if (data[0] & 1) {
      swk::MetadataMap meta;
      std::string text((const char*)data + 1, size - 1);
      size_t start = 0;
      while (start < text.size()) {
        size_t end = text.find('\n', start);
        if (end == std::string::npos) end = text.size();
        std::string line = text.substr(start, end - start);
        size_t eq = line.find('=');
        if (eq != std::string::npos) meta[line.substr(0, eq)] = line.substr(eq + 1);
        start = end + 1;
      }
      swk::ControllerSpec spec;
      swk::spec_parse(meta, &spec);
      if (spec.state.width <= 0 || spec.links.empty()) abort();  // accepted specs must be usable
    } else {
      swk::Domain d;
      swk::domain_parse(data + 2, size - 2, data[1], &d);
      std::vector<float> x(d.features, 0.5f), scratch(swk::domain_scratch_size(d));
      int hint = 0;
      swk::domain_project(d, x.data(), &hint, scratch.data());
    }
  } catch (const swk::Error& e) {
    if (e.message.empty()) abort();
  }
  return 0;
}
