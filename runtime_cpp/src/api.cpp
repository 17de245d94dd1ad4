// The C ABI: argument checks, then the internals, all inside swk::guard so nothing escapes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "error.h"
#include "kinematics.h"
#include "world.h"

using namespace swk;

namespace {

void need(const void* p, const char* name) {
  if (!p) fail(SWK_INVALID_ARGUMENT, std::string(name) + " is null");
}

swk_world* need_world(const swk_world* w) {
  need(w, "world");
  if (w->magic != WORLD_LIVE) fail(SWK_INVALID_ARGUMENT, "world was released");
  return const_cast<swk_world*>(w);
}

swk_controller* need_controller(const swk_controller* c) {
  need(c, "controller");
  if (c->magic != CONTROLLER_LIVE || c->caller_released.load()) fail(SWK_INVALID_ARGUMENT, "controller was released");
  return const_cast<swk_controller*>(c);
}

void need_finite(float v, const char* name) {
  if (!std::isfinite(v)) fail(SWK_INVALID_ARGUMENT, std::string(name) + " is NaN or infinite");
}

// Goals and path points live where roots may: within SWK_POSITION_LIMIT (distances to them stay finite).
void need_position(float v, const char* name) {
  need_finite(v, name);
  if (std::fabs(v) > SWK_POSITION_LIMIT) fail(SWK_INVALID_ARGUMENT, std::string(name) + " beyond SWK_POSITION_LIMIT (1e6 m)");
}

void need_speed(float v) {
  need_finite(v, "speed");
  if (v < 0.f || v > SWK_MAX_SPEED) fail(SWK_INVALID_ARGUMENT, "speed must be in [0, SWK_MAX_SPEED = 100] m/s");
}

// A direction (or normal) of at least SWK_MIN_DIRECTION_LENGTH; returns its length.
float need_direction(float x, float y, const char* name) {
  need_finite(x, name);
  need_finite(y, name);
  const float m = std::sqrt(x * x + y * y);
  if (!(m >= SWK_MIN_DIRECTION_LENGTH) || !std::isfinite(m))
    fail(SWK_INVALID_ARGUMENT, std::string(name) + " must be at least SWK_MIN_DIRECTION_LENGTH (1e-6) long and finite");
  return m;
}

struct File {
  FILE* f = nullptr;
  ~File() {
    if (f) std::fclose(f);
  }
};

// A whole file, read in bounded chunks: a special file that does not end (/dev/zero) or reports no size
// stops at SWK_MAX_MODEL_BYTES, one that cannot be read (/proc/self/mem) fails; both name the path.
std::vector<char> file_read(const char* path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(SWK_IO_ERROR, std::string("'") + path + "' is a directory, not a file");
  File file;
  file.f = std::fopen(path, "rb");
  if (!file.f) fail(SWK_IO_ERROR, std::string("cannot open '") + path + "'");
  std::vector<char> data;
  const size_t chunk = 1 << 16;
  while (true) {
    if (data.size() >= (size_t)SWK_MAX_MODEL_BYTES) {
      // One byte more tells a file of exactly the limit from a longer one.
      char extra;
      if (std::fread(&extra, 1, 1, file.f) == 1)
        fail(SWK_IO_ERROR, std::string("'") + path + "' is larger than SWK_MAX_MODEL_BYTES (" +
                               std::to_string(SWK_MAX_MODEL_BYTES) + " bytes)");
      break;
    }
    const size_t at = data.size(), want = std::min(chunk, (size_t)SWK_MAX_MODEL_BYTES - at);
    data.resize(at + want);
    const size_t got = std::fread(data.data() + at, 1, want, file.f);
    data.resize(at + got);
    if (got < want) break;
  }
  if (std::ferror(file.f)) fail(SWK_IO_ERROR, std::string("cannot read '") + path + "'");
  return data;
}

void check_params(const swk_school_params* p) {
  need(p, "params");
  const float v[] = {p->neighbor_radius, p->separation_radius, p->avoid_distance, p->speed, p->w_separation,
                     p->w_alignment, p->w_cohesion, p->w_goal, p->w_avoid};
  for (float x : v) {
    need_finite(x, "school parameter");
    if (x < 0.f) fail(SWK_INVALID_ARGUMENT, "school parameters must not be negative");
  }
  if (!(p->neighbor_radius > SWK_MIN_DISTANCE && p->avoid_distance > SWK_MIN_DISTANCE))
    fail(SWK_INVALID_ARGUMENT, "neighbor_radius and avoid_distance must exceed SWK_MIN_DISTANCE (0.001 m)");
  need_speed(p->speed);
}

// A 0/1 switch, and a finite value in [lo, hi] (`range` names the interval in the message).
void need_flag(int32_t v, const char* name) {
  if (v != 0 && v != 1) fail(SWK_INVALID_ARGUMENT, std::string(name) + " must be 0 or 1");
}
void need_in(float v, float lo, float hi, const char* name, const char* range) {
  need_finite(v, name);
  if (!(v >= lo && v <= hi)) fail(SWK_INVALID_ARGUMENT, std::string(name) + " must be in " + range);
}

void check_body(const swk_body_steering* b) {
  need(b, "body");
  need_flag(b->enabled, "body.enabled");
  need_flag(b->resolve, "body.resolve");
  need_in(b->clearance, 0.f, SWK_MAX_AVOID_DISTANCE, "clearance", "[0, SWK_MAX_AVOID_DISTANCE = 1000] m");
  need_in(b->lookahead, 0.f, SWK_MAX_LOOKAHEAD, "lookahead", "[0, SWK_MAX_LOOKAHEAD = 10] s");
  need_in(b->turn_limit, 0.f, 3.14159265f, "turn_limit", "[0, pi]");
}

void check_follow(const swk_path_following* f) {
  need(f, "follow");
  need_flag(f->enabled, "follow.enabled");
  need_in(f->lookahead, 0.f, SWK_MAX_LOOKAHEAD, "lookahead", "[0, SWK_MAX_LOOKAHEAD = 10] s");
  need_in(f->lane, 0.f, SWK_MAX_AVOID_DISTANCE, "lane", "[0, SWK_MAX_AVOID_DISTANCE = 1000] m");
  need_in(f->catch_up, 1.f, SWK_MAX_CATCH_UP, "catch_up", "[1, SWK_MAX_CATCH_UP = 2]");
}

void check_path(const float* xy, size_t n) {
  need(xy, "xy");
  if (n == 0 || n > SWK_MAX_PATH_POINTS)
    fail(SWK_INVALID_ARGUMENT, "a path has 1 to SWK_MAX_PATH_POINTS (" + std::to_string(SWK_MAX_PATH_POINTS) + ") points");
  for (size_t i = 0; i < 2 * n; i++) need_position(xy[i], "path point");
}

// The one size-query convention: *count gets the n needed; a NULL out asks for that only (true: nothing to
// copy); a short buffer fails and names the size it needs.
bool size_query(const void* out, size_t capacity, size_t* count, size_t n) {
  if (count) *count = n;
  if (!out) {
    if (!count) fail(SWK_INVALID_ARGUMENT, "out and count are both null");
    return true;
  }
  if (capacity < n)
    fail(SWK_INVALID_ARGUMENT, "buffer holds " + std::to_string(capacity) + ", needs " + std::to_string(n));
  return false;
}

template <class T>
void write_out(T* out, size_t capacity, size_t* count, const T* src, size_t n) {
  if (size_query(out, capacity, count, n)) return;
  if (n) std::memcpy(out, src, n * sizeof(T));
}

// A caller array of exactly `want` finite floats within `limit`, or none (NULL with count 0).
void check_array(const float* v, size_t count, int want, const char* name, float limit) {
  if (!v) {
    if (count) fail(SWK_INVALID_ARGUMENT, std::string(name) + " is null but its count is " + std::to_string(count));
    return;
  }
  if (count != (size_t)want)
    fail(SWK_INVALID_ARGUMENT, std::string(name) + " has " + std::to_string(count) + " floats, the controller wants " +
                                   std::to_string(want));
  for (int i = 0; i < want; i++) {
    need_finite(v[i], name);
    if (std::fabs(v[i]) > limit) fail(SWK_INVALID_ARGUMENT, std::string(name) + " has a value beyond its bound");
  }
}

swk_swimmer_desc desc_from(const swk_swimmer_desc* d, const ControllerSpec& sp) {
  need(d, "desc");
  need_finite(d->pose.x, "pose.x");
  need_finite(d->pose.y, "pose.y");
  need_finite(d->pose.heading, "pose.heading");
  if (std::fabs(d->pose.x) > SWK_POSITION_LIMIT || std::fabs(d->pose.y) > SWK_POSITION_LIMIT)
    fail(SWK_INVALID_ARGUMENT, "pose beyond SWK_POSITION_LIMIT (1e6 m)");
  check_array(d->initial_state, d->initial_state_count, sp.state.width, "initial_state", SWK_STATE_LIMIT);
  check_array(d->initial_recurrent, d->initial_recurrent_count, sp.recurrent.width, "initial_recurrent", INFINITY);
  swk_swimmer_desc out = *d;
  out.pose.heading = wrap_angle(d->pose.heading);
  return out;
}

// Writes one value per swimmer of every group, in group order.
template <class T, class Value>
swk_status gather(const swk_world* cw, T* out, size_t capacity, size_t* count, Value value) {
  return guard([&] {
    const swk_world* w = need_world(cw);
    size_t n = 0;
    for (const Group& g : w->groups) n += g.ids.size();
    if (size_query(out, capacity, count, n)) return;
    for (const Group& g : w->groups)
      for (size_t i = 0; i < g.ids.size(); i++) *out++ = value(w, g, i);
  });
}

swk_controller_options options_from(const swk_controller_options* o) {
  swk_controller_options out{};
  if (o) out = *o;
  if (out.domain_data == nullptr && out.domain_size != 0)
    fail(SWK_INVALID_ARGUMENT, "options.domain_data is null but domain_size is not 0");
  return out;
}

void controller_domain(swk_controller* c, const void* data, size_t size) {
  Domain d;
  domain_parse(data, size, c->spec.state.width, &d);
  c->domain = std::move(d);
  c->has_domain = true;
}

// Loads the domain a model names (or the caller's bytes); releases the controller on any failure.
void controller_finish(swk_controller* c, const swk_controller_options& o, const char* model_path) {
  try {
    if (o.domain_data) {
      controller_domain(c, o.domain_data, o.domain_size);
    } else if (!c->spec.domain_file.empty()) {
      if (model_path) {
        std::string dir(model_path);
#ifdef _WIN32
        const char* separators = "/\\";  // Windows paths may use either
#else
        const char* separators = "/";     // elsewhere a backslash is part of a file name
#endif
        size_t cut = dir.find_last_of(separators);
        std::string side = (cut == std::string::npos ? std::string() : dir.substr(0, cut + 1)) + c->spec.domain_file;
        std::error_code ec;
        if (std::filesystem::exists(side, ec) || !o.allow_missing_domain) {
          if (!std::filesystem::exists(side, ec))
            fail(SWK_IO_ERROR, "the model's domain file '" + side + "' is missing: copy it next to the model, or "
                               "set options.allow_missing_domain to load without projection");
          std::vector<char> dd = file_read(side.c_str());
          controller_domain(c, dd.data(), dd.size());
        }
      } else if (!o.allow_missing_domain) {
        fail(SWK_INVALID_ARGUMENT, "the model names domain file '" + c->spec.domain_file + "': pass its bytes in "
                                   "options.domain_data, or set options.allow_missing_domain");
      }
    }
  } catch (...) {
    controller_release(c);
    throw;
  }
}

}  // namespace

