/* Frame-rate independence, measured through the public header: one swimmer swims straight at a fixed
 * requested speed while the caller steps at a given frame rate (optionally with jitter) and reads back
 * interpolated link transforms every frame, as a game would. Shared by the C test (which asserts the
 * result) and the benchmark (which prints it). Takes a controller; hands on the tail-beat frequency
 * and travel speed. */
#ifndef SWK_FRAME_RATE_H
#define SWK_FRAME_RATE_H
#include <math.h>
#include <stdint.h>

#include "swimkit/swimkit.h"

typedef struct gait_measure {
  double tail_hz;   /* upward zero crossings of the last joint angle per second */
  double speed;     /* root distance over the measured time, m/s */
  long frames;      /* swk_world_step calls in the measured time */
  int status;       /* SWK_OK, or the first failing call's status */
} gait_measure;

static inline double gait_wrap(double a) {
  while (a > 3.14159265358979) a -= 6.28318530717959;
  while (a < -3.14159265358979) a += 6.28318530717959;
  return a;
}

/* frame_hz: the caller's frame rate; jitter: each dt is (1 + jitter * u) / frame_hz, u uniform in [-1, 1]
 * from a fixed seed; 2 s of warm-up, then `seconds` measured. */
static inline gait_measure gait_measure_run(swk_controller* c, double frame_hz, double jitter, double seconds) {
  gait_measure m = {0, 0, 0, SWK_OK};
  swk_world* w = NULL;
  swk_swimmer_desc d = {{0.f, 0.f, 0.f}, NULL, 0, NULL, 0};
  swk_id id = 0;
  swk_transform2 links[64];
  size_t n = 0;
  uint32_t rng = 12345u;
  double t = 0, t_first = -1, t_last = -1, prev_angle = 0, prev_t = 0;
  long crossings = 0;
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0, t0 = 0, t1 = 0;
  int s = swk_world_create(&w);
  if (s == SWK_OK) s = swk_world_add_swimmer(w, c, &d, &id);
  if (s == SWK_OK) s = swk_swimmer_set_direction(w, id, 1.f, 0.f, 0.5f);
  while (s == SWK_OK && t < 2.0 + seconds) {
    rng = rng * 1664525u + 1013904223u;
    const double u = (double)(rng >> 8) / (double)(1u << 24) * 2.0 - 1.0;
    const double dt = (1.0 + jitter * u) / frame_hz;
    s = swk_world_step(w, (float)dt);
    if (s == SWK_OK) s = swk_swimmer_get_links(w, id, links, 64, &n);
    if (s != SWK_OK || n < 2) break;
    t += dt;
    const double angle = gait_wrap((double)links[n - 1].angle - (double)links[n - 2].angle);
    if (t >= 2.0) {
      if (m.frames == 0) x0 = links[0].x, y0 = links[0].y, t0 = t;
      if (m.frames > 0 && prev_angle < 0.0 && angle >= 0.0) {
        /* the crossing time, linear between the two frames */
        const double tc = prev_t + (t - prev_t) * (-prev_angle) / (angle - prev_angle);
        if (t_first < 0) t_first = tc;
        t_last = tc;
        crossings++;
      }
      x1 = links[0].x, y1 = links[0].y, t1 = t;
      m.frames++;
    }
    prev_angle = angle;
    prev_t = t;
  }
  m.status = s;
  if (crossings > 1) m.tail_hz = (double)(crossings - 1) / (t_last - t_first);
  if (t1 > t0) m.speed = hypot(x1 - x0, y1 - y0) / (t1 - t0);
  swk_world_release(w);
  return m;
}

#endif
