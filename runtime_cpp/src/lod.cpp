// Level of detail for big worlds: which rows run their controller on a tick (bands by distance from the
// camera, staggered so each tick runs an even share of a band), and how a row moves on between its
// controller ticks (it plays on from the state of its own recent past most like its present one, its
// joint angles fading from its own into the past's).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "world.h"

namespace swk {

constexpr double GAIT_RING_S = 1.5;     // s of its own past states a row keeps (a beat of 0.67 Hz or faster)
constexpr double GAIT_MIN_LAG_S = 0.3;  // s: a match at least this far back (more than SWK_MAX_LOD_DIVISOR ticks)
constexpr int GAIT_LAG_WINDOW = 3;      // ticks either side of the last match searched again
constexpr int GAIT_RING_MAX = 96;       // ticks a row's ring keeps at most

void lod_assign(const swk_world* w, Group& g) {
  const size_t n = g.ids.size();
  g.lod_tick++;
  g.active = 0;
  if (!w->camera || w->lod_band_count == 0) {
    std::fill(g.lod_div.begin(), g.lod_div.end(), (uint8_t)1);
    std::fill(g.lod_active.begin(), g.lod_active.end(), (uint8_t)1);
    g.active = (int)n;
    return;
  }
  const uint16_t hold = (uint16_t)std::min(65535.0, std::ceil(LOD_ENGAGED_HOLD_S / g.tick_s));
  float d2[SWK_MAX_LOD_BANDS];
  for (int b = 0; b < w->lod_band_count; b++) d2[b] = w->lod_bands[b].distance * w->lod_bands[b].distance;
  for (size_t i = 0; i < n; i++) {
    const float dx = g.pose[i].x - w->camera_x, dy = g.pose[i].y - w->camera_y, r2 = dx * dx + dy * dy;
    uint32_t div = 1;
    // A row whose ring does not hold its own motion yet (new or reset), or whose steering was engaged
    // (a neighbour about to touch or closing, an obstacle near, its goal or path point near) within the
    // last LOD_ENGAGED_HOLD_S, runs every tick.
    SwimmerControl& c = g.controls[i];
    if (c.engaged) c.engaged_ticks = hold, c.engaged = false;
    else if (c.engaged_ticks > 0) c.engaged_ticks--;
    const bool free = g.gait_age[i] >= g.ring && c.engaged_ticks == 0;
    for (int b = 0; b < w->lod_band_count && r2 >= d2[b] && free; b++) div = w->lod_bands[b].divisor;
    // The band's members spread over its ticks by a hash of their slot (stable under swap-remove).
    const uint32_t cur = g.lod_div[i], stagger = (uint32_t)((id_slot(g.ids[i]) * 2654435761u) >> 8);
    const bool run = div < cur || (g.lod_tick + stagger) % cur == 0;
    g.lod_active[i] = run;
    if (run) g.lod_div[i] = (uint8_t)div;
    g.active += run;
  }
}

int gait_ring_ticks(double tick_s) { return std::min(GAIT_RING_MAX, (int)std::ceil(GAIT_RING_S / tick_s) + 2); }

static inline float* ring_entry(Group& g, int tick, size_t i) {
  return &g.gait_ring[((size_t)tick * g.ring_rows + i) * ring_width(g)];
}
static inline const float* ring_entry(const Group& g, int tick, size_t i) {
  return &g.gait_ring[((size_t)tick * g.ring_rows + i) * ring_width(g)];
}
static inline const float* ring_at(const Group& g, size_t i, int back) {
  return ring_entry(g, ((g.gait_head - back) % g.ring + g.ring) % g.ring, i);
}

void gait_add_row(Group& g, size_t n) {
  if (n < g.ring_rows) return;
  const size_t rows = std::max<size_t>(n + 1, 2 * g.ring_rows), W = (size_t)ring_width(g);
  std::vector<float> grown((size_t)g.ring * rows * W, 0.f);
  for (int k = 0; k < g.ring && n > 0; k++)
    std::memcpy(&grown[(size_t)k * rows * W], ring_entry(g, k, 0), n * W * sizeof(float));
  g.gait_ring.swap(grown);
  g.ring_rows = rows;
}

void gait_remove_row(Group& g, size_t i, size_t last) {
  if (i == last) return;
  for (int k = 0; k < g.ring; k++) std::memcpy(ring_entry(g, k, i), ring_entry(g, k, last), ring_width(g) * sizeof(float));
}

void gait_init(Group& g, size_t i, const float* st, const float* rec) {
  g.gait_lag[i] = g.gait_matched[i] = g.gait_age[i] = g.gait_since[i] = 0;
  std::fill_n(&g.gait_offset[i * g.J], g.J, 0.f);
  for (int k = 0; k < g.ring; k++) {
    float* e = ring_entry(g, k, i);
    std::memcpy(e, st, g.S * sizeof(float));
    if (g.R) std::memcpy(e + g.S, rec, g.R * sizeof(float));
  }
}

void gait_observe(Group& g, size_t i, bool ran) {
  float* e = ring_entry(g, g.gait_head, i);
  std::memcpy(e, &g.state[i * g.S], g.S * sizeof(float));
  if (g.R) std::memcpy(e + g.S, &g.recurrent[i * g.R], g.R * sizeof(float));
  if (g.gait_age[i] < g.ring) g.gait_age[i]++;
  if (ran) g.gait_matched[i] = 0;  // the next tick without its controller matches again
}

void gait_continue(Group& g, size_t i) {
  const ControllerSpec& sp = g.ctrl->spec;
  const float* st = &g.state[i * g.S];
  float* ns = &g.next_state[i * g.S];
  if (!g.gait_matched[i]) {
    // The past state most like this one (joint angles now and a tick ago against those then), at least
    // GAIT_MIN_LAG_S back so a play-back of a few ticks never reaches the present: near the last match
    // when there is one (the controller went on from where the play-back had brought it), else anywhere
    // in the ring.
    const int lo = std::max(2, (int)std::ceil(GAIT_MIN_LAG_S / g.tick_s)), hi = g.ring - 2;
    const int last = g.gait_lag[i];
    const int from = last ? std::max(lo, last - GAIT_LAG_WINDOW) : lo, to = last ? std::min(hi, last + GAIT_LAG_WINDOW) : hi;
    const int aq = sp.s_joint_angles;
    const float* prev = ring_at(g, i, 1);
    float best = INFINITY;
    int lag = 0;
    int k = ((g.gait_head - from) % g.ring + g.ring) % g.ring;  // the entry `back` ticks ago
    for (int back = from; back <= to; back++) {
      const int k1 = k == 0 ? g.ring - 1 : k - 1;  // and the one before it
      const float *then = ring_entry(g, k, i) + aq, *before = ring_entry(g, k1, i) + aq;
      float d = 0.f;
      for (int j = 0; j < g.J; j++) d += std::fabs(st[aq + j] - then[j]) + std::fabs(prev[aq + j] - before[j]);
      if (d < best) best = d, lag = back;
      k = k1;
    }
    g.gait_lag[i] = (uint8_t)(lag > 0 ? lag : lo);
    g.gait_matched[i] = 1;
    g.gait_since[i] = 0;
    const float* then = ring_at(g, i, g.gait_lag[i]) + aq;
    for (int j = 0; j < g.J; j++) g.gait_offset[i * g.J + j] = st[aq + j] - then[j];
  }
  // What followed it: the lag stays while the ring moves on, so the next ticks play on from there.
  const float* e = ring_at(g, i, g.gait_lag[i] - 1);
  std::memcpy(ns, e, g.S * sizeof(float));
  if (g.R) std::memcpy(&g.recurrent_out[i * g.R], e + g.S, g.R * sizeof(float));
  if (g.gait_since[i] < 255) g.gait_since[i]++;
  const float fade = (float)std::exp2(-g.gait_since[i] * g.tick_s / GAIT_FADE_HALF_LIFE_S);
  for (int j = 0; j < g.J; j++) ns[sp.s_joint_angles + j] += fade * g.gait_offset[i * g.J + j];
}

}  // namespace swk