extern "C" {

uint32_t swk_api_version(void) { return SWK_API_VERSION; }
const char* swk_last_error_message(void) { return error_message(); }

const char* swk_status_string(swk_status s) {
  switch (s) {
    case SWK_OK: return "ok";
    case SWK_INVALID_ARGUMENT: return "invalid argument";
    case SWK_NOT_FOUND: return "not found";
    case SWK_IO_ERROR: return "io error";
    case SWK_MODEL_ERROR: return "model error";
    case SWK_UNSUPPORTED: return "unsupported";
    case SWK_RUNTIME_ERROR: return "runtime error";
    case SWK_CAPACITY: return "capacity";
    case SWK_INTERNAL: return "internal error";
  }
  return "unknown status";
}

swk_status swk_noop(int32_t value) {
  return guard([&] {
    if (value < 0) fail(SWK_INVALID_ARGUMENT, "value is negative");
  });
}

swk_school_params swk_school_params_default(void) {
  swk_school_params p;
  p.neighbor_radius = 1.0f;
  p.separation_radius = 0.4f;
  p.avoid_distance = 1.0f;
  p.speed = 0.5f;
  p.w_separation = 1.5f;
  p.w_alignment = 1.0f;
  p.w_cohesion = 0.6f;
  p.w_goal = 0.8f;
  p.w_avoid = 3.0f;
  return p;
}

swk_body_steering swk_body_steering_default(void) {
  swk_body_steering b;
  b.enabled = 1;
  b.clearance = 0.15f;
  b.lookahead = 1.5f;
  b.turn_limit = 1.2f;
  b.resolve = 1;
  return b;
}

swk_path_following swk_path_following_default(void) {
  swk_path_following f;
  f.enabled = 1;
  f.lookahead = 4.0f;
  f.lane = 0.0f;
  f.catch_up = 1.3f;
  return f;
}

swk_status swk_controller_load_memory(const void* data, size_t size, const swk_controller_options* options,
                                      swk_controller** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    need(data, "data");
    const swk_controller_options o = options_from(options);
    swk_controller* c = nullptr;
    controller_create(data, size, &o, &c);
    controller_finish(c, o, nullptr);
    *out = c;
  });
}

