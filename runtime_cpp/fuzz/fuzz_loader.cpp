// libFuzzer: arbitrary bytes as a model, then as domain data for a valid model. Any crash, leak or
// sanitizer report is a finding; error statuses are the expected outcome.
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <string>
#include <vector>

#include "swimkit/swimkit.h"

static swk_controller* g_valid = nullptr;

// Releasing the last controller at exit also releases ONNX Runtime's environment (and joins its thread).
static void release_valid() {
  swk_controller_release(g_valid);
  g_valid = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* dir = getenv("SWK_FUZZ_MODELS");
  std::string path = std::string(dir ? dir : "build/runtime/models") + "/tiny.onnx";
  if (swk_controller_load_file(path.c_str(), nullptr, &g_valid) != SWK_OK) {
    fprintf(stderr, "fuzz_loader: %s\n", swk_last_error_message());
    abort();
  }
  atexit(release_valid);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  // The first byte picks the target so one corpus exercises both parsers.
  const uint8_t* body = data + 1;
  const size_t n = size - 1;
  if (data[0] & 1) {
    swk_controller* c = nullptr;
    // Mutated metadata may name a domain file: load without it rather than stop at that check.
    const swk_controller_options opt = {1, 1, nullptr, 0};
    swk_status s = swk_controller_load_memory(body, n, &opt, &c);
    if (s == SWK_OK) {
      swk_controller_info info;
      swk_controller_get_info(c, &info);
      swk_world* w = nullptr;
      swk_world_create(&w);
      swk_swimmer_desc d = {{0, 0, 0}, nullptr, 0, nullptr, 0};
      swk_id id;
      swk_pose2 p;
      if (swk_world_add_swimmer(w, c, &d, &id) == SWK_OK && swk_world_step(w, 1.f / 30.f) == SWK_OK &&
          swk_swimmer_get_root(w, id, &p) == SWK_OK &&
          !(fabsf(p.x) <= SWK_POSITION_LIMIT && fabsf(p.y) <= SWK_POSITION_LIMIT && fabsf(p.heading) <= 3.1416f))
        abort();  // a model's output never reaches a read-back unbounded
      swk_world_release(w);
      swk_controller_release(c);
    } else if (c != nullptr || swk_last_error_message()[0] == '\0') {
      abort();  // a failure must leave no handle and must say why
    }
  } else {
    swk_status s = swk_controller_load_domain_memory(g_valid, body, n);
    if (s != SWK_OK && swk_last_error_message()[0] == '\0') abort();
  }
  return 0;
}
