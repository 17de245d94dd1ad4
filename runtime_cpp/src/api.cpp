// The C ABI: argument checks, then the internals, all inside swk::guard so nothing escapes.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "error.h"
#include "kinematics.h"
#include "world.h"

using namespace swk;

namespace {

void need(const void* p, const char* name) {
  if (!p) fail(SWK_INVALID_ARGUMENT, std::string(name) + " is null");
}

void need_finite(float v, const char* name) {
  if (!std::isfinite(v)) fail(SWK_INVALID_ARGUMENT, std::string(name) + " is NaN or infinite");
}

void need_speed(float v) {
  need_finite(v, "speed");
  if (v < 0.f || v > 100.f) fail(SWK_INVALID_ARGUMENT, "speed must be in [0, 100] m/s");
}

std::vector<char> file_read(const char* path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(SWK_IO_ERROR, std::string("cannot open '") + path + "'");
  std::vector<char> data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) fail(SWK_IO_ERROR, std::string("cannot read '") + path + "'");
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
  if (!(p->neighbor_radius > 1e-3f && p->avoid_distance > 1e-3f))
    fail(SWK_INVALID_ARGUMENT, "neighbor_radius and avoid_distance must be positive");
  need_speed(p->speed);
}

void check_path(const float* xy, size_t n) {
  need(xy, "xy");
  if (n == 0 || n > 65536) fail(SWK_INVALID_ARGUMENT, "a path has 1 to 65536 points");
  for (size_t i = 0; i < 2 * n; i++) need_finite(xy[i], "path point");
}

template <class T>
void write_out(T* out, size_t capacity, size_t* count, const T* src, size_t n) {
  if (count) *count = n;
  if (n && !out) fail(SWK_INVALID_ARGUMENT, "out is null");
  if (capacity < n) fail(SWK_INVALID_ARGUMENT, "buffer holds " + std::to_string(capacity) + ", needs " + std::to_string(n));
  if (n) std::memcpy(out, src, n * sizeof(T));
}

swk_swimmer_desc desc_from(const swk_swimmer_desc* d) {
  need(d, "desc");
  need_finite(d->pose.x, "pose.x");
  need_finite(d->pose.y, "pose.y");
  need_finite(d->pose.heading, "pose.heading");
  if (std::fabs(d->pose.x) > 1e6f || std::fabs(d->pose.y) > 1e6f) fail(SWK_INVALID_ARGUMENT, "pose beyond 1e6 m");
  return *d;
}

// Copies one per-swimmer column of every group, in group order, into a caller buffer.
template <class T, class Column>
swk_status gather(const swk_world* w, T* out, size_t capacity, size_t* count, Column column) {
  return guard([&] {
    need(w, "world");
    size_t n = 0;
    for (const Group& g : w->groups) n += g.ids.size();
    if (count) *count = n;
    if (n && !out) fail(SWK_INVALID_ARGUMENT, "out is null");
    if (capacity < n) fail(SWK_INVALID_ARGUMENT, "buffer holds " + std::to_string(capacity) + ", needs " + std::to_string(n));
    for (const Group& g : w->groups) out = std::copy(column(g).begin(), column(g).end(), out);
  });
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

swk_status swk_controller_load_memory(const void* data, size_t size, const swk_controller_options* options,
                                      swk_controller** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    need(data, "data");
    controller_create(data, size, options, out);
  });
}

swk_status swk_controller_load_file(const char* path, const swk_controller_options* options, swk_controller** out) {
  return guard([&] {
    need(out, "out");
    *out = nullptr;
    need(path, "path");
    std::vector<char> data = file_read(path);
    swk_controller* c = nullptr;
    controller_create(data.data(), data.size(), options, &c);
    if (!c->spec.domain_file.empty()) {
      std::string dir(path);
      size_t cut = dir.find_last_of('/');
      std::string side = (cut == std::string::npos ? std::string() : dir.substr(0, cut + 1)) + c->spec.domain_file;
      try {
        std::vector<char> dd = file_read(side.c_str());
        domain_parse(dd.data(), dd.size(), c->spec.state.width, &c->domain);
        c->has_domain = true;
      } catch (...) {
        controller_release(c);
        throw;
      }
    }
    *out = c;
  });
}

void swk_controller_release(swk_controller* c) {
  guard([&] { controller_release(c); });
}