swk_status swk_controller_load_file(const char* path, const swk_controller_options* options, swk_controller** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    need(path, "path");
    const swk_controller_options o = options_from(options);
    std::vector<char> data = file_read(path);
    swk_controller* c = nullptr;
    controller_create(data.data(), data.size(), &o, &c);
    controller_finish(c, o, path);
    *out = c;
  });
}

void swk_controller_release(swk_controller* c) {
  guard([&] {
    // Only the caller's own reference, once: a second release (or one of a tombstone) does nothing.
    if (!c || c->magic != CONTROLLER_LIVE || c->caller_released.exchange(true)) return;
    controller_release(c);
  });
}

swk_status swk_controller_load_domain_memory(swk_controller* c, const void* data, size_t size) {
  return guard([&] {
    need_controller(c);
    need(data, "data");
    controller_domain(c, data, size);
  });
}

swk_status swk_controller_load_domain_file(swk_controller* c, const char* path) {
  return guard([&] {
    need_controller(c);
    need(path, "path");
    std::vector<char> data = file_read(path);
    controller_domain(c, data.data(), data.size());
  });
}

swk_status swk_controller_get_info(const swk_controller* c, swk_controller_info* out) {
  return guard([&] {
    need_controller(c);
    need(out, "out");
    const ControllerSpec& s = c->spec;
    out->contract_version = (uint32_t)s.contract_version;
    out->kind = s.kind;
    out->state_dim = (uint32_t)s.state.width;
    out->control_dim = (uint32_t)s.control.width;
    out->recurrent_dim = (uint32_t)s.recurrent.width;
    out->link_count = (uint32_t)s.links.size();
    out->joint_count = (uint32_t)s.joints.size();
    out->past_samples = (uint32_t)s.past_times.size();
    out->future_samples = (uint32_t)s.future_times.size();
    out->control_rate_hz = s.control_rate_hz;
    out->nominal_speed = s.nominal_speed;
    out->has_domain = c->has_domain ? 1 : 0;
    out->capabilities = controller_capabilities(s);
  });
}

