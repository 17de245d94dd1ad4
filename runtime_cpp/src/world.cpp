// A world's lifetime, its swimmers, and its step: the fixed-rate tick loop, steering of single swimmers
// (direction, goal with arrival, path, obstacle avoidance), inference, bounds, and integration.
#include "world.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>

#include "error.h"
#include "kinematics.h"
#include "tombstone.h"

namespace swk {

static std::atomic<uint32_t> g_serial{0};

swk_world* world_create() {
  swk_world* w = new swk_world();
  uint32_t s = 0;
  while (s == 0) s = (g_serial.fetch_add(1) + 1) & ((1u << 28) - 1);  // 28 bits, never 0
  w->serial = s;
  w->magic = WORLD_LIVE;
  w->events.reserve(256);
  return w;
}

swk_id swimmer_id(const swk_world* w, uint32_t slot) { return id_make(w, ID_SWIMMER, slot, w->slots[slot].generation); }
swk_id school_id(const swk_world* w, uint32_t slot) { return id_make(w, ID_SCHOOL, slot, w->schools[slot].generation); }

Slot& world_slot(swk_world* w, swk_id id) {
  uint32_t s = id_slot(id);
  if (!id_owned(w, ID_SWIMMER, id) || s >= w->slots.size() || w->slots[s].group < 0 ||
      w->slots[s].generation != id_gen(id))
    fail(SWK_NOT_FOUND, "unknown swimmer id " + std::to_string(id));
  return w->slots[s];
}

const Slot& world_slot(const swk_world* w, swk_id id) { return world_slot(const_cast<swk_world*>(w), id); }

School& world_school(swk_world* w, swk_id id) {
  uint32_t s = id_slot(id);
  if (!id_owned(w, ID_SCHOOL, id) || s >= w->schools.size() || !w->schools[s].alive ||
      w->schools[s].generation != id_gen(id))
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
  g.J = (int)sp.joints.size();
  g.tick_s = 1.0 / (double)sp.control_rate_hz;
  float oldest = 0.f;
  for (float t : sp.past_times) oldest = std::min(oldest, t);
  g.H = sp.past_times.empty() ? 0 : (int)std::ceil(-oldest * sp.control_rate_hz) + 1;
  for (float t : sp.past_times) g.past_back.push_back(std::min(g.H - 1, (int)std::lround(-t * sp.control_rate_hz)));
  g.body_length = body_rest_length(sp);
  g.ring = gait_ring_ticks(g.tick_s);
  controller_retain(c);
  w->groups.push_back(std::move(g));
  return w->groups.back();
}

// Room for `rows` rows of `width`, growing by doubling (an exact reserve per add would copy every
// array on every add).
template <class T>
static void row_reserve(std::vector<T>& v, size_t rows, size_t width) {
  if (v.capacity() < rows * width) v.reserve(std::max(rows * width, 2 * v.capacity()));
}

// The history ring (Group::history): row n's entries, every one at its start pose at rest; the ring
// grows by doubling its rows.
static float* history_entry(Group& g, int k, size_t i) { return &g.history[((size_t)k * g.history_rows + i) * 4]; }

static void history_add_row(Group& g, size_t n, const swk_pose2& at) {
  if (g.H == 0) return;
  if (n >= g.history_rows) {
    const size_t rows = std::max<size_t>(n + 1, 2 * g.history_rows);
    std::vector<float> grown((size_t)g.H * rows * 4, 0.f);
    for (int k = 0; k < g.H && n > 0; k++)
      std::memcpy(&grown[(size_t)k * rows * 4], history_entry(g, k, 0), n * 4 * sizeof(float));
    g.history.swap(grown);
    g.history_rows = rows;
  }
  for (int k = 0; k < g.H; k++) {
    float* h = history_entry(g, k, n);
    h[0] = at.x, h[1] = at.y, h[2] = 0.f, h[3] = 0.f;
  }
}

static void history_remove_row(Group& g, size_t i, size_t last) {
  if (i == last) return;
  for (int k = 0; k < g.H; k++) std::memcpy(history_entry(g, k, i), history_entry(g, k, last), 4 * sizeof(float));
}

template <class T>
static void row_push(std::vector<T>& v, const T* src, int width) {
  v.insert(v.end(), src, src + width);
}

static bool row_ok(const float* v, int n, float limit) {
  for (int i = 0; i < n; i++)
    if (!(std::fabs(v[i]) <= limit)) return false;  // NaN fails too
  return true;
}

// The state a swimmer starts from or is reset to: the domain mean when there is one within bounds.
static void state_reset(const swk_controller* c, float* row, int S) {
  if (c->has_domain && row_ok(c->domain.mean.data(), S, SWK_STATE_LIMIT))
    std::memcpy(row, c->domain.mean.data(), S * sizeof(float));
  else
    std::fill(row, row + S, 0.f);
}

swk_id world_add_swimmer(swk_world* w, swk_controller* c, const swk_swimmer_desc& d) {
  static_assert(SWK_MAX_SWIMMERS == (1u << ID_SLOT_BITS) - 1, "ids hold a slot of ID_SLOT_BITS");
  if (w->free_slots.empty() && w->slots.size() >= SWK_MAX_SWIMMERS)
    fail(SWK_CAPACITY, "a world holds at most SWK_MAX_SWIMMERS (2^20 - 1) swimmers");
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
  row_reserve(g.ids, n + 1, 1);
  row_reserve(g.pose, n + 1, 1);
  row_reserve(g.prev_pose, n + 1, 1);
  row_reserve(g.controls, n + 1, 1);
  row_reserve(g.domain_hint, n + 1, 1);
  for (auto* v : {&g.state, &g.next_state}) row_reserve(*v, n + 1, g.S);
  for (auto* v : {&g.recurrent, &g.recurrent_out}) row_reserve(*v, n + 1, g.R);
  row_reserve(g.control, n + 1, g.C);
  row_reserve(g.trajectory, n + 1, g.T);
  row_reserve(g.desired, n + 1, 2);
  row_reserve(g.prev_joints, n + 1, g.J);
  for (auto* v : {&g.lod_div, &g.lod_active, &g.gait_lag, &g.gait_matched, &g.gait_age, &g.gait_since})
    row_reserve(*v, n + 1, 1);
  row_reserve(g.gait_offset, n + 1, g.J);

  Slot& s = w->slots[slot];
  s.group = (int)(&g - w->groups.data());
  s.index = (int)n;
  s.school = -1;
  const swk_id id = swimmer_id(w, slot);
  g.ids.push_back(id);
  g.pose.push_back(d.pose);
  g.prev_pose.push_back(d.pose);
  std::vector<float> init(g.S, 0.f);
  if (d.initial_state) std::memcpy(init.data(), d.initial_state, g.S * sizeof(float));
  else state_reset(c, init.data(), g.S);
  row_push(g.state, init.data(), g.S);
  row_push(g.next_state, init.data(), g.S);
  if (g.J) row_push(g.prev_joints, init.data() + sp.s_joint_angles, g.J);
  const float* rec = d.initial_recurrent ? d.initial_recurrent : sp.recurrent_init.data();
  row_push(g.recurrent, rec, g.R);
  row_push(g.recurrent_out, rec, g.R);
  g.control.insert(g.control.end(), g.C, 0.f);
  g.trajectory.insert(g.trajectory.end(), g.T, 0.f);
  SwimmerControl ctl;
  ctl.dir_x = std::cos(d.pose.heading);
  ctl.dir_y = std::sin(d.pose.heading);
  ctl.speed = sp.nominal_speed;
  const swk_school_params def = swk_school_params_default();
  ctl.avoid_weight = def.w_avoid;
  ctl.avoid_distance = def.avoid_distance;
  ctl.body = swk_body_steering_default();
  g.controls.push_back(ctl);
  g.desired.push_back(ctl.dir_x * ctl.speed);
  g.desired.push_back(ctl.dir_y * ctl.speed);
  history_add_row(g, n, d.pose);
  g.domain_hint.push_back(0);
  g.lod_div.push_back(1);
  g.lod_active.push_back(1);
  g.gait_lag.push_back(0);
  g.gait_matched.push_back(0);
  g.gait_age.push_back(0);
  g.gait_since.push_back(0);
  g.gait_offset.insert(g.gait_offset.end(), g.J, 0.f);
  gait_add_row(g, n);
  gait_init(g, n, init.data(), rec);
  return id;
}

template <class T>
static void row_swap_remove(std::vector<T>& v, size_t i, size_t last, int width) {
  if (width == 0) return;
  if (i != last) std::memmove(&v[i * width], &v[last * width], width * sizeof(T));
  v.resize(last * width);
}

void world_remove_swimmer(swk_world* w, swk_id id) {
  Slot& s = world_slot(w, id);
  if (s.school >= 0) school_remove_member(w, school_id(w, (uint32_t)s.school), id);
  Group& g = w->groups[s.group];
  const size_t i = s.index, last = g.ids.size() - 1;
  for (auto* v : {&g.state, &g.next_state}) row_swap_remove(*v, i, last, g.S);
  for (auto* v : {&g.recurrent, &g.recurrent_out}) row_swap_remove(*v, i, last, g.R);
  row_swap_remove(g.control, i, last, g.C);
  row_swap_remove(g.trajectory, i, last, g.T);
  row_swap_remove(g.desired, i, last, 2);
  history_remove_row(g, i, last);
  row_swap_remove(g.prev_joints, i, last, g.J);
  gait_remove_row(g, i, last);
  for (auto* v : {&g.lod_div, &g.lod_active, &g.gait_lag, &g.gait_matched, &g.gait_age, &g.gait_since})
    row_swap_remove(*v, i, last, 1);
  row_swap_remove(g.gait_offset, i, last, g.J);
  if (i != last) {
    g.ids[i] = g.ids[last];
    g.pose[i] = g.pose[last];
    g.prev_pose[i] = g.prev_pose[last];
    g.controls[i] = std::move(g.controls[last]);
    g.domain_hint[i] = g.domain_hint[last];
    w->slots[id_slot(g.ids[i])].index = (int)i;
  }
  g.ids.pop_back();
  g.pose.pop_back();
  g.prev_pose.pop_back();
  g.controls.pop_back();
  g.domain_hint.pop_back();
  s.group = -1;
  s.index = -1;
  s.generation = gen_next(s.generation);
  w->free_slots.push_back(id_slot(id));
}

void world_release(swk_world* w) {
  for (Group& g : w->groups) {
    for (InferenceBinding* b : {&g.binding[0], &g.binding[1], &g.lod_binding}) binding_release(b);
    controller_release(g.ctrl);
  }
  tombstone(w, WORLD_DEAD);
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

void school_remove_member(swk_world* w, swk_id school, swk_id swimmer) {
  School& sc = world_school(w, school);
  Slot& s = world_slot(w, swimmer);
  auto it = std::find(sc.members.begin(), sc.members.end(), swimmer);
  if (it == sc.members.end()) fail(SWK_NOT_FOUND, "swimmer is not a member of this school");
  sc.members.erase(it);
  sc.bodies_fresh = false;
  s.school = -1;
  w->groups[s.group].controls[s.index].mode = CONTROL_DIRECTION;
}

static void event_push(swk_world* w, swk_id id, swk_event_type type) {
  if (w->events.size() >= SWK_MAX_EVENTS) {
    w->stats.events_dropped++;
    return;
  }
  w->events.push_back(swk_event{id, (int32_t)type, w->tick_in_step});
}

// Waypoint following shared by swimmers and schools: the point to head for. Returns true when a
// looping path wrapped to its first point.
static bool path_target(const std::vector<float>& path, int* next, bool loop, float x, float y, float reach,
                        float* tx, float* ty) {
  const int n = (int)path.size() / 2;
  bool wrapped = false;
  for (int guard = 0; guard < n; guard++) {
    float dx = path[2 * *next] - x, dy = path[2 * *next + 1] - y;
    if (dx * dx + dy * dy > reach * reach) break;
    if (*next + 1 < n) (*next)++;
    else if (loop) *next = 0, wrapped = true;
    else break;
  }
  *tx = path[2 * *next];
  *ty = path[2 * *next + 1];
  return wrapped;
}

// Steers the schools' members whose controllers tick in round r (all of them without level of detail).
// Level of detail: asked to turn (its desired velocity farther than LOD_TURN_RAD off its heading).
static bool turn_asked(const swk_pose2& p, const float* desired) {
  const float c = std::cos(p.heading), s = std::sin(p.heading);
  const float along = c * desired[0] + s * desired[1], across = c * desired[1] - s * desired[0];
  return (along != 0.f || across != 0.f) && std::fabs(std::atan2(across, along)) > LOD_TURN_RAD;
}

// Path following (swk_path_following): every steered member's own point on the school's path, and the
// factor on the school's speed that makes one behind the school catch up. A member not steered this
// tick (level of detail) keeps the progress of its last one: it heads for no point, but still counts in
// the school's progress.
static void follow_path(swk_world* w, School& sc, SteerTarget* target) {
  const int n = (int)sc.members.size(), npts = (int)sc.path.size() / 2;
  const swk_path_following& f = sc.follow;
  const float ahead = f.lookahead * sc.params.speed;
  const float lane = f.lane > 0.f ? f.lane : sc.params.neighbor_radius;
  sc.goals.resize(2 * (size_t)n);
  sc.pace.resize(n);
  sc.progress.resize(n);
  // Progress is compared round a loop, not across its seam: each member's offset from the first one's,
  // wrapped into half a lap either way.
  double lap = 0.0;
  for (int k = 0; sc.loop && npts > 1 && k < npts; k++) {
    const int k1 = (k + 1) % npts;
    lap += std::hypot(sc.path[2 * k1] - sc.path[2 * k], sc.path[2 * k1 + 1] - sc.path[2 * k + 1]);
  }
  double ref = 0.0;
  for (int i = 0; i < n; i++) {
    const Slot& s = w->slots[id_slot(sc.members[i])];
    Group& g = w->groups[s.group];
    PathCursor& cur = g.controls[s.index].cursor;
    if (cur.version != sc.path_version) cur = PathCursor{-1, 0, sc.path_version};
    if (!sc.active[i] && cur.seg >= 0) sc.progress[i] = cur.progress;
    else sc.progress[i] = path_follow(sc.path.data(), npts, sc.loop, sc.pos[2 * i], sc.pos[2 * i + 1], ahead, lane,
                                      PATH_DETOUR_BL * g.body_length, w->circles.data(), (int)w->circles.size(),
                                      w->planes.data(), (int)w->planes.size(), &cur, &sc.goals[2 * i],
                                      &sc.goals[2 * i + 1]);
    if (i == 0) ref = sc.progress[0];
    if (lap > 1e-6) {  // std::remainder's wrap, without its exact (and costly) reduction
      const double x = (double)sc.progress[i] - ref;
      sc.progress[i] = (float)(x - lap * std::nearbyint(x / lap));
    }
  }
  // Behind whom a member catches up: the school's mean progress, but never more than CATCH_UP_REAR_BL
  // ahead of the school's rear (its members' lower quartile of progress less half the interquartile
  // range: the rear end of a school spread evenly along the path, whatever a few stragglers do). Measured
  // from the mean alone, the rear half of a school many body lengths long would hurry into the front.
  double mean = 0.0;
  for (int i = 0; i < n; i++) mean += sc.progress[i] / n;
  sc.ranked.assign(sc.progress.begin(), sc.progress.end());
  auto quantile = [&](float q) {
    auto at = sc.ranked.begin() + (ptrdiff_t)std::lround(q * (float)(n - 1));
    std::nth_element(sc.ranked.begin(), at, sc.ranked.end());
    return *at;
  };
  // The school's front, the same way (upper quartile plus half the interquartile range), or its mean if
  // that is ahead: a member beyond it does not rejoin (below). Members ahead are not slowed: easing off
  // a leader lost no fewer members over 16 seeds (docs/results/2026-12-25-leaders-and-rock-flanks.md).
  const float q1 = quantile(0.25f), q3 = quantile(0.75f), rear = q1 - 0.5f * (q3 - q1), front = q3 + 0.5f * (q3 - q1);
  const float to = std::max((float)mean, front);
  for (int i = 0; i < n; i++) {
    const Slot& s = w->slots[id_slot(sc.members[i])];
    const float L = std::max(w->groups[s.group].body_length, 1e-3f);
    const float from = std::min((float)mean, rear + CATCH_UP_REAR_BL * L);
    const float lag = from - sc.progress[i];
    const float u = std::min(1.f, std::max(0.f, (lag - CATCH_UP_FROM_BL * L) / (CATCH_UP_FULL_BL * L)));
    sc.pace[i] = std::isfinite(u) ? 1.f + (f.catch_up - 1.f) * u : 1.f;
  }
  // A member strayed from the school (farther from its core, the median position of the members between
  // its progress quartiles, than twice the members' median distance from it plus REJOIN_BL body lengths)
  // and not ahead of its front heads for the core instead of its own point, until it is back within the
  // median distance plus a body length. Its own point can lead it along the path but a lap section away
  // from the school: a member pushed into a loop's inside, or kept off the path by a lane as wide as the
  // loop, takes its place on the loop's far side.
  auto core_median = [&](int axis) {
    int k = 0;
    for (int i = 0; i < n; i++)
      if (sc.progress[i] >= q1 && sc.progress[i] <= q3) sc.ranked[k++] = sc.pos[2 * i + axis];
    if (k == 0) return NAN;
    std::nth_element(sc.ranked.begin(), sc.ranked.begin() + k / 2, sc.ranked.begin() + k);
    return sc.ranked[k / 2];
  };
  const float cx = core_median(0), cy = core_median(1);
  if (std::isfinite(cx) && std::isfinite(cy)) {
    auto dist2 = [&](int i) {
      const float dx = sc.pos[2 * i] - cx, dy = sc.pos[2 * i + 1] - cy;
      return dx * dx + dy * dy;
    };
    for (int i = 0; i < n; i++) sc.ranked[i] = dist2(i);
    const float spread = std::sqrt(quantile(0.5f));
    for (int i = 0; i < n; i++) {
      if (!sc.active[i]) continue;
      const Slot& s = w->slots[id_slot(sc.members[i])];
      Group& g = w->groups[s.group];
      bool& back = g.controls[s.index].cursor.rejoining;
      const float L = std::max(g.body_length, 1e-3f);
      const float d = std::sqrt(dist2(i));
      if (sc.progress[i] - to > CATCH_UP_FROM_BL * L || d < spread + L) back = false;
      else if (d > 2.f * spread + REJOIN_BL * L) back = true;
      if (back) sc.goals[2 * i] = cx, sc.goals[2 * i + 1] = cy;
    }
  }
  target->points = sc.goals.data();
  target->pace = sc.pace.data();
}

static void steer_schools(swk_world* w, int r) {
  const bool lod_on = w->camera && w->lod_band_count > 0;
  for (School& sc : w->schools) {
    if (!sc.alive || sc.members.empty()) continue;
    const int n = (int)sc.members.size();
    sc.pos.resize(2 * n);
    sc.vel.resize(2 * n);
    sc.out.resize(2 * n);
    sc.active.resize(n);
    sc.engaged.resize(n);
    int steered = 0;
    for (int i = 0; i < n; i++) {
      const Slot& s = w->slots[id_slot(sc.members[i])];
      const Group& g = w->groups[s.group];
      sc.active[i] = g.ticks_due > r && g.lod_active[s.index];
      steered += sc.active[i];
    }
    if (steered == 0) continue;
    float cx = 0, cy = 0;
    const bool bodies = sc.body.enabled != 0;
    // The bodies contact resolution left after the last tick are where the members stand; otherwise
    // they are placed anew.
    const bool fresh = bodies && sc.bodies_fresh && sc.bodies.n == n;
    if (bodies && !fresh) sc.bodies.clear();
    sc.bodies_fresh = false;
    for (int i = 0; i < n; i++) {
      const Slot& s = w->slots[id_slot(sc.members[i])];
      const Group& g = w->groups[s.group];
      const swk_pose2& p = g.pose[s.index];
      const ControllerSpec& sp = g.ctrl->spec;
      const float* st = &g.state[(size_t)s.index * g.S];
      sc.pos[2 * i] = p.x;
      sc.pos[2 * i + 1] = p.y;
      root_world_velocity(p, st[sp.s_root_velocity], st[sp.s_root_velocity + 1], &sc.vel[2 * i], &sc.vel[2 * i + 1]);
      if (bodies && !fresh) bodies_add(&sc.bodies, sp, p, st + sp.s_joint_angles, g.body_length);
      cx += p.x;
      cy += p.y;
    }
    SteerTarget target = sc.target;
    if (!sc.path.empty()) {
      // The school's centroid walks the path, so stragglers do not pull the waypoint back.
      target.active = true;
      path_target(sc.path, &sc.path_next, sc.loop, cx / n, cy / n, 2.0f * sc.params.neighbor_radius, &target.x,
                  &target.y);
      if (sc.follow.enabled) follow_path(w, sc, &target);
    }
    sc.near_valid = bodies;  // the steering lists the pairs close enough to touch after this tick
    steering_compute(sc.params, sc.pos.data(), sc.vel.data(), n, target, w->circles.data(), (int)w->circles.size(),
                     w->planes.data(), (int)w->planes.size(), &sc.scratch, sc.out.data(), bodies ? &sc.bodies : nullptr,
                     &sc.body, steered < n ? sc.active.data() : nullptr, lod_on ? sc.engaged.data() : nullptr);
    for (int i = 0; i < n; i++) {
      if (!sc.active[i]) continue;
      const Slot& s = w->slots[id_slot(sc.members[i])];
      Group& g = w->groups[s.group];
      g.controls[s.index].engaged = lod_on && (sc.engaged[i] != 0 || turn_asked(g.pose[s.index], &sc.out[2 * i]));
      float* d = &g.desired[2 * s.index];
      d[0] = sc.out[2 * i];
      d[1] = sc.out[2 * i + 1];
    }
  }
}

static void contacts_add(swk_world* w, const ContactStats& st, size_t looked) {
  w->contacts.member_pairs += st.member_pairs;
  w->contacts.obstacle_contacts += st.obstacle_contacts;
  w->contacts.moved += st.moved;
  w->contacts.swimmer_ticks += looked;
  w->contacts.total_move_m += st.total_move;
  w->contacts.max_move_m = std::max(w->contacts.max_move_m, st.max_move);
}

// Contact resolution after a tick (swk_body_steering.resolve): school members out of each other and of
// obstacles, single swimmers with avoidance out of obstacles. Moves roots only; states are untouched.
static void resolve_contacts(swk_world* w) {
  const Circle* ci = w->circles.data();
  const HalfPlane* pl = w->planes.data();
  const int nc = (int)w->circles.size(), np = (int)w->planes.size();
  for (School& sc : w->schools) {
    if (!sc.alive || sc.members.empty() || !sc.body.enabled || !sc.body.resolve) continue;
    const int n = (int)sc.members.size();
    // The capsules the steering measured its close pairs on: resolution bounds their gaps from them.
    if (sc.near_valid) sc.scratch.steer_caps.swap(sc.bodies.caps);
    else sc.scratch.steer_caps.clear();
    sc.bodies.clear();
    for (int i = 0; i < n; i++) {
      const Slot& s = w->slots[id_slot(sc.members[i])];
      const Group& g = w->groups[s.group];
      const ControllerSpec& sp = g.ctrl->spec;
      bodies_add(&sc.bodies, sp, g.pose[s.index], &g.state[(size_t)s.index * g.S + sp.s_joint_angles], g.body_length);
    }
    w->contact_disp.resize(2 * (size_t)n);
    contacts_add(w, contacts_resolve(sc.bodies, ci, nc, pl, np, true, sc.near_valid, &sc.scratch,
                                     w->contact_disp.data()), n);
    sc.near_valid = false;
    for (int i = 0; i < n; i++) {
      const Slot& s = w->slots[id_slot(sc.members[i])];
      swk_pose2& p = w->groups[s.group].pose[s.index];
      p.x += w->contact_disp[2 * i];
      p.y += w->contact_disp[2 * i + 1];
    }
    sc.bodies_fresh = true;
  }
  if (nc + np == 0) return;
  w->contact_disp.resize(2);
  for (Group& g : w->groups) {
    const ControllerSpec& sp = g.ctrl->spec;
    for (size_t i = 0; i < g.ids.size(); i++) {
      const SwimmerControl& c = g.controls[i];
      if (c.mode == CONTROL_SCHOOL || !c.body.enabled || !c.body.resolve || !(c.avoid_weight > 0.f)) continue;
      g.solo.clear();
      bodies_add(&g.solo, sp, g.pose[i], &g.state[i * g.S + sp.s_joint_angles], g.body_length);
      SteerScratch none;
      contacts_add(w, contacts_resolve(g.solo, ci, nc, pl, np, false, false, &none, w->contact_disp.data()), 1);
      g.pose[i].x += w->contact_disp[0];
      g.pose[i].y += w->contact_disp[1];
    }
  }
}

// A single swimmer's desired world velocity: its direction, goal or path waypoint, with arrival at the
// final point (idle: no turning, zero speed) and obstacle avoidance.
// steer false (a row between its controller ticks): only the goal's distance and arrival, and the path's
// waypoints, with their events.
static void desired_velocity(swk_world* w, Group& g, size_t i, bool steer = true) {
  const swk_pose2& p = g.pose[i];
  SwimmerControl& c = g.controls[i];
  float* out = &g.desired[2 * i];
  float dx = c.dir_x, dy = c.dir_y, speed = c.speed;
  c.goal_distance = 0.f;
  c.avoiding = false;
  if (c.mode == CONTROL_GOAL || c.mode == CONTROL_PATH) {
    float tx = c.goal_x, ty = c.goal_y;
    bool final_point = c.mode == CONTROL_GOAL;
    if (c.mode == CONTROL_PATH) {
      if (path_target(c.path, &c.path_next, c.loop, p.x, p.y, std::max(0.4f, c.arrival_radius), &tx, &ty))
        event_push(w, g.ids[i], SWK_EVENT_PATH_LOOPED);
      final_point = !c.loop && c.path_next + 1 == (int)c.path.size() / 2;
    }
    dx = tx - p.x;
    dy = ty - p.y;
    const float d = std::sqrt(dx * dx + dy * dy);
    c.goal_distance = d;
    if (final_point) {
      if (!c.arrived && d <= c.arrival_radius) {
        c.arrived = true;
        event_push(w, g.ids[i], SWK_EVENT_ARRIVED);
        if (c.mode == CONTROL_PATH && !c.path_finished) {
          c.path_finished = true;
          event_push(w, g.ids[i], SWK_EVENT_PATH_FINISHED);
        }
      } else if (c.arrived && d > 2.f * c.arrival_radius) {
        c.arrived = false;  // drifted off: swim back
      }
    }
    if (c.arrived) {
      // Idle: ask for no motion along the current heading, so nothing turns it.
      dx = std::cos(p.heading);
      dy = std::sin(p.heading);
      speed = 0.f;
    } else {
      // Arrive: slow down over the last half metre instead of circling the goal at full speed.
      speed *= std::min(1.f, d / 0.5f);
    }
  }
  if (!steer) return;
  // Level of detail: within LOD_GOAL_NEAR_S of its goal or path point it runs every tick (arrives).
  c.engaged = (c.mode == CONTROL_GOAL || c.mode == CONTROL_PATH) && !c.arrived &&
              c.goal_distance < c.arrival_radius + LOD_GOAL_NEAR_S * c.speed;
  const float m = std::sqrt(dx * dx + dy * dy);
  if (m < 1e-6f) {
    dx = std::cos(p.heading);
    dy = std::sin(p.heading);
  } else {
    dx /= m;
    dy /= m;
  }
  if (c.avoid_weight > 0.f && !c.arrived && (!w->circles.empty() || !w->planes.empty())) {
    const ControllerSpec& sp = g.ctrl->spec;
    const float* st = &g.state[i * g.S];
    float vx, vy, ax = 0.f, ay = 0.f;
    root_world_velocity(p, st[sp.s_root_velocity], st[sp.s_root_velocity + 1], &vx, &vy);
    const Circle* ci = w->circles.data();
    const HalfPlane* pl = w->planes.data();
    const int nc = (int)w->circles.size(), np = (int)w->planes.size();
    if (c.body.enabled) {
      // By its body, as a school member: from where it is and from where it will be `lookahead` on;
      // an obstacle about to touch its front slows it.
      g.solo.clear();
      bodies_add(&g.solo, sp, p, st + sp.s_joint_angles, g.body_length);
      const float tau = c.body.lookahead;
      float crowd = avoid_obstacles_body(g.solo, 0, 0.f, 0.f, vx, vy, dx, dy, c.avoid_distance, c.body.clearance, ci,
                                         nc, pl, np, &ax, &ay);
      crowd = std::max(crowd, avoid_obstacles_body(g.solo, 0, tau * vx, tau * vy, vx, vy, dx, dy, c.avoid_distance,
                                                   c.body.clearance, ci, nc, pl, np, &ax, &ay));
      speed *= 1.f - 0.75f * crowd;
    } else {
      // As for schools: avoid from where it is and from where it will be in half a second.
      avoid_obstacles(p.x, p.y, vx, vy, c.avoid_distance, ci, nc, pl, np, &ax, &ay);
      avoid_obstacles(p.x + 0.5f * vx, p.y + 0.5f * vy, vx, vy, c.avoid_distance, ci, nc, pl, np, &ax, &ay);
    }
    const float nx = dx + c.avoid_weight * ax, ny = dy + c.avoid_weight * ay;
    const float nm = std::sqrt(nx * nx + ny * ny);
    if (nm > 1e-6f && std::isfinite(nm)) {
      c.avoiding = ax != 0.f || ay != 0.f;
      c.engaged = c.engaged || c.avoiding;
      dx = nx / nm;
      dy = ny / nm;
    }
  }
  out[0] = dx * speed;
  out[1] = dy * speed;
  c.engaged = c.engaged || (!c.arrived && turn_asked(p, out));
}

// The waypoints still ahead of swimmer i on its way to a goal or along a path (none in the other modes,
// when arrived, or while avoiding an obstacle): what its motion-matching desired trajectory walks.
static int route_points(Group& g, size_t i) {
  const SwimmerControl& c = g.controls[i];
  g.route.clear();
  if (c.arrived || c.avoiding) return 0;
  if (c.mode == CONTROL_GOAL) {
    g.route.push_back(c.goal_x);
    g.route.push_back(c.goal_y);
  } else if (c.mode == CONTROL_PATH) {
    const int n = (int)c.path.size() / 2;
    for (int k = 0; k < n; k++) {
      const int p = c.path_next + k;
      if (p >= n && !c.loop) break;
      g.route.push_back(c.path[2 * (p % n)]);
      g.route.push_back(c.path[2 * (p % n) + 1]);
    }
  }
  return (int)g.route.size() / 2;
}

// The controller's own control vector from the desired world velocity.
static void control_build(Group& g, size_t i, float* ctl) {
  const ControllerSpec& sp = g.ctrl->spec;
  const swk_pose2& p = g.pose[i];
  const float c = std::cos(p.heading), s = std::sin(p.heading);
  const float* dv = &g.desired[2 * i];
  const float lvx = c * dv[0] + s * dv[1], lvy = -s * dv[0] + c * dv[1];  // into the root frame
  if (sp.kind != SWK_KIND_MOTION_MATCHING) {
    const float m = std::sqrt(lvx * lvx + lvy * lvy);
    ctl[sp.c_target] = m > 1e-6f ? lvx / m : 1.f;
    ctl[sp.c_target + 1] = m > 1e-6f ? lvy / m : 0.f;
    // The requested speed, clamped into the range the controller learned (it knows nothing outside).
    if (sp.c_speed >= 0) ctl[sp.c_speed] = std::min(std::max(m, sp.speed_low), sp.speed_high);
    return;
  }
  // Desired trajectory: toward a goal or along a path, the route walked at the desired speed (ending
  // on the final point); otherwise the straight line the desired velocity traces from the current root.
  const int npts = route_points(g, i);
  if (npts > 0) {
    route_trajectory(p.x, p.y, p.heading, g.route.data(), npts, std::sqrt(dv[0] * dv[0] + dv[1] * dv[1]),
                     sp.future_times.data(), (int)sp.future_times.size(), ctl + sp.c_desired);
  }
  for (size_t k = 0; k < sp.future_times.size() && npts == 0; k++) {
    float* o = ctl + sp.c_desired + 4 * k;
    const float t = sp.future_times[k];
    o[0] = lvx * t;
    o[1] = lvy * t;
    o[2] = lvx;
    o[3] = lvy;
  }
  // Past trajectory: recorded root positions and velocities, in the current root frame.
  for (size_t k = 0; k < sp.past_times.size(); k++) {
    int e = g.history_head - g.past_back[k];  // both in [0, H)
    if (e < 0) e += g.H;
    const float* h = history_entry(g, e, i);
    float* o = ctl + sp.c_past + 4 * k;
    const float rx = h[0] - p.x, ry = h[1] - p.y;
    o[0] = c * rx + s * ry;
    o[1] = -s * rx + c * ry;
    o[2] = c * h[2] + s * h[3];
    o[3] = -s * h[2] + c * h[3];
  }
}

static double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// An idle (arrived) swimmer comes to rest: its root velocities decay with a half-second time constant
// instead of following the prediction, so it neither drifts off nor turns. With `joints` its joint angles
// decay too (a glide); otherwise they keep the controller's gait.
static void settle(const ControllerSpec& sp, const float* old_state, float* ns, int J, double tick_s, bool joints) {
  const float k = (float)std::exp(-tick_s / 0.5);
  for (int a : {sp.s_root_velocity, sp.s_com_velocity}) {
    ns[a] = old_state[a] * k;
    ns[a + 1] = old_state[a + 1] * k;
  }
  ns[sp.s_root_angular] = old_state[sp.s_root_angular] * k;
  for (int j = 0; j < J && joints; j++) {
    ns[sp.s_joint_angles + j] = old_state[sp.s_joint_angles + j] * k;
    ns[sp.s_joint_velocities + j] = (float)((ns[sp.s_joint_angles + j] - old_state[sp.s_joint_angles + j]) / tick_s);
  }
}

// The rows running their controller this tick, gathered into dense arrays (all rows: in place), one
// batched inference, and the outputs scattered back.
static void group_infer(Group& g) {
  const int n = (int)g.ids.size(), m = g.active;
  if (m == n) {
    controller_run(g.ctrl, &g.binding[g.flip], n, g.state.data(), g.control.data(), g.R ? g.recurrent.data() : nullptr,
                   g.next_state.data(), g.R ? g.recurrent_out.data() : nullptr, g.T ? g.trajectory.data() : nullptr);
    return;
  }
  g.lod_rows.clear();
  for (int i = 0; i < n; i++)
    if (g.lod_active[i]) g.lod_rows.push_back(i);
  g.c_state.resize((size_t)m * g.S);
  g.c_next.resize((size_t)m * g.S);
  g.c_control.resize((size_t)m * g.C);
  g.c_recurrent.resize((size_t)m * g.R);
  g.c_recurrent_out.resize((size_t)m * g.R);
  g.c_trajectory.resize((size_t)m * g.T);
  auto move = [](std::vector<float>& from, std::vector<float>& to, int width, int row, int dense, bool gather) {
    float* a = &from[(size_t)row * width];
    float* b = &to[(size_t)dense * width];
    if (gather) std::memcpy(b, a, width * sizeof(float));
    else std::memcpy(a, b, width * sizeof(float));
  };
  for (int k = 0; k < m; k++) {
    const int i = g.lod_rows[k];
    move(g.state, g.c_state, g.S, i, k, true);
    move(g.control, g.c_control, g.C, i, k, true);
    if (g.R) move(g.recurrent, g.c_recurrent, g.R, i, k, true);
  }
  controller_run(g.ctrl, &g.lod_binding, m, g.c_state.data(), g.c_control.data(), g.R ? g.c_recurrent.data() : nullptr,
                 g.c_next.data(), g.R ? g.c_recurrent_out.data() : nullptr, g.T ? g.c_trajectory.data() : nullptr);
  for (int k = 0; k < m; k++) {
    const int i = g.lod_rows[k];
    move(g.next_state, g.c_next, g.S, i, k, false);
    if (g.R) move(g.recurrent_out, g.c_recurrent_out, g.R, i, k, false);
    if (g.T) move(g.trajectory, g.c_trajectory, g.T, i, k, false);
  }
}

// One control tick of one group: controls, one batched inference, then per swimmer reset / projection
// / glide / joint limits / bounds / integration. Rows between their controller ticks (level of
// detail) play on from their own recent past instead (gait_continue) and keep their recurrent state.
static void group_tick(swk_world* w, Group& g, double* steer_ms, double* infer_ms, double* proj_ms) {
  const int n = (int)g.ids.size();
  if (n == 0) return;
  const ControllerSpec& sp = g.ctrl->spec;
  std::copy(g.pose.begin(), g.pose.end(), g.prev_pose.begin());
  for (int i = 0; i < n && g.J; i++)
    std::memcpy(&g.prev_joints[(size_t)i * g.J], &g.state[(size_t)i * g.S + sp.s_joint_angles], g.J * sizeof(float));
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; i++) {
    const bool run = g.lod_active[i] != 0;
    if (g.controls[i].mode != CONTROL_SCHOOL) desired_velocity(w, g, i, run);
    if (run) control_build(g, i, &g.control[(size_t)i * g.C]);
  }
  *steer_ms += ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  if (g.active > 0) group_infer(g);
  *infer_ms += ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  const bool project = w->projection && g.ctrl->has_domain;
  const bool speed_input = (controller_capabilities(sp) & SWK_CAP_SPEED) != 0;
  for (int i = 0; i < n; i++) {
    SwimmerControl& ctl = g.controls[i];
    float* ns = &g.next_state[(size_t)i * g.S];
    float* nr = g.R ? &g.recurrent_out[(size_t)i * g.R] : nullptr;
    float* tr = g.T ? &g.trajectory[(size_t)i * g.T] : nullptr;
    const bool idle = ctl.arrived && ctl.mode != CONTROL_SCHOOL;
    const bool run = g.lod_active[i] != 0;
    bool reset = false;
    if (!run) {
      // Between its controller ticks: an idle row settles as on them, another plays on from its past.
      if (idle) {
        std::memcpy(ns, &g.state[(size_t)i * g.S], g.S * sizeof(float));
        settle(sp, &g.state[(size_t)i * g.S], ns, g.J, g.tick_s, !speed_input);
        if (nr) std::memcpy(nr, &g.recurrent[(size_t)i * g.R], g.R * sizeof(float));
      } else {
        gait_continue(g, i);
      }
    } else {
      ctl.projected = false;
    }
    // A NaN or a runaway value never reaches the pose: reset this swimmer's state, keep everyone else's.
    const bool nonfinite = run && (!row_ok(ns, g.S, INFINITY) || (nr && !row_ok(nr, g.R, INFINITY)) ||
                                   (tr && !row_ok(tr, g.T, INFINITY)));
    const bool beyond = run && !nonfinite && (!row_ok(ns, g.S, SWK_STATE_LIMIT) || (tr && !row_ok(tr, g.T, SWK_STATE_LIMIT)));
    if (nonfinite || beyond) {
      state_reset(g.ctrl, ns, g.S);
      if (nr) std::memcpy(nr, sp.recurrent_init.data(), g.R * sizeof(float));
      if (tr) std::fill(tr, tr + g.T, 0.f);
      if (nonfinite) w->stats.nonfinite_resets++;
      else w->stats.bound_resets++;
      event_push(w, g.ids[i], SWK_EVENT_RESET);
      reset = true;
    } else if (run) {
      if (project && !(idle && !speed_input)) {
        float moved = domain_project(g.ctrl->domain, ns, &g.domain_hint[i], w->project_scratch.data());
        if (moved > 0.f) {
          w->stats.projected_states++;
          w->projection_distance_sum += moved;
          ctl.projected = true;
          event_push(w, g.ids[i], SWK_EVENT_PROJECTED);
        }
      }
      // Idle: a controller asked for zero speed keeps its gait while the root settles; one without a
      // speed input glides.
      if (idle) settle(sp, &g.state[(size_t)i * g.S], ns, g.J, g.tick_s, !speed_input);
    }
    for (int j = 0; j < g.J; j++) {  // joint limits, then the state bound (a model's limits may exceed it)
      float& a = ns[sp.s_joint_angles + j];
      a = std::min(std::max(a, sp.joints[j].lower), sp.joints[j].upper);
      a = std::min(std::max(a, -SWK_STATE_LIMIT), SWK_STATE_LIMIT);
    }
    swk_pose2& pose = g.pose[i];
    root_integrate(&pose, ns[sp.s_root_velocity], ns[sp.s_root_velocity + 1], ns[sp.s_root_angular], (float)g.tick_s);
    if (!(std::fabs(pose.x) <= SWK_POSITION_LIMIT && std::fabs(pose.y) <= SWK_POSITION_LIMIT &&
          std::isfinite(pose.heading))) {
      // Left the world's bounds: stop at the edge, at rest.
      pose = g.prev_pose[i];
      state_reset(g.ctrl, ns, g.S);
      w->stats.bound_resets++;
      event_push(w, g.ids[i], SWK_EVENT_RESET);
      reset = true;
    }
    if (reset) gait_init(g, i, ns, nr);
  }
  // Every row of next_state and recurrent_out was written this tick (by its controller, its play-back,
  // its settling or its reset), so they become the state by a swap, not a copy (the recurrent state is
  // most of a row: 256 floats for an LSTM controller).
  std::swap(g.state, g.next_state);
  if (g.R) std::swap(g.recurrent, g.recurrent_out);
  g.flip ^= 1;
  g.gait_head = (g.gait_head + 1) % g.ring;
  for (int i = 0; i < n; i++) gait_observe(g, i, g.lod_active[i] != 0);
  if (g.H) {
    g.history_head = (g.history_head + 1) % g.H;
    for (int i = 0; i < n; i++) {
      float* h = history_entry(g, g.history_head, i);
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
  w->events.clear();
  size_t scratch = 0;
  for (const Group& g : w->groups)
    if (g.ctrl->has_domain) scratch = std::max(scratch, (size_t)domain_scratch_size(g.ctrl->domain));
  if (w->project_scratch.size() < scratch) w->project_scratch.resize(scratch);
  // The accumulator: each group runs the ticks that bring its simulated time level with or just past
  // the time reached. A remainder within 1e-4 tick is float rounding of the caller's dt and is dropped,
  // so dt = 1 / rate stays exactly one tick per step however long the game runs.
  int rounds = 0;
  for (Group& g : w->groups) {
    g.ahead_s -= dt;
    int due = 0;
    const double eps = 1e-4 * g.tick_s;
    while (g.ahead_s < -eps) {
      g.ahead_s += g.tick_s;
      due++;
    }
    if (std::fabs(g.ahead_s) < eps) g.ahead_s = 0.0;
    if (due > SWK_MAX_TICKS_PER_STEP) {
      w->stats.dropped_ticks += (uint64_t)(due - SWK_MAX_TICKS_PER_STEP);
      due = SWK_MAX_TICKS_PER_STEP;
      g.ahead_s = 0.0;  // the hitch's remaining time is dropped
    }
    g.ticks_due = due;
    rounds = std::max(rounds, due);
  }
  double steer_ms = 0, infer_ms = 0, proj_ms = 0;
  for (int r = 0; r < rounds; r++) {
    w->tick_in_step = (uint32_t)r;
    auto s0 = std::chrono::steady_clock::now();
    for (Group& g : w->groups)
      if (g.ticks_due > r) lod_assign(w, g);
    steer_schools(w, r);
    steer_ms += ms_since(s0);
    for (Group& g : w->groups)
      if (g.ticks_due > r) group_tick(w, g, &steer_ms, &infer_ms, &proj_ms);
    s0 = std::chrono::steady_clock::now();
    resolve_contacts(w);
    steer_ms += ms_since(s0);
  }
  w->stats.steps++;
  w->stats.ticks += (uint64_t)rounds;
  w->stats.last_steering_ms = steer_ms;
  w->stats.last_inference_ms = infer_ms;
  w->stats.last_projection_ms = proj_ms;
  w->stats.last_step_ms = ms_since(t0);
  w->stats.mean_projection_distance =
      w->stats.projected_states ? w->projection_distance_sum / (double)w->stats.projected_states : 0.0;
}

float group_alpha(const swk_world* w, const Group& g) {
  if (!w->interpolation) return 1.f;
  const double a = 1.0 - g.ahead_s / g.tick_s;
  return (float)std::min(1.0, std::max(1e-6, a));
}

swk_pose2 swimmer_pose(const swk_world* w, const Group& g, size_t i) {
  const float a = group_alpha(w, g);
  const swk_pose2 &p0 = g.prev_pose[i], &p1 = g.pose[i];
  if (a >= 1.f) return p1;
  return swk_pose2{p0.x + a * (p1.x - p0.x), p0.y + a * (p1.y - p0.y),
                   wrap_angle(p0.heading + a * wrap_angle(p1.heading - p0.heading))};
}

void swimmer_links(const swk_world* w, const Group& g, size_t i, swk_transform2* out) {
  const ControllerSpec& sp = g.ctrl->spec;
  const float a = group_alpha(w, g);
  float ja[MAX_LINKS];
  for (int j = 0; j < g.J; j++) {
    const float j1 = g.state[i * g.S + sp.s_joint_angles + j], j0 = g.prev_joints[i * g.J + j];
    ja[j] = j0 + a * (j1 - j0);
  }
  links_compute(sp, swimmer_pose(w, g, i), ja, out);
  // Only a model whose anchors approach the float range can overflow here: such a link reads back at
  // its parent's origin rather than as Inf (the root is always finite).
  for (const swk_joint_desc& jd : sp.joints)
    if (!(std::isfinite(out[jd.child].x) && std::isfinite(out[jd.child].y))) {
      out[jd.child].x = out[jd.parent].x;
      out[jd.child].y = out[jd.parent].y;
    }
  for (size_t k = 0; k < sp.links.size(); k++) out[k].angle = wrap_angle(out[k].angle);
}

}  // namespace swk