swk_status swk_controller_load_domain_memory(swk_controller* c, const void* data, size_t size) {
  return guard([&] {
    need(c, "controller");
    need(data, "data");
    Domain d;
    domain_parse(data, size, c->spec.state.width, &d);
    c->domain = std::move(d);
    c->has_domain = true;
  });
}

swk_status swk_controller_load_domain_file(swk_controller* c, const char* path) {
  return guard([&] {
    need(c, "controller");
    need(path, "path");
    std::vector<char> data = file_read(path);
    Domain d;
    domain_parse(data.data(), data.size(), c->spec.state.width, &d);
    c->domain = std::move(d);
    c->has_domain = true;
  });
}

swk_status swk_controller_get_info(const swk_controller* c, swk_controller_info* out) {
  return guard([&] {
    need(c, "controller");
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
  });
}

swk_status swk_controller_get_metadata(const swk_controller* c, const char* key, char* buffer, size_t size,
                                       size_t* needed) {
  return guard([&] {
    need(c, "controller");
    need(key, "key");
    auto it = c->metadata.find(key);
    if (it == c->metadata.end()) fail(SWK_NOT_FOUND, std::string("no metadata '") + key + "'");
    const size_t n = it->second.size() + 1;
    if (needed) *needed = n;
    if (!buffer || size < n) fail(SWK_INVALID_ARGUMENT, "buffer too small for metadata value");
    std::memcpy(buffer, it->second.c_str(), n);
  });
}

swk_status swk_controller_get_links(const swk_controller* c, swk_link_shape* out, size_t capacity) {
  return guard([&] {
    need(c, "controller");
    write_out(out, capacity, nullptr, c->spec.links.data(), c->spec.links.size());
  });
}

swk_status swk_controller_get_joints(const swk_controller* c, swk_joint_desc* out, size_t capacity) {
  return guard([&] {
    need(c, "controller");
    write_out(out, capacity, nullptr, c->spec.joints.data(), c->spec.joints.size());
  });
}

swk_status swk_world_create(swk_world** out) {
  return guard([&] {
    need(out, "out");
    *out = new swk_world();
  });
}

void swk_world_release(swk_world* w) {
  guard([&] {
    if (w) world_release(w);
  });
}

swk_status swk_world_add_swimmer(swk_world* w, swk_controller* c, const swk_swimmer_desc* d, uint32_t* out_id) {
  return guard([&] {
    need(w, "world");
    need(c, "controller");
    need(out_id, "out_id");
    swk_swimmer_desc desc = desc_from(d);
    if (desc.initial_state)
      for (int i = 0; i < c->spec.state.width; i++) need_finite(desc.initial_state[i], "initial_state");
    if (desc.initial_recurrent)
      for (int i = 0; i < c->spec.recurrent.width; i++) need_finite(desc.initial_recurrent[i], "initial_recurrent");
    *out_id = world_add_swimmer(w, c, desc);
  });
}

swk_status swk_world_remove_swimmer(swk_world* w, uint32_t id) {
  return guard([&] {
    need(w, "world");
    world_remove_swimmer(w, id);
  });
}

swk_status swk_world_swimmer_count(const swk_world* w, size_t* out) {
  return guard([&] {
    need(w, "world");
    need(out, "out");
    size_t n = 0;
    for (const Group& g : w->groups) n += g.ids.size();
    *out = n;
  });
}

swk_status swk_world_get_ids(const swk_world* w, uint32_t* out, size_t capacity, size_t* count) {
  return gather(w, out, capacity, count, [](const Group& g) -> const std::vector<uint32_t>& { return g.ids; });
}

swk_status swk_world_get_roots(const swk_world* w, swk_pose2* out, size_t capacity, size_t* count) {
  return gather(w, out, capacity, count, [](const Group& g) -> const std::vector<swk_pose2>& { return g.pose; });
}

swk_status swk_world_set_projection(swk_world* w, int32_t enabled) {
  return guard([&] {
    need(w, "world");
    w->projection = enabled != 0;
  });
}

swk_status swk_world_step(swk_world* w, float dt) {
  return guard([&] {
    need(w, "world");
    need_finite(dt, "dt");
    if (!(dt > 0.f && dt <= 1.f)) fail(SWK_INVALID_ARGUMENT, "dt must be in (0, 1] s");
    world_step(w, dt);
  });
}

swk_status swk_world_get_stats(const swk_world* w, swk_world_stats* out) {
  return guard([&] {
    need(w, "world");
    need(out, "out");
    *out = w->stats;
  });
}