swk_status swk_controller_get_metadata(const swk_controller* c, const char* key, char* buffer, size_t size,
                                       size_t* needed) {
  return guard([&] {
    need_controller(c);
    need(key, "key");
    auto it = c->metadata.find(key);
    if (it == c->metadata.end()) fail(SWK_NOT_FOUND, std::string("no metadata '") + key + "'");
    write_out(buffer, size, needed, it->second.c_str(), it->second.size() + 1);
  });
}

swk_status swk_controller_get_links(const swk_controller* c, swk_link_shape* out, size_t capacity, size_t* count) {
  return guard([&] {
    need_controller(c);
    write_out(out, capacity, count, c->spec.links.data(), c->spec.links.size());
  });
}

swk_status swk_controller_get_joints(const swk_controller* c, swk_joint_desc* out, size_t capacity, size_t* count) {
  return guard([&] {
    need_controller(c);
    write_out(out, capacity, count, c->spec.joints.data(), c->spec.joints.size());
  });
}

swk_status swk_world_create(swk_world** out) {
  return guard([&] {
    need(out, "out");
    *out = world_create();
  });
}

void swk_world_release(swk_world* w) {
  guard([&] {
    if (w && w->magic == WORLD_LIVE) world_release(w);
  });
}

swk_status swk_world_add_swimmer(swk_world* w, swk_controller* c, const swk_swimmer_desc* d, swk_id* out_id) {
  return guard([&] {
    need_world(w);
    need_controller(c);
    need(out_id, "out_id");
    *out_id = world_add_swimmer(w, c, desc_from(d, c->spec));
  });
}

