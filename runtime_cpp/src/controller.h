// A loaded controller: the ONNX Runtime session, its contract spec and its feasible domain.
#pragma once
#include <atomic>
#include <string>
#include <vector>

#include "domain.h"
#include "metadata.h"

struct OrtSession;
struct OrtValue;

struct swk_controller {
  uint32_t magic = 0;  // swk::CONTROLLER_LIVE until the last reference goes, then a tombstone
  std::atomic<bool> caller_released{false};
  swk_controller* next_dead = nullptr;
  swk::ControllerSpec spec;
  swk::MetadataMap metadata;
  swk::Domain domain;
  bool has_domain = false;
  OrtSession* session = nullptr;
  // Input and output names in the order the runtime binds them; absent optional ones are left out.
  std::vector<std::string> input_names, output_names;
  std::vector<const char*> input_ptrs, output_ptrs;
  int output_state = -1, output_recurrent = -1, output_trajectory = -1;
  // The caller's reference plus one per world swimmer group using it.
  std::atomic<int> refs{1};
};

namespace swk {

enum { INPUT_STATE = 0, INPUT_CONTROL = 1, INPUT_RECURRENT = 2 };
enum : uint32_t { CONTROLLER_LIVE = 0x53574B43u, CONTROLLER_DEAD = 0x44454144u };

void controller_create(const void* data, size_t size, const swk_controller_options* options,
                       swk_controller** out);
void controller_retain(swk_controller* c);
// Drops one reference; the last one releases the session and leaves a tombstone (never freed, so a
// stale handle reads valid memory).
void controller_release(swk_controller* c);
// SWK_CAP_* bits from the controller's inputs.
uint32_t controller_capabilities(const ControllerSpec& sp);

// Tensors bound to caller buffers for one batch size. Rebuilt only when the batch or the buffers change,
// so a steady-state step allocates nothing on our side.
struct InferenceBinding {
  int batch = -1;
  const void* keys[6] = {};
  OrtValue* inputs[3] = {};
  OrtValue* outputs[3] = {};
  int input_count = 0, output_count = 0;
};

void binding_release(InferenceBinding* b);
// Runs one batched inference: buffers are [batch][width] each; recurrent/trajectory may be null when
// the controller has none.
void controller_run(swk_controller* c, InferenceBinding* b, int batch, float* state, float* control,
                    float* recurrent, float* next_state, float* recurrent_out, float* trajectory);

}  // namespace swk
