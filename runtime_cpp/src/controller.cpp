#include "controller.h"

#include <cstring>
#include <mutex>

#include <onnxruntime_c_api.h>

#include "error.h"
#include "tombstone.h"

namespace swk {

static const OrtApi* g_ort = nullptr;
static OrtMemoryInfo* g_cpu = nullptr;

// The OrtEnv lives exactly as long as some controller does. ONNX Runtime starts a thread inside
// CreateEnv; an environment left alive until exit races that thread against ONNX Runtime's own static
// destructors (ASan saw a heap-use-after-free at exit). Releasing it with the last controller joins
// that thread while everything is still alive, and leaves nothing behind after the last release.
static std::mutex g_env_mutex;
static OrtEnv* g_env = nullptr;
static int g_env_users = 0;

// API table and CPU memory info: process-wide, created once, hold no threads.
static void ort_api_init() {
  static std::once_flag once;
  static std::string init_error;
  std::call_once(once, [] {
    const OrtApiBase* base = OrtGetApiBase();
    g_ort = base ? base->GetApi(ORT_API_VERSION) : nullptr;
    if (!g_ort) {
      init_error = "ONNX Runtime library does not provide API version " + std::to_string(ORT_API_VERSION);
      return;
    }
    if (OrtStatus* st = g_ort->CreateCpuMemoryInfo(OrtArenaAllocator, OrtMemTypeDefault, &g_cpu)) {
      init_error = g_ort->GetErrorMessage(st);
      g_ort->ReleaseStatus(st);
      g_cpu = nullptr;
    }
  });
  if (!g_cpu) fail(SWK_RUNTIME_ERROR, "cannot initialise ONNX Runtime: " + init_error);
}

static OrtEnv* env_acquire() {
  ort_api_init();
  std::lock_guard<std::mutex> lock(g_env_mutex);
  if (!g_env) {
    if (OrtStatus* st = g_ort->CreateEnv(ORT_LOGGING_LEVEL_FATAL, "swimkit", &g_env)) {
      std::string msg = std::string("cannot create the ONNX Runtime environment: ") + g_ort->GetErrorMessage(st);
      g_ort->ReleaseStatus(st);
      g_env = nullptr;
      fail(SWK_RUNTIME_ERROR, msg);
    }
  }
  ++g_env_users;
  return g_env;
}

static void env_release() {
  std::lock_guard<std::mutex> lock(g_env_mutex);
  if (--g_env_users == 0) {
    g_ort->ReleaseEnv(g_env);
    g_env = nullptr;
  }
}

// Turns an OrtStatus into our error, releasing it.
static void ort_check(OrtStatus* st, swk_status code, const char* what) {
  if (!st) return;
  std::string msg = std::string(what) + ": " + g_ort->GetErrorMessage(st);
  g_ort->ReleaseStatus(st);
  fail(code, msg);
}

// AllocatorFree reports a status too; a failure to free leaves nothing to do but drop it.
static void ort_free(OrtAllocator* a, void* p) {
  if (OrtStatus* st = g_ort->AllocatorFree(a, p)) g_ort->ReleaseStatus(st);
}

struct IoInfo {
  std::string name;
  ONNXTensorElementDataType type;
  std::vector<int64_t> dims;
};

static std::vector<IoInfo> session_io(OrtSession* s, bool inputs) {
  OrtAllocator* alloc = nullptr;
  ort_check(g_ort->GetAllocatorWithDefaultOptions(&alloc), SWK_RUNTIME_ERROR, "allocator");
  size_t n = 0;
  ort_check(inputs ? g_ort->SessionGetInputCount(s, &n) : g_ort->SessionGetOutputCount(s, &n), SWK_MODEL_ERROR,
            "io count");
  std::vector<IoInfo> out;
  for (size_t i = 0; i < n; i++) {
    char* name = nullptr;
    ort_check(inputs ? g_ort->SessionGetInputName(s, i, alloc, &name) : g_ort->SessionGetOutputName(s, i, alloc, &name),
              SWK_MODEL_ERROR, "io name");
    IoInfo io;
    io.name = name;
    ort_free(alloc, name);
    OrtTypeInfo* ti = nullptr;
    ort_check(inputs ? g_ort->SessionGetInputTypeInfo(s, i, &ti) : g_ort->SessionGetOutputTypeInfo(s, i, &ti),
              SWK_MODEL_ERROR, "io type");
    const OrtTensorTypeAndShapeInfo* tsi = nullptr;
    OrtStatus* st = g_ort->CastTypeInfoToTensorInfo(ti, &tsi);
    size_t rank = 0;
    io.type = ONNX_TENSOR_ELEMENT_DATA_TYPE_UNDEFINED;
    if (!st && tsi) {
      st = g_ort->GetTensorElementType(tsi, &io.type);
      if (!st) st = g_ort->GetDimensionsCount(tsi, &rank);
      if (!st && rank <= 8) {
        io.dims.resize(rank);
        st = g_ort->GetDimensions(tsi, io.dims.data(), rank);
      }
    }
    g_ort->ReleaseTypeInfo(ti);
    ort_check(st, SWK_MODEL_ERROR, "io shape");
    if (!tsi) fail(SWK_MODEL_ERROR, "'" + io.name + "' is not a tensor");
    out.push_back(io);
  }
  return out;
}

static MetadataMap session_metadata(OrtSession* s) {
  OrtAllocator* alloc = nullptr;
  ort_check(g_ort->GetAllocatorWithDefaultOptions(&alloc), SWK_RUNTIME_ERROR, "allocator");
  OrtModelMetadata* md = nullptr;
  ort_check(g_ort->SessionGetModelMetadata(s, &md), SWK_MODEL_ERROR, "metadata");
  MetadataMap out;
  char** keys = nullptr;
  int64_t nkeys = 0;
  OrtStatus* st = g_ort->ModelMetadataGetCustomMetadataMapKeys(md, alloc, &keys, &nkeys);
  for (int64_t i = 0; !st && i < nkeys; i++) {
    char* value = nullptr;
    st = g_ort->ModelMetadataLookupCustomMetadataMap(md, alloc, keys[i], &value);
    if (!st && value) {
      out[keys[i]] = value;
      ort_free(alloc, value);
    }
  }
  for (int64_t i = 0; keys && i < nkeys; i++) ort_free(alloc, keys[i]);
  if (keys) ort_free(alloc, keys);
  g_ort->ReleaseModelMetadata(md);
  ort_check(st, SWK_MODEL_ERROR, "metadata");
  return out;
}

// The tensor side of the contract: exact names, float32, rank 2, dynamic batch, widths from the layouts.
static void check_io(const std::vector<IoInfo>& ios, const std::vector<std::pair<std::string, int>>& want,
                     const char* what) {
  if (ios.size() != want.size())
    fail(SWK_MODEL_ERROR, std::string("model has ") + std::to_string(ios.size()) + " " + what + "s, the contract wants " +
                              std::to_string(want.size()));
  for (const auto& w : want) {
    const IoInfo* io = nullptr;
    for (const IoInfo& i : ios)
      if (i.name == w.first) io = &i;
    if (!io) fail(SWK_MODEL_ERROR, std::string("missing ") + what + " '" + w.first + "'");
    if (io->type != ONNX_TENSOR_ELEMENT_DATA_TYPE_FLOAT) fail(SWK_MODEL_ERROR, "'" + w.first + "' must be float32");
    if (io->dims.size() != 2) fail(SWK_MODEL_ERROR, "'" + w.first + "' must be rank 2 [batch, width]");
    if (io->dims[0] >= 0) fail(SWK_MODEL_ERROR, "'" + w.first + "' axis 0 must be the dynamic batch axis");
    if (io->dims[1] != w.second)
      fail(SWK_MODEL_ERROR, "'" + w.first + "' width " + std::to_string(io->dims[1]) + " differs from its layout's " +
                                std::to_string(w.second));
  }
}

static void controller_bind_contract(swk_controller* c, OrtSession* s) {
  c->metadata = session_metadata(s);
  spec_parse(c->metadata, &c->spec);
  const ControllerSpec& sp = c->spec;
  if (sp.kind == SWK_KIND_GAIT_POLICY)
    fail(SWK_UNSUPPORTED, "gait policies need the simulator (their action drives the swimmer's joint servos in "
                          "swimkit.simulate); the runtime steps direct-distillation and motion-matching controllers");
  std::vector<std::pair<std::string, int>> in = {{"state", sp.state.width}, {"control", sp.control.width}};
  std::vector<std::pair<std::string, int>> out = {{"next_state", sp.state.width}};
  if (sp.recurrent.width) {
    in.push_back({"recurrent_in", sp.recurrent.width});
    out.push_back({"recurrent_out", sp.recurrent.width});
  }
  if (sp.kind == SWK_KIND_MOTION_MATCHING) out.push_back({"future_trajectory", 4 * (int)sp.future_times.size()});
  check_io(session_io(s, true), in, "input");
  check_io(session_io(s, false), out, "output");
  for (auto& p : in) c->input_names.push_back(p.first);
  for (auto& p : out) c->output_names.push_back(p.first);
  for (auto& n : c->input_names) c->input_ptrs.push_back(n.c_str());
  for (auto& n : c->output_names) c->output_ptrs.push_back(n.c_str());
  c->output_state = 0;
  c->output_recurrent = sp.recurrent.width ? 1 : -1;
  c->output_trajectory = sp.kind == SWK_KIND_MOTION_MATCHING ? (int)out.size() - 1 : -1;
}

// Holds one environment reference for the scope unless released to a controller.
struct EnvRef {
  OrtEnv* env = env_acquire();
  bool owned = true;
  ~EnvRef() {
    if (owned) env_release();
  }
};

void controller_create(const void* data, size_t size, const swk_controller_options* options, swk_controller** out) {
  if (size < 16) fail(SWK_MODEL_ERROR, "model data is truncated");
  if (size > (size_t)SWK_MAX_MODEL_BYTES)
    fail(SWK_MODEL_ERROR, "model data larger than SWK_MAX_MODEL_BYTES (" + std::to_string(SWK_MAX_MODEL_BYTES) + " bytes)");
  int threads = options ? options->intra_op_threads : 0;
  if (threads < 0 || threads > SWK_MAX_INTRA_OP_THREADS)
    fail(SWK_INVALID_ARGUMENT, "intra_op_threads must be in [0, SWK_MAX_INTRA_OP_THREADS = 256]");
  EnvRef env;
  OrtSessionOptions* so = nullptr;
  ort_check(g_ort->CreateSessionOptions(&so), SWK_RUNTIME_ERROR, "session options");
  OrtStatus* st = g_ort->SetIntraOpNumThreads(so, threads == 0 ? 1 : threads);
  if (!st) st = g_ort->SetInterOpNumThreads(so, 1);
  if (!st) st = g_ort->SetSessionGraphOptimizationLevel(so, ORT_ENABLE_ALL);
  // No spinning worker threads: a game frame should not have the runtime burning idle cores.
  if (!st) st = g_ort->AddSessionConfigEntry(so, "session.intra_op.allow_spinning", "0");
  OrtSession* session = nullptr;
  if (!st) st = g_ort->CreateSessionFromArray(env.env, data, size, so, &session);
  g_ort->ReleaseSessionOptions(so);
  ort_check(st, SWK_MODEL_ERROR, "ONNX Runtime rejected the model");
  swk_controller* c = new swk_controller();
  c->magic = CONTROLLER_LIVE;
  c->session = session;
  try {
    controller_bind_contract(c, session);
  } catch (...) {
    g_ort->ReleaseSession(session);
    delete c;
    throw;
  }
  env.owned = false;  // the controller's reference now; controller_release gives it back
  *out = c;
}

void controller_retain(swk_controller* c) { c->refs.fetch_add(1); }

void controller_release(swk_controller* c) {
  if (!c) return;
  if (c->refs.fetch_sub(1) == 1) {
    if (c->session) g_ort->ReleaseSession(c->session);
    tombstone(c, CONTROLLER_DEAD);
    env_release();
  }
}

uint32_t controller_capabilities(const ControllerSpec& sp) {
  // Both kinds take a direction, so goals and paths work through it; motion matching's desired
  // trajectory carries a speed, and so does a desired_speed control slice (contract 3).
  uint32_t caps = SWK_CAP_DIRECTION | SWK_CAP_GOAL | SWK_CAP_PATH;
  if (sp.kind == SWK_KIND_MOTION_MATCHING || sp.c_speed >= 0) caps |= SWK_CAP_SPEED;
  return caps;
}

void binding_release(InferenceBinding* b) {
  for (OrtValue*& v : b->inputs) {
    if (v) g_ort->ReleaseValue(v);
    v = nullptr;
  }
  for (OrtValue*& v : b->outputs) {
    if (v) g_ort->ReleaseValue(v);
    v = nullptr;
  }
  b->batch = -1;
}

static OrtValue* tensor(float* data, int batch, int width) {
  int64_t shape[2] = {batch, width};
  OrtValue* v = nullptr;
  ort_check(g_ort->CreateTensorWithDataAsOrtValue(g_cpu, data, (size_t)batch * width * sizeof(float), shape, 2,
                                                  ONNX_TENSOR_ELEMENT_DATA_TYPE_FLOAT, &v),
            SWK_RUNTIME_ERROR, "tensor");
  return v;
}

void controller_run(swk_controller* c, InferenceBinding* b, int batch, float* state, float* control, float* recurrent,
                    float* next_state, float* recurrent_out, float* trajectory) {
  const ControllerSpec& sp = c->spec;
  const void* keys[6] = {state, control, recurrent, next_state, recurrent_out, trajectory};
  if (b->batch != batch || std::memcmp(keys, b->keys, sizeof(keys)) != 0) {
    binding_release(b);
    b->inputs[0] = tensor(state, batch, sp.state.width);
    b->inputs[1] = tensor(control, batch, sp.control.width);
    b->input_count = 2;
    if (sp.recurrent.width) b->inputs[b->input_count++] = tensor(recurrent, batch, sp.recurrent.width);
    b->outputs[0] = tensor(next_state, batch, sp.state.width);
    b->output_count = 1;
    if (c->output_recurrent >= 0) b->outputs[b->output_count++] = tensor(recurrent_out, batch, sp.recurrent.width);
    if (c->output_trajectory >= 0)
      b->outputs[b->output_count++] = tensor(trajectory, batch, 4 * (int)sp.future_times.size());
    b->batch = batch;
    std::memcpy(b->keys, keys, sizeof(keys));
  }
  ort_check(g_ort->Run(c->session, nullptr, c->input_ptrs.data(), b->inputs, b->input_count, c->output_ptrs.data(),
                       b->output_count, b->outputs),
            SWK_RUNTIME_ERROR, "inference failed");
}

}  // namespace swk