swk_status swk_world_remove_swimmer(swk_world* w, swk_id id) {
  return guard([&] {
    need_world(w);
    world_remove_swimmer(w, id);
  });
}

swk_status swk_world_swimmer_count(const swk_world* w, size_t* out) {
  return guard([&] {
    need_world(w);
    need(out, "out");
    size_t n = 0;
    for (const Group& g : w->groups) n += g.ids.size();
    *out = n;
  });
}

swk_status swk_world_get_ids(const swk_world* w, swk_id* out, size_t capacity, size_t* count) {
  return gather(w, out, capacity, count, [](const swk_world*, const Group& g, size_t i) { return g.ids[i]; });
}

swk_status swk_world_get_roots(const swk_world* w, swk_pose2* out, size_t capacity, size_t* count) {
  return gather(w, out, capacity, count, swimmer_pose);
}

swk_status swk_world_get_links(const swk_world* cw, swk_transform2* out, size_t capacity, size_t* count) {
  return guard([&] {
    const swk_world* w = need_world(cw);
    size_t n = 0;
    for (const Group& g : w->groups) n += g.ids.size() * g.ctrl->spec.links.size();
    if (size_query(out, capacity, count, n)) return;
    for (const Group& g : w->groups)
      for (size_t i = 0; i < g.ids.size(); i++, out += g.ctrl->spec.links.size()) swimmer_links(w, g, i, out);
  });
}

swk_status swk_world_set_projection(swk_world* w, int32_t enabled) {
  return guard([&] {
    need_world(w);
    w->projection = enabled != 0;
  });
}

swk_status swk_world_set_interpolation(swk_world* w, int32_t enabled) {
  return guard([&] {
    need_world(w);
    w->interpolation = enabled != 0;
  });
}

swk_status swk_world_get_events(const swk_world* w, swk_event* out, size_t capacity, size_t* count) {
  return guard([&] {
    need_world(w);
    write_out(out, capacity, count, w->events.data(), w->events.size());
  });
}

swk_status swk_world_step(swk_world* w, float dt) {
  return guard([&] {
    need_world(w);
    need_finite(dt, "dt");
    if (!(dt > 0.f && dt <= SWK_MAX_STEP_DT)) fail(SWK_INVALID_ARGUMENT, "dt must be in (0, SWK_MAX_STEP_DT = 1] s");
    world_step(w, dt);
  });
}

swk_status swk_world_set_camera(swk_world* w, float x, float y) {
  return guard([&] {
    need_world(w);
    need_position(x, "x");
    need_position(y, "y");
    w->camera = true;
    w->camera_x = x;
    w->camera_y = y;
  });
}

swk_status swk_world_set_lod_bands(swk_world* w, const swk_lod_band* bands, size_t count) {
  return guard([&] {
    need_world(w);
    if (count > SWK_MAX_LOD_BANDS) fail(SWK_INVALID_ARGUMENT, "at most SWK_MAX_LOD_BANDS (4) bands");
    if (count > 0) need(bands, "bands");
    for (size_t k = 0; k < count; k++) {
      const std::string name = "bands[" + std::to_string(k) + "]";
      need_finite(bands[k].distance, (name + ".distance").c_str());
      if (!(bands[k].distance > 0.f && bands[k].distance <= SWK_MAX_LOD_DISTANCE))
        fail(SWK_INVALID_ARGUMENT, name + ".distance must be in (0, SWK_MAX_LOD_DISTANCE = 1e7] m");
      if (bands[k].divisor < 2 || bands[k].divisor > SWK_MAX_LOD_DIVISOR)
        fail(SWK_INVALID_ARGUMENT, name + ".divisor must be in [2, SWK_MAX_LOD_DIVISOR = 8]");
      if (k > 0 && !(bands[k].distance > bands[k - 1].distance && bands[k].divisor > bands[k - 1].divisor))
        fail(SWK_INVALID_ARGUMENT, name + ": distances and divisors must each increase from band to band");
    }
    std::copy(bands, bands + count, w->lod_bands);
    w->lod_band_count = (int)count;
  });
}