static SwimmerControl& control_of(swk_world* w, uint32_t id) {
  Slot& s = world_slot(w, id);
  if (s.school >= 0) fail(SWK_INVALID_ARGUMENT, "swimmer is steered by its school; remove it from the school first");
  return w->groups[s.group].controls[s.index];
}

swk_status swk_swimmer_set_direction(swk_world* w, uint32_t id, float dx, float dy, float speed) {
  return guard([&] {
    need(w, "world");
    need_finite(dx, "dir_x");
    need_finite(dy, "dir_y");
    need_speed(speed);
    if (dx * dx + dy * dy < 1e-12f) fail(SWK_INVALID_ARGUMENT, "direction must not be zero");
    SwimmerControl& c = control_of(w, id);
    c.mode = CONTROL_DIRECTION;
    c.dir_x = dx;
    c.dir_y = dy;
    c.speed = speed;
  });
}

swk_status swk_swimmer_set_goal(swk_world* w, uint32_t id, float x, float y, float speed) {
  return guard([&] {
    need(w, "world");
    need_finite(x, "x");
    need_finite(y, "y");
    need_speed(speed);
    SwimmerControl& c = control_of(w, id);
    c.mode = CONTROL_GOAL;
    c.goal_x = x;
    c.goal_y = y;
    c.speed = speed;
  });
}

swk_status swk_swimmer_set_path(swk_world* w, uint32_t id, const float* xy, size_t n, float speed, int32_t loop) {
  return guard([&] {
    need(w, "world");
    check_path(xy, n);
    need_speed(speed);
    SwimmerControl& c = control_of(w, id);
    c.path.assign(xy, xy + 2 * n);
    c.path_next = 0;
    c.loop = loop != 0;
    c.goal_x = xy[2 * n - 2];
    c.goal_y = xy[2 * n - 1];
    c.speed = speed;
    c.mode = CONTROL_PATH;
  });
}

swk_status swk_swimmer_get_root(const swk_world* w, uint32_t id, swk_pose2* out) {
  return guard([&] {
    need(w, "world");
    need(out, "out");
    const Slot& s = world_slot(w, id);
    *out = w->groups[s.group].pose[s.index];
  });
}

swk_status swk_swimmer_get_links(const swk_world* w, uint32_t id, swk_transform2* out, size_t capacity,
                                 size_t* count) {
  return guard([&] {
    need(w, "world");
    const Slot& s = world_slot(w, id);
    const Group& g = w->groups[s.group];
    const ControllerSpec& sp = g.ctrl->spec;
    const size_t n = sp.links.size();
    if (count) *count = n;
    need(out, "out");
    if (capacity < n) fail(SWK_INVALID_ARGUMENT, "buffer too small for all links");
    const float* ja = sp.joints.empty() ? nullptr : &g.state[(size_t)s.index * g.S + sp.s_joint_angles];
    links_compute(sp, g.pose[s.index], ja, out);
  });
}

swk_status swk_swimmer_get_state(const swk_world* w, uint32_t id, float* out, size_t capacity, size_t* count) {
  return guard([&] {
    need(w, "world");
    const Slot& s = world_slot(w, id);
    const Group& g = w->groups[s.group];
    write_out(out, capacity, count, &g.state[(size_t)s.index * g.S], (size_t)g.S);
  });
}

swk_status swk_swimmer_get_trajectory(const swk_world* w, uint32_t id, float* out, size_t capacity, size_t* count) {
  return guard([&] {
    need(w, "world");
    const Slot& s = world_slot(w, id);
    const Group& g = w->groups[s.group];
    write_out(out, capacity, count, g.T ? &g.trajectory[(size_t)s.index * g.T] : nullptr, (size_t)g.T);
  });
}

swk_status swk_school_create(swk_world* w, const swk_school_params* p, uint32_t* out_id) {
  return guard([&] {
    need(w, "world");
    need(out_id, "out_id");
    check_params(p);
    size_t slot = 0;
    while (slot < w->schools.size() && w->schools[slot].alive) slot++;
    if (slot >= (1u << ID_SLOT_BITS) - 1) fail(SWK_CAPACITY, "too many schools");
    if (slot == w->schools.size()) w->schools.push_back(School());
    School& sc = w->schools[slot];
    sc.alive = true;
    sc.params = *p;
    sc.members.clear();
    sc.path.clear();
    sc.target = SteerTarget();
    *out_id = id_make((uint32_t)slot, sc.generation);
  });
}

