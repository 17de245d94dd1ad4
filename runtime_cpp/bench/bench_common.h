// Shared by the benchmark and the soak: load a controller, fill a world with a school around
// obstacles, read the process's resident memory.
#pragma once
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "swimkit/swimkit.h"

static inline void bench_check(swk_status s, const char* what) {
  if (s != SWK_OK) {
    fprintf(stderr, "%s: %s\n", what, swk_last_error_message());
    exit(1);
  }
}

// The controller's body length at rest along x (capsule ends and radii; the chain as it lies).
static inline float bench_body_length(swk_controller* c) {
  swk_link_shape sh[64];
  swk_joint_desc jd[64];
  size_t nl = 0, nj = 0;
  if (swk_controller_get_links(c, sh, 64, &nl) != SWK_OK || swk_controller_get_joints(c, jd, 64, &nj) != SWK_OK) return 1.f;
  float ox[64] = {0};
  for (size_t j = 0; j < nj; j++) ox[jd[j].child] = ox[jd[j].parent] + jd[j].anchor_x;
  float lo = 0.f, hi = 0.f;
  for (size_t k = 0; k < nl; k++) {
    const float a = ox[k] + sh[k].p0x, b = ox[k] + sh[k].p1x, r = sh[k].radius;
    lo = a - r < lo ? a - r : lo;
    lo = b - r < lo ? b - r : lo;
    hi = a + r > hi ? a + r : hi;
    hi = b + r > hi ? b + r : hi;
  }
  return hi - lo;
}

// The width a swimming body sweeps across its heading (a fish's tail sweep; a limbed body's limb reach):
// one swimmer swims straight at the controller's pace for 3 s from the start state, and every link
// capsule (ends and radius) is read back each tick in its root frame.
static inline float bench_swept_width(swk_controller* c) {
  swk_link_shape sh[64];
  size_t nl = 0;
  bench_check(swk_controller_get_links(c, sh, 64, &nl), "links");
  swk_controller_info info;
  bench_check(swk_controller_get_info(c, &info), "info");
  swk_world* w = NULL;
  bench_check(swk_world_create(&w), "world");
  swk_swimmer_desc d = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0};
  swk_id id = 0;
  bench_check(swk_world_add_swimmer(w, c, &d, &id), "add");
  bench_check(swk_swimmer_set_direction(w, id, 1.f, 0.f, info.nominal_speed > 0.f ? info.nominal_speed : 0.3f), "direction");
  float lo = 0.f, hi = 0.f;
  swk_transform2 tf[64];
  for (int t = 0; t < 90; t++) {
    bench_check(swk_world_step(w, 1.f / 30.f), "step");
    swk_pose2 root;
    bench_check(swk_swimmer_get_root(w, id, &root), "root");
    bench_check(swk_swimmer_get_links(w, id, tf, 64, &nl), "links");
    const float rc = cosf(root.heading), rs = sinf(root.heading);
    for (size_t k = 0; k < nl; k++) {
      const float lc = cosf(tf[k].angle), ls = sinf(tf[k].angle);
      for (int e = 0; e < 2; e++) {
        const float px = e ? sh[k].p1x : sh[k].p0x, py = e ? sh[k].p1y : sh[k].p0y;
        const float wx = tf[k].x + lc * px - ls * py - root.x, wy = tf[k].y + ls * px + lc * py - root.y;
        const float across = -rs * wx + rc * wy;
        lo = fminf(lo, across - sh[k].radius);
        hi = fmaxf(hi, across + sh[k].radius);
      }
    }
  }
  swk_world_release(w);
  return hi - lo;
}

// Swimmers on a grid heading for a far goal along a looping path past two circles and between two
// walls: as one school (members keeping their offset from the path, up to half the grid's width and 1 m), or
// (solo) each on its own with its own obstacle avoidance. body: body-aware
// steering (swk_body_steering, the default) or 0 for root points. spaced: rows 1.5 body lengths apart
// along the heading and, across it, 0.7 body lengths or 1.5 times the width the body sweeps while it swims
// (bench_swept_width: a limbed body's reach), whichever is more, so no two bodies start through each other,
// as a game spawns a school; otherwise the packed 0.45 m grid of the root-point benchmarks (bodies
// 0.8-1.1 m long start overlapping and are resolved nearly every tick: a stress test of resolution).
static inline swk_world* bench_world(swk_controller* c, int n, int solo, int body = 1, int spaced = 0) {
  swk_world* w = NULL;
  bench_check(swk_world_create(&w), "world");
  // At the controller's own pace, as a game's school swims (the Unity package's default): near the top of
  // its speed range (the params' default 0.5 m/s for five_link) a learned body curls up.
  swk_school_params p = swk_school_params_default();
  swk_controller_info info;
  if (swk_controller_get_info(c, &info) == SWK_OK && info.nominal_speed > 0.f) p.speed = info.nominal_speed;
  swk_body_steering bs = swk_body_steering_default();
  bs.enabled = body;
  swk_id school = 0, ob = 0;
  bench_check(swk_school_create(w, &p, &school), "school");
  bench_check(swk_school_set_body_steering(w, school, &bs), "body steering");
  int side = 1;
  while (side * side < n) side++;
  const float L = bench_body_length(c);
  const float sx = spaced ? 1.5f * L : 0.45f, sy = spaced ? fmaxf(0.7f * L, 1.5f * bench_swept_width(c)) : 0.45f;
  // The grid's extent along the heading and across it: the path runs through its middle, the circles
  // stand before its front and the walls run along its sides, 3 m clear.
  const float ex = side * sx, ey = side * sy;
  const float path[] = {ex + 12.f, ey * 0.5f, -8.f, ey * 0.5f};
  for (int i = 0; i < n; i++) {
    swk_swimmer_desc d = {{(float)(i % side) * sx, (float)(i / side) * sy, 0.f}, NULL, 0, NULL, 0};
    swk_id id = 0;
    bench_check(swk_world_add_swimmer(w, c, &d, &id), "add");
    if (!solo) bench_check(swk_school_add_member(w, school, id), "member");
    else bench_check(swk_swimmer_set_path(w, id, path, 2, 0.5f, 1, 0.3f), "path");
    bench_check(swk_swimmer_set_body_steering(w, id, &bs), "body steering");
  }
  bench_check(swk_world_add_circle(w, ex + 3.f, ey * 0.3f, 1.5f, &ob), "circle");
  bench_check(swk_world_add_circle(w, ex + 6.f, ey * 0.7f, 1.5f, &ob), "circle");
  bench_check(swk_world_add_half_plane(w, 0.f, 1.f, -3.f, &ob), "plane");
  bench_check(swk_world_add_half_plane(w, 0.f, -1.f, -(ey + 3.f), &ob), "plane");
  bench_check(swk_school_set_path(w, school, path, 2, 1), "path");
  // The school swims abreast as wide as it starts (the default lane, neighbor_radius, would fold a school
  // tens of metres wide into a file along the path, every member turning and closing all the way); its
  // outer rows 1 m inside the lane's edge, which would otherwise hold them to their start.
  swk_path_following f = swk_path_following_default();
  f.lane = 0.5f * ey + 1.f;
  bench_check(swk_school_set_path_following(w, school, &f), "path following");
  return w;
}

static inline long rss_kib(void) {
  FILE* f = fopen("/proc/self/status", "r");
  if (!f) return -1;
  char line[256];
  long kib = -1;
  while (fgets(line, sizeof(line), f))
    if (strncmp(line, "VmRSS:", 6) == 0) kib = strtol(line + 6, NULL, 10);
  fclose(f);
  return kib;
}