swk_status swk_world_get_lod_bands(const swk_world* w, swk_lod_band* out, size_t capacity, size_t* count) {
  return guard([&] {
    need_world(w);
    write_out(out, capacity, count, w->lod_bands, (size_t)w->lod_band_count);
  });
}

swk_status swk_swimmer_get_lod(const swk_world* w, swk_id id, uint32_t* divisor) {
  return guard([&] {
    need_world(w);
    need(divisor, "divisor");
    const Slot& s = world_slot(w, id);
    *divisor = w->groups[s.group].lod_div[s.index];
  });
}

swk_status swk_world_get_stats(const swk_world* w, swk_world_stats* out) {
  return guard([&] {
    need_world(w);
    need(out, "out");
    *out = w->stats;
  });
}

swk_status swk_world_get_contact_stats(const swk_world* w, swk_contact_stats* out) {
  return guard([&] {
    need_world(w);
    need(out, "out");
    *out = w->contacts;
  });
}

// A single swimmer's controls, with its arrival state cleared for a new order.
static SwimmerControl& control_of(swk_world* w, swk_id id) {
  Slot& s = world_slot(w, id);
  if (s.school >= 0) fail(SWK_INVALID_ARGUMENT, "swimmer is steered by its school; remove it from the school first");
  SwimmerControl& c = w->groups[s.group].controls[s.index];
  c.arrived = c.path_finished = false;
  return c;
}

static void need_radius(float r) {
  need_finite(r, "arrival_radius");
  if (!(r > 0.f && r <= SWK_MAX_ARRIVAL_RADIUS))
    fail(SWK_INVALID_ARGUMENT, "arrival_radius must be in (0, SWK_MAX_ARRIVAL_RADIUS = 100] m");
}

swk_status swk_swimmer_set_direction(swk_world* w, swk_id id, float dx, float dy, float speed) {
  return guard([&] {
    need_world(w);
    need_direction(dx, dy, "direction");
    need_speed(speed);
    SwimmerControl& c = control_of(w, id);
    c.mode = CONTROL_DIRECTION;
    c.dir_x = dx;
    c.dir_y = dy;
    c.speed = speed;
  });
}

swk_status swk_swimmer_set_goal(swk_world* w, swk_id id, float x, float y, float speed, float arrival_radius) {
  return guard([&] {
    need_world(w);
    need_position(x, "x");
    need_position(y, "y");
    need_speed(speed);
    need_radius(arrival_radius);
    SwimmerControl& c = control_of(w, id);
    c.mode = CONTROL_GOAL;
    c.goal_x = x;
    c.goal_y = y;
    c.speed = speed;
    c.arrival_radius = arrival_radius;
  });
}

swk_status swk_swimmer_set_path(swk_world* w, swk_id id, const float* xy, size_t n, float speed, int32_t loop,
                                float arrival_radius) {
  return guard([&] {
    need_world(w);
    check_path(xy, n);
    need_speed(speed);
    need_radius(arrival_radius);
    SwimmerControl& c = control_of(w, id);
    c.path.assign(xy, xy + 2 * n);
    c.path_next = 0;
    c.loop = loop != 0;
    c.goal_x = xy[2 * n - 2];
    c.goal_y = xy[2 * n - 1];
    c.speed = speed;
    c.arrival_radius = arrival_radius;
    c.mode = CONTROL_PATH;
  });
}

swk_status swk_swimmer_set_avoidance(swk_world* w, swk_id id, float weight, float distance) {
  return guard([&] {
    need_world(w);
    need_finite(weight, "weight");
    need_finite(distance, "distance");
    if (!(weight >= 0.f && weight <= SWK_MAX_AVOID_WEIGHT))
      fail(SWK_INVALID_ARGUMENT, "weight must be in [0, SWK_MAX_AVOID_WEIGHT = 1000]");
    if (!(distance > SWK_MIN_DISTANCE && distance <= SWK_MAX_AVOID_DISTANCE))
      fail(SWK_INVALID_ARGUMENT, "distance must be in (SWK_MIN_DISTANCE = 0.001, SWK_MAX_AVOID_DISTANCE = 1000] m");
    Slot& s = world_slot(w, id);
    SwimmerControl& c = w->groups[s.group].controls[s.index];
    c.avoid_weight = weight;
    c.avoid_distance = distance;
  });
}

