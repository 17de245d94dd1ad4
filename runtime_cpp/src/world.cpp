#include "world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "error.h"
#include "kinematics.h"

namespace swk {

Slot& world_slot(swk_world* w, uint32_t id) {
  uint32_t s = id_slot(id);
  if (s >= w->slots.size() || w->slots[s].group < 0 || w->slots[s].generation != id_gen(id))
    fail(SWK_NOT_FOUND, "unknown swimmer id " + std::to_string(id));
  return w->slots[s];
}

const Slot& world_slot(const swk_world* w, uint32_t id) { return world_slot(const_cast<swk_world*>(w), id); }

School& world_school(swk_world* w, uint32_t id) {
  uint32_t s = id_slot(id);
  if (s >= w->schools.size() || !w->schools[s].alive || w->schools[s].generation != id_gen(id))
    fail(SWK_NOT_FOUND, "unknown school id " + std::to_string(id));
  return w->schools[s];
}

static Group& group_for(swk_world* w, swk_controller* c) {
  for (Group& g : w->groups)
    if (g.ctrl == c) return g;
  Group g;
  const ControllerSpec& sp = c->spec;
  g.ctrl = c;
  g.S = sp.state.width;
  g.C = sp.control.width;
  g.R = sp.recurrent.width;
  g.T = 4 * (int)sp.future_times.size();
  float oldest = 0.f;
  for (float t : sp.past_times) oldest = std::min(oldest, t);
  g.H = sp.past_times.empty() ? 0 : (int)std::ceil(-oldest * sp.control_rate_hz) + 1;
  controller_retain(c);
  w->groups.push_back(std::move(g));
  return w->groups.back();
}

template <class T>
static void row_push(std::vector<T>& v, const T* src, int width) {
  v.insert(v.end(), src, src + width);
}

uint32_t world_add_swimmer(swk_world* w, swk_controller* c, const swk_swimmer_desc& d) {
  if (w->free_slots.empty() && w->slots.size() >= (1u << ID_SLOT_BITS) - 1)
    fail(SWK_CAPACITY, "a world holds at most 2^20 - 1 swimmers");
  Group& g = group_for(w, c);
  const ControllerSpec& sp = c->spec;
  uint32_t slot;
  if (!w->free_slots.empty()) {
    slot = w->free_slots.back();
    w->free_slots.pop_back();
  } else {
    slot = (uint32_t)w->slots.size();
    w->slots.push_back(Slot());
  }
  // Reserve first: after this no push can throw halfway and leave the rows of different widths.
  const size_t n = g.ids.size();
  g.ids.reserve(n + 1);
  g.pose.reserve(n + 1);
  g.controls.reserve(n + 1);
  g.domain_hint.reserve(n + 1);
  for (auto* v : {&g.state, &g.next_state}) v->reserve((n + 1) * g.S);
  for (auto* v : {&g.recurrent, &g.recurrent_out}) v->reserve((n + 1) * g.R);
  g.control.reserve((n + 1) * g.C);
  g.trajectory.reserve((n + 1) * g.T);
  g.desired.reserve((n + 1) * 2);
  g.history.reserve((n + 1) * g.H * 4);

  Slot& s = w->slots[slot];
  s.group = (int)(&g - w->groups.data());
  s.index = (int)n;
  s.school = -1;
  const uint32_t id = id_make(slot, s.generation);
  g.ids.push_back(id);
  g.pose.push_back(d.pose);
  std::vector<float> init(g.S, 0.f);
  if (d.initial_state) std::memcpy(init.data(), d.initial_state, g.S * sizeof(float));
  else if (c->has_domain) init = c->domain.mean;
  row_push(g.state, init.data(), g.S);
  row_push(g.next_state, init.data(), g.S);
  const float* rec = d.initial_recurrent ? d.initial_recurrent : sp.recurrent_init.data();
  row_push(g.recurrent, rec, g.R);
  row_push(g.recurrent_out, rec, g.R);
  g.control.insert(g.control.end(), g.C, 0.f);
  g.trajectory.insert(g.trajectory.end(), g.T, 0.f);
  SwimmerControl ctl;
  ctl.dir_x = std::cos(d.pose.heading);
  ctl.dir_y = std::sin(d.pose.heading);
  ctl.speed = sp.nominal_speed;
  g.controls.push_back(ctl);
  g.desired.push_back(ctl.dir_x * ctl.speed);
  g.desired.push_back(ctl.dir_y * ctl.speed);
  for (int k = 0; k < g.H; k++) {
    const float h[4] = {d.pose.x, d.pose.y, 0.f, 0.f};
    row_push(g.history, h, 4);
  }
  g.domain_hint.push_back(0);
  return id;
}

template <class T>
static void row_swap_remove(std::vector<T>& v, size_t i, size_t last, int width) {
  if (width == 0) return;
  if (i != last) std::memmove(&v[i * width], &v[last * width], width * sizeof(T));
  v.resize(last * width);
}

void world_remove_swimmer(swk_world* w, uint32_t id) {
  Slot& s = world_slot(w, id);
  if (s.school >= 0) school_remove_member(w, id_make(s.school, w->schools[s.school].generation), id);
  Group& g = w->groups[s.group];
  const size_t i = s.index, last = g.ids.size() - 1;
  for (auto* v : {&g.state, &g.next_state}) row_swap_remove(*v, i, last, g.S);
  for (auto* v : {&g.recurrent, &g.recurrent_out}) row_swap_remove(*v, i, last, g.R);
  row_swap_remove(g.control, i, last, g.C);
  row_swap_remove(g.trajectory, i, last, g.T);
  row_swap_remove(g.desired, i, last, 2);
  row_swap_remove(g.history, i, last, g.H * 4);
  if (i != last) {
    g.ids[i] = g.ids[last];
    g.pose[i] = g.pose[last];
    g.controls[i] = std::move(g.controls[last]);
    g.domain_hint[i] = g.domain_hint[last];
    w->slots[id_slot(g.ids[i])].index = (int)i;
  }
  g.ids.pop_back();
  g.pose.pop_back();
  g.controls.pop_back();
  g.domain_hint.pop_back();
  s.group = -1;
  s.index = -1;
  s.generation = (s.generation % 0xFFFu) + 1;  // 12 bits of generation, never 0
  w->free_slots.push_back(id_slot(id));
}

void world_release(swk_world* w) {
  for (Group& g : w->groups) {
    binding_release(&g.binding);
    controller_release(g.ctrl);
  }
  delete w;
}

void world_obstacles_changed(swk_world* w) {
  w->circles.clear();
  w->planes.clear();
  for (const Obstacle& o : w->obstacles) {
    if (!o.alive) continue;
    if (o.circle) w->circles.push_back(Circle{o.a, o.b, o.c});
    else w->planes.push_back(HalfPlane{o.a, o.b, o.c});
  }
}

void school_remove_member(swk_world* w, uint32_t school, uint32_t swimmer) {
  School& sc = world_school(w, school);
  Slot& s = world_slot(w, swimmer);
  auto it = std::find(sc.members.begin(), sc.members.end(), swimmer);
  if (it == sc.members.end()) fail(SWK_NOT_FOUND, "swimmer is not a member of this school");
  sc.members.erase(it);
  s.school = -1;
  w->groups[s.group].controls[s.index].mode = CONTROL_DIRECTION;
}

// Waypoint following shared by swimmers and schools: returns the point to head for.
static void path_target(const std::vector<float>& path, int* next, bool loop, float x, float y, float reach,
                        float* tx, float* ty) {
  const int n = (int)path.size() / 2;
  for (int guard = 0; guard < n; guard++) {
    float dx = path[2 * *next] - x, dy = path[2 * *next + 1] - y;
    if (dx * dx + dy * dy > reach * reach) break;
    if (*next + 1 < n) (*next)++;
    else if (loop) *next = 0;
    else break;
  }
  *tx = path[2 * *next];
  *ty = path[2 * *next + 1];
}

static void steer_schools(swk_world* w) {
  for (School& sc : w->schools) {
    if (!sc.alive || sc.members.empty()) continue;
    const int n = (int)sc.members.size();
    sc.pos.resize(2 * n);
    sc.vel.resize(2 * n);
    sc.out.resize(2 * n);
    float cx = 0, cy = 0;
    for (int i = 0; i < n; i++) {
      const Slot& s = w->slots[id_slot(sc.members[i])];
      const Group& g = w->groups[s.group];
      const swk_pose2& p = g.pose[s.index];
      const float* st = &g.state[(size_t)s.index * g.S + g.ctrl->spec.s_root_velocity];
      sc.pos[2 * i] = p.x;
      sc.pos[2 * i + 1] = p.y;
      root_world_velocity(p, st[0], st[1], &sc.vel[2 * i], &sc.vel[2 * i + 1]);
      cx += p.x;
      cy += p.y;
    }
    SteerTarget target = sc.target;
    if (!sc.path.empty()) {
      // The school's centroid walks the path, so stragglers do not pull the waypoint back.
      target.active = true;
      path_target(sc.path, &sc.path_next, sc.loop, cx / n, cy / n, 2.0f * sc.params.neighbor_radius, &target.x,
                  &target.y);
    }
    steering_compute(sc.params, sc.pos.data(), sc.vel.data(), n, target, w->circles.data(), (int)w->circles.size(),
                     w->planes.data(), (int)w->planes.size(), &sc.scratch, sc.out.data());
    for (int i = 0; i < n; i++) {
      const Slot& s = w->slots[id_slot(sc.members[i])];
      Group& g = w->groups[s.group];
      g.desired[2 * s.index] = sc.out[2 * i];
      g.desired[2 * s.index + 1] = sc.out[2 * i + 1];
    }
  }
}

static void desired_velocity(const swk_pose2& p, SwimmerControl& c, float* out) {
  float dx = c.dir_x, dy = c.dir_y, speed = c.speed;
  if (c.mode == CONTROL_GOAL || c.mode == CONTROL_PATH) {
    float tx = c.goal_x, ty = c.goal_y;
    if (c.mode == CONTROL_PATH) path_target(c.path, &c.path_next, c.loop, p.x, p.y, 0.4f, &tx, &ty);
    dx = tx - p.x;
    dy = ty - p.y;
    const float d = std::sqrt(dx * dx + dy * dy);
    // Arrive: slow down over the last half metre instead of circling the goal at full speed.
    speed *= std::min(1.f, d / 0.5f);
  }
  const float m = std::sqrt(dx * dx + dy * dy);
  if (m < 1e-6f) {
    dx = std::cos(p.heading);
    dy = std::sin(p.heading);
  } else {
    dx /= m;
    dy /= m;
  }
  out[0] = dx * speed;
  out[1] = dy * speed;
}

// The controller's own control vector from the desired world velocity.
static void control_build(const Group& g, size_t i, float* ctl) {
  const ControllerSpec& sp = g.ctrl->spec;
  const swk_pose2& p = g.pose[i];
  const float c = std::cos(p.heading), s = std::sin(p.heading);
  const float* dv = &g.desired[2 * i];
  const float lvx = c * dv[0] + s * dv[1], lvy = -s * dv[0] + c * dv[1];  // into the root frame
  if (sp.kind != SWK_KIND_MOTION_MATCHING) {
    const float m = std::sqrt(lvx * lvx + lvy * lvy);
    ctl[sp.c_target] = m > 1e-6f ? lvx / m : 1.f;
    ctl[sp.c_target + 1] = m > 1e-6f ? lvy / m : 0.f;
    return;
  }
  // Desired trajectory: the straight line the desired velocity traces from the current root.
  for (size_t k = 0; k < sp.future_times.size(); k++) {
    float* o = ctl + sp.c_desired + 4 * k;
    const float t = sp.future_times[k];
    o[0] = lvx * t;
    o[1] = lvy * t;
    o[2] = lvx;
    o[3] = lvy;
  }
  // Past trajectory: recorded root positions and velocities, in the current root frame.
  for (size_t k = 0; k < sp.past_times.size(); k++) {
    int back = std::min(g.H - 1, (int)std::lround(-sp.past_times[k] * sp.control_rate_hz));
    int e = ((g.history_head - back) % g.H + g.H) % g.H;
    const float* h = &g.history[(i * g.H + e) * 4];
    float* o = ctl + sp.c_past + 4 * k;
    const float rx = h[0] - p.x, ry = h[1] - p.y;
    o[0] = c * rx + s * ry;
    o[1] = -s * rx + c * ry;
    o[2] = c * h[2] + s * h[3];
    o[3] = -s * h[2] + c * h[3];
  }
}

static bool row_finite(const float* v, int n) {
  for (int i = 0; i < n; i++)
    if (!std::isfinite(v[i])) return false;
  return true;
}

static double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

static void group_step(swk_world* w, Group& g, float dt, double* infer_ms, double* proj_ms) {
  const int n = (int)g.ids.size();
  if (n == 0) return;
  const ControllerSpec& sp = g.ctrl->spec;
  for (int i = 0; i < n; i++) {
    if (g.controls[i].mode != CONTROL_SCHOOL) desired_velocity(g.pose[i], g.controls[i], &g.desired[2 * i]);
    control_build(g, i, &g.control[(size_t)i * g.C]);
  }
  auto t0 = std::chrono::steady_clock::now();
  controller_run(g.ctrl, &g.binding, n, g.state.data(), g.control.data(), g.R ? g.recurrent.data() : nullptr,
                 g.next_state.data(), g.R ? g.recurrent_out.data() : nullptr, g.T ? g.trajectory.data() : nullptr);
  *infer_ms += ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  const bool project = w->projection && g.ctrl->has_domain;
  const int nj = (int)sp.joints.size();
  for (int i = 0; i < n; i++) {
    float* ns = &g.next_state[(size_t)i * g.S];
    float* nr = g.R ? &g.recurrent_out[(size_t)i * g.R] : nullptr;
    // A NaN never reaches the pose: reset this swimmer's state, keep everyone else's.
    if (!row_finite(ns, g.S) || (nr && !row_finite(nr, g.R)) || (g.T && !row_finite(&g.trajectory[(size_t)i * g.T], g.T))) {
      if (g.ctrl->has_domain) std::memcpy(ns, g.ctrl->domain.mean.data(), g.S * sizeof(float));
      else std::fill(ns, ns + g.S, 0.f);
      if (nr) std::memcpy(nr, sp.recurrent_init.data(), g.R * sizeof(float));
      if (g.T) std::fill(&g.trajectory[(size_t)i * g.T], &g.trajectory[(size_t)i * g.T] + g.T, 0.f);
      w->stats.nonfinite_resets++;
    } else if (project) {
      float moved = domain_project(g.ctrl->domain, ns, &g.domain_hint[i], w->project_scratch.data());
      if (moved > 0.f) {
        w->stats.projected_states++;
        w->projection_distance_sum += moved;
      }
    }
    for (int j = 0; j < nj; j++) {
      float& a = ns[sp.s_joint_angles + j];
      a = std::min(std::max(a, sp.joints[j].lower), sp.joints[j].upper);
    }
    root_integrate(&g.pose[i], ns[sp.s_root_velocity], ns[sp.s_root_velocity + 1], ns[sp.s_root_angular], dt);
  }
  std::memcpy(g.state.data(), g.next_state.data(), (size_t)n * g.S * sizeof(float));
  if (g.R) std::memcpy(g.recurrent.data(), g.recurrent_out.data(), (size_t)n * g.R * sizeof(float));
  if (g.H) {
    g.history_head = (g.history_head + 1) % g.H;
    for (int i = 0; i < n; i++) {
      float* h = &g.history[((size_t)i * g.H + g.history_head) * 4];
      const float* st = &g.state[(size_t)i * g.S + sp.s_root_velocity];
      h[0] = g.pose[i].x;
      h[1] = g.pose[i].y;
      root_world_velocity(g.pose[i], st[0], st[1], &h[2], &h[3]);
    }
  }
  *proj_ms += ms_since(t0);
}

void world_step(swk_world* w, float dt) {
  auto t0 = std::chrono::steady_clock::now();
  size_t scratch = 0;
  for (const Group& g : w->groups)
    if (g.ctrl->has_domain) scratch = std::max(scratch, (size_t)domain_scratch_size(g.ctrl->domain));
  if (w->project_scratch.size() < scratch) w->project_scratch.resize(scratch);
  steer_schools(w);
  const double steer_ms = ms_since(t0);
  double infer_ms = 0, proj_ms = 0;
  for (Group& g : w->groups) group_step(w, g, dt, &infer_ms, &proj_ms);
  w->stats.steps++;
  w->stats.last_steering_ms = steer_ms;
  w->stats.last_inference_ms = infer_ms;
  w->stats.last_projection_ms = proj_ms;
  w->stats.last_step_ms = ms_since(t0);
  w->stats.mean_projection_distance =
      w->stats.projected_states ? w->projection_distance_sum / (double)w->stats.projected_states : 0.0;
}

}  // namespace swk