swk_status swk_school_remove(swk_world* w, uint32_t id) {
  return guard([&] {
    need(w, "world");
    School& sc = world_school(w, id);
    while (!sc.members.empty()) school_remove_member(w, id, sc.members.back());
    sc.alive = false;
    sc.generation = (sc.generation % 0xFFFu) + 1;
  });
}

swk_status swk_school_set_params(swk_world* w, uint32_t id, const swk_school_params* p) {
  return guard([&] {
    need(w, "world");
    check_params(p);
    world_school(w, id).params = *p;
  });
}

swk_status swk_school_add_member(swk_world* w, uint32_t school, uint32_t swimmer) {
  return guard([&] {
    need(w, "world");
    School& sc = world_school(w, school);
    Slot& s = world_slot(w, swimmer);
    if (s.school >= 0) fail(SWK_INVALID_ARGUMENT, "swimmer already belongs to a school");
    sc.members.push_back(swimmer);
    s.school = (int)id_slot(school);
    w->groups[s.group].controls[s.index].mode = CONTROL_SCHOOL;
  });
}

swk_status swk_school_remove_member(swk_world* w, uint32_t school, uint32_t swimmer) {
  return guard([&] {
    need(w, "world");
    school_remove_member(w, school, swimmer);
  });
}

swk_status swk_school_set_goal(swk_world* w, uint32_t id, float x, float y) {
  return guard([&] {
    need(w, "world");
    need_finite(x, "x");
    need_finite(y, "y");
    School& sc = world_school(w, id);
    sc.path.clear();
    sc.target.active = true;
    sc.target.x = x;
    sc.target.y = y;
  });
}

swk_status swk_school_set_path(swk_world* w, uint32_t id, const float* xy, size_t n, int32_t loop) {
  return guard([&] {
    need(w, "world");
    check_path(xy, n);
    School& sc = world_school(w, id);
    sc.path.assign(xy, xy + 2 * n);
    sc.path_next = 0;
    sc.loop = loop != 0;
  });
}

static uint32_t obstacle_add(swk_world* w, bool circle, float a, float b, float c) {
  size_t slot = 0;
  while (slot < w->obstacles.size() && w->obstacles[slot].alive) slot++;
  if (slot >= 4096) fail(SWK_CAPACITY, "a world holds at most 4096 obstacles");
  if (slot == w->obstacles.size()) w->obstacles.push_back(Obstacle());
  Obstacle& o = w->obstacles[slot];
  o.alive = true;
  o.circle = circle;
  o.a = a;
  o.b = b;
  o.c = c;
  world_obstacles_changed(w);
  return id_make((uint32_t)slot, o.generation);
}

swk_status swk_world_add_circle(swk_world* w, float cx, float cy, float r, uint32_t* out_id) {
  return guard([&] {
    need(w, "world");
    need(out_id, "out_id");
    need_finite(cx, "cx");
    need_finite(cy, "cy");
    need_finite(r, "radius");
    if (!(r > 0.f)) fail(SWK_INVALID_ARGUMENT, "radius must be positive");
    *out_id = obstacle_add(w, true, cx, cy, r);
  });
}

swk_status swk_world_add_half_plane(swk_world* w, float nx, float ny, float offset, uint32_t* out_id) {
  return guard([&] {
    need(w, "world");
    need(out_id, "out_id");
    need_finite(nx, "nx");
    need_finite(ny, "ny");
    need_finite(offset, "offset");
    const float m = std::sqrt(nx * nx + ny * ny);
    if (!(m > 1e-6f) || !std::isfinite(m)) fail(SWK_INVALID_ARGUMENT, "normal must not be zero");
    *out_id = obstacle_add(w, false, nx / m, ny / m, offset / m);
  });
}

swk_status swk_world_remove_obstacle(swk_world* w, uint32_t id) {
  return guard([&] {
    need(w, "world");
    uint32_t s = id_slot(id);
    if (s >= w->obstacles.size() || !w->obstacles[s].alive || w->obstacles[s].generation != id_gen(id))
      fail(SWK_NOT_FOUND, "unknown obstacle id " + std::to_string(id));
    w->obstacles[s].alive = false;
    w->obstacles[s].generation = (w->obstacles[s].generation % 0xFFFu) + 1;
    world_obstacles_changed(w);
  });
}

}  // extern "C"