swk_status swk_swimmer_set_body_steering(swk_world* w, swk_id id, const swk_body_steering* body) {
  return guard([&] {
    need_world(w);
    check_body(body);
    Slot& s = world_slot(w, id);
    w->groups[s.group].controls[s.index].body = *body;
  });
}

swk_status swk_swimmer_get_status(const swk_world* w, swk_id id, swk_swimmer_status* out) {
  return guard([&] {
    need_world(w);
    need(out, "out");
    const Slot& s = world_slot(w, id);
    const Group& g = w->groups[s.group];
    const SwimmerControl& c = g.controls[s.index];
    const bool single = c.mode != CONTROL_SCHOOL;
    uint32_t flags = 0;
    if (single && c.arrived) flags |= SWK_STATUS_ARRIVED | SWK_STATUS_IDLE;
    if (single && c.path_finished) flags |= SWK_STATUS_PATH_FINISHED;
    if (c.projected) flags |= SWK_STATUS_PROJECTED;
    if (!(controller_capabilities(g.ctrl->spec) & SWK_CAP_SPEED)) flags |= SWK_STATUS_SPEED_IGNORED;
    out->flags = flags;
    out->path_next = single && c.mode == CONTROL_PATH ? (uint32_t)c.path_next : 0u;
    out->goal_distance = single ? c.goal_distance : 0.f;
    out->interpolation = group_alpha(w, g);
  });
}

swk_status swk_swimmer_get_root(const swk_world* w, swk_id id, swk_pose2* out) {
  return guard([&] {
    need_world(w);
    need(out, "out");
    const Slot& s = world_slot(w, id);
    *out = swimmer_pose(w, w->groups[s.group], s.index);
  });
}

swk_status swk_swimmer_get_links(const swk_world* w, swk_id id, swk_transform2* out, size_t capacity,
                                 size_t* count) {
  return guard([&] {
    need_world(w);
    const Slot& s = world_slot(w, id);
    const Group& g = w->groups[s.group];
    if (size_query(out, capacity, count, g.ctrl->spec.links.size())) return;
    swimmer_links(w, g, s.index, out);
  });
}

swk_status swk_swimmer_get_state(const swk_world* w, swk_id id, float* out, size_t capacity, size_t* count) {
  return guard([&] {
    need_world(w);
    const Slot& s = world_slot(w, id);
    const Group& g = w->groups[s.group];
    write_out(out, capacity, count, &g.state[(size_t)s.index * g.S], (size_t)g.S);
  });
}

swk_status swk_swimmer_get_trajectory(const swk_world* w, swk_id id, float* out, size_t capacity, size_t* count) {
  return guard([&] {
    need_world(w);
    const Slot& s = world_slot(w, id);
    const Group& g = w->groups[s.group];
    write_out(out, capacity, count, g.T ? &g.trajectory[(size_t)s.index * g.T] : nullptr, (size_t)g.T);
  });
}

swk_status swk_school_create(swk_world* w, const swk_school_params* p, swk_id* out_id) {
  return guard([&] {
    need_world(w);
    need(out_id, "out_id");
    check_params(p);
    size_t slot = 0;
    while (slot < w->schools.size() && w->schools[slot].alive) slot++;
    if (slot >= SWK_MAX_SWIMMERS) fail(SWK_CAPACITY, "a world holds at most SWK_MAX_SWIMMERS schools");
    if (slot == w->schools.size()) w->schools.push_back(School());
    School& sc = w->schools[slot];
    sc.alive = true;
    sc.params = *p;
    sc.body = swk_body_steering_default();
    sc.follow = swk_path_following_default();
    sc.members.clear();
    sc.path.clear();
    sc.target = SteerTarget();
    *out_id = school_id(w, (uint32_t)slot);
  });
}

swk_status swk_school_remove(swk_world* w, swk_id id) {
  return guard([&] {
    need_world(w);
    School& sc = world_school(w, id);
    while (!sc.members.empty()) school_remove_member(w, id, sc.members.back());
    sc.alive = false;
    sc.generation = gen_next(sc.generation);
  });
}

swk_status swk_school_set_params(swk_world* w, swk_id id, const swk_school_params* p) {
  return guard([&] {
    need_world(w);
    check_params(p);
    world_school(w, id).params = *p;
  });
}

