// Shared by the benchmark and the soak: load a controller, fill a world with a school around
// obstacles, read the process's resident memory.
#pragma once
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

// Swimmers on a grid heading for a far goal along a looping path past two circles and between two
// walls: as one school, or (solo) each on its own with its own obstacle avoidance. body: body-aware
// steering (swk_body_steering, the default) or 0 for root points.
static inline swk_world* bench_world(swk_controller* c, int n, int solo, int body = 1) {
  swk_world* w = NULL;
  bench_check(swk_world_create(&w), "world");
  swk_school_params p = swk_school_params_default();
  swk_body_steering bs = swk_body_steering_default();
  bs.enabled = body;
  swk_id school = 0, ob = 0;
  bench_check(swk_school_create(w, &p, &school), "school");
  bench_check(swk_school_set_body_steering(w, school, &bs), "body steering");
  int side = 1;
  while (side * side < n) side++;
  const float spacing = 0.45f;
  const float extent = side * spacing;
  const float path[] = {extent + 12.f, extent * 0.5f, -8.f, extent * 0.5f};
  for (int i = 0; i < n; i++) {
    swk_swimmer_desc d = {{(float)(i % side) * spacing, (float)(i / side) * spacing, 0.f}, NULL, 0, NULL, 0};
    swk_id id = 0;
    bench_check(swk_world_add_swimmer(w, c, &d, &id), "add");
    if (!solo) bench_check(swk_school_add_member(w, school, id), "member");
    else bench_check(swk_swimmer_set_path(w, id, path, 2, 0.5f, 1, 0.3f), "path");
    bench_check(swk_swimmer_set_body_steering(w, id, &bs), "body steering");
  }
  bench_check(swk_world_add_circle(w, extent + 3.f, extent * 0.3f, 1.5f, &ob), "circle");
  bench_check(swk_world_add_circle(w, extent + 6.f, extent * 0.7f, 1.5f, &ob), "circle");
  bench_check(swk_world_add_half_plane(w, 0.f, 1.f, -3.f, &ob), "plane");
  bench_check(swk_world_add_half_plane(w, 0.f, -1.f, -(extent + 3.f), &ob), "plane");
  bench_check(swk_school_set_path(w, school, path, 2, 1), "path");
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