swk_status swk_school_set_body_steering(swk_world* w, swk_id id, const swk_body_steering* body) {
  return guard([&] {
    need_world(w);
    check_body(body);
    world_school(w, id).body = *body;
  });
}

swk_status swk_school_set_path_following(swk_world* w, swk_id id, const swk_path_following* follow) {
  return guard([&] {
    need_world(w);
    check_follow(follow);
    world_school(w, id).follow = *follow;
  });
}

swk_status swk_school_add_member(swk_world* w, swk_id school, swk_id swimmer) {
  return guard([&] {
    need_world(w);
    School& sc = world_school(w, school);
    Slot& s = world_slot(w, swimmer);
    if (s.school >= 0) fail(SWK_INVALID_ARGUMENT, "swimmer already belongs to a school");
    sc.members.push_back(swimmer);
    sc.bodies_fresh = false;
    s.school = (int)id_slot(school);
    w->groups[s.group].controls[s.index].mode = CONTROL_SCHOOL;
    w->groups[s.group].controls[s.index].cursor = PathCursor{-1, 0, sc.path_version};
  });
}

swk_status swk_school_remove_member(swk_world* w, swk_id school, swk_id swimmer) {
  return guard([&] {
    need_world(w);
    school_remove_member(w, school, swimmer);
  });
}

swk_status swk_school_set_goal(swk_world* w, swk_id id, float x, float y) {
  return guard([&] {
    need_world(w);
    need_position(x, "x");
    need_position(y, "y");
    School& sc = world_school(w, id);
    sc.path.clear();
    sc.target.active = true;
    sc.target.x = x;
    sc.target.y = y;
  });
}

swk_status swk_school_set_path(swk_world* w, swk_id id, const float* xy, size_t n, int32_t loop) {
  return guard([&] {
    need_world(w);
    check_path(xy, n);
    School& sc = world_school(w, id);
    sc.path.assign(xy, xy + 2 * n);
    sc.path_next = 0;
    sc.path_version++;
    sc.loop = loop != 0;
  });
}

static swk_id obstacle_add(swk_world* w, bool circle, float a, float b, float c) {
  size_t slot = 0;
  while (slot < w->obstacles.size() && w->obstacles[slot].alive) slot++;
  if (slot >= SWK_MAX_OBSTACLES)
    fail(SWK_CAPACITY, "a world holds at most SWK_MAX_OBSTACLES (" + std::to_string(SWK_MAX_OBSTACLES) + ") obstacles");
  if (slot == w->obstacles.size()) w->obstacles.push_back(Obstacle());
  Obstacle& o = w->obstacles[slot];
  o.alive = true;
  o.circle = circle;
  o.a = a;
  o.b = b;
  o.c = c;
  world_obstacles_changed(w);
  return id_make(w, ID_OBSTACLE, (uint32_t)slot, o.generation);
}

swk_status swk_world_add_circle(swk_world* w, float cx, float cy, float r, swk_id* out_id) {
  return guard([&] {
    need_world(w);
    need(out_id, "out_id");
    need_finite(cx, "cx");
    need_finite(cy, "cy");
    need_finite(r, "radius");
    if (!(r > 0.f)) fail(SWK_INVALID_ARGUMENT, "radius must be positive");
    *out_id = obstacle_add(w, true, cx, cy, r);
  });
}

swk_status swk_world_add_half_plane(swk_world* w, float nx, float ny, float offset, swk_id* out_id) {
  return guard([&] {
    need_world(w);
    need(out_id, "out_id");
    need_finite(offset, "offset");
    const float m = need_direction(nx, ny, "normal");
    *out_id = obstacle_add(w, false, nx / m, ny / m, offset / m);
  });
}

swk_status swk_world_remove_obstacle(swk_world* w, swk_id id) {
  return guard([&] {
    need_world(w);
    uint32_t s = id_slot(id);
    if (!id_owned(w, ID_OBSTACLE, id) || s >= w->obstacles.size() || !w->obstacles[s].alive ||
        w->obstacles[s].generation != id_gen(id))
      fail(SWK_NOT_FOUND, "unknown obstacle id " + std::to_string(id));
    w->obstacles[s].alive = false;
    w->obstacles[s].generation = gen_next(w->obstacles[s].generation);
    world_obstacles_changed(w);
  });
}

}  // extern "C"
