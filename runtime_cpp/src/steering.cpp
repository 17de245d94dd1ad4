#include "steering.h"

#include <cmath>

namespace swk {

static inline uint32_t bucket_hash(int32_t cx, int32_t cy, uint32_t mask) {
  return ((uint32_t)cx * 73856093u ^ (uint32_t)cy * 19349663u) & mask;
}

// Grid cell of a coordinate. The float is checked before it becomes an integer: NaN goes to cell 0 and
// anything beyond +-2^30 cells is clamped, so the conversion and the +-1 neighbour cells never overflow.
static inline int32_t cell_of(float v, float inv) {
  const float c = std::floor(v * inv);
  const float lim = 1073741824.f;  // 2^30
  if (!(c > -lim)) return c < 0.f ? -(int32_t)(1 << 30) : 0;
  if (!(c < lim)) return (int32_t)(1 << 30);
  return (int32_t)c;
}

// Counting sort of members into hashed grid cells of size neighbor_radius: a neighbour query then
// reads 3x3 cells instead of every member, so steering stays O(n) for a school of thousands.
static uint32_t grid_build(const float* pos, int n, float inv, SteerScratch* s) {
  uint32_t buckets = 16;
  while (buckets < 2u * (uint32_t)n) buckets <<= 1;
  const uint32_t mask = buckets - 1;
  s->bucket_start.assign(buckets + 1, 0);
  s->order.resize(n);
  s->bucket_of.resize(n);
  for (int i = 0; i < n; i++) {
    uint32_t b = bucket_hash(cell_of(pos[2 * i], inv), cell_of(pos[2 * i + 1], inv), mask);
    s->bucket_of[i] = b;
    s->bucket_start[b + 1]++;
  }
  for (uint32_t b = 0; b < buckets; b++) s->bucket_start[b + 1] += s->bucket_start[b];
  s->cursor.assign(s->bucket_start.begin(), s->bucket_start.end() - 1);
  for (int i = 0; i < n; i++) s->order[s->cursor[s->bucket_of[i]]++] = (uint32_t)i;
  return mask;
}

void avoid_obstacles(float px, float py, float vx, float vy, float dist, const Circle* circles, int nc,
                     const HalfPlane* planes, int np, float* ax, float* ay) {
  for (int k = 0; k < nc; k++) {
    const Circle& c = circles[k];
    float dx = px - c.cx, dy = py - c.cy;
    float d = std::sqrt(dx * dx + dy * dy);
    float gap = d - c.r;
    if (!(gap < dist) || d < 1e-6f) continue;  // NaN distances are skipped too
    float nx = dx / d, ny = dy / d;
    float w = 1.f - std::fmax(gap, 0.f) / dist;
    w *= w;
    // Push out along the normal and slide along the tangent on the side the swimmer already heads
    // to, so it goes around instead of stalling in front.
    float tx = -ny, ty = nx;
    if (tx * vx + ty * vy < 0.f) { tx = -tx; ty = -ty; }
    *ax += w * (nx + tx);
    *ay += w * (ny + ty);
  }
  for (int k = 0; k < np; k++) {
    const HalfPlane& h = planes[k];
    float gap = h.nx * px + h.ny * py - h.offset;
    if (!(gap < dist)) continue;
    float w = 1.f - std::fmax(gap, 0.f) / dist;
    w *= w;
    *ax += w * h.nx * 2.f;
    *ay += w * h.ny * 2.f;
  }
}

void route_trajectory(float px, float py, float heading, const float* route, int npts, float speed,
                      const float* times, int ntimes, float* out) {
  const float c = std::cos(heading), s = std::sin(heading);
  for (int k = 0; k < ntimes; k++) {
    const float want = speed * times[k];
    int seg = 0;                           // segment ending at route point seg (the root starts the first)
    float ax = px, ay = py, walked = 0.f;  // the segment's start and the arc length there
    float wx = c, wy = s, x = px + c * want, y = py + s * want, v = speed;  // no route: straight ahead
    if (npts > 0) {
      while (true) {
        const float bx = route[2 * seg], by = route[2 * seg + 1];
        const float len = std::sqrt((bx - ax) * (bx - ax) + (by - ay) * (by - ay));
        if (want <= walked + len && len > 1e-6f) {
          const float u = (want - walked) / len;
          x = ax + u * (bx - ax);
          y = ay + u * (by - ay);
          wx = (bx - ax) / len;
          wy = (by - ay) / len;
          break;
        }
        if (seg + 1 >= npts) {  // past the end: rest on the last point
          x = bx, y = by, v = 0.f;
          break;
        }
        walked += len;
        ax = bx, ay = by;
        seg++;
      }
    }
    const float rx = x - px, ry = y - py;
    float* o = out + 4 * k;
    o[0] = c * rx + s * ry;
    o[1] = -s * rx + c * ry;
    o[2] = v * (c * wx + s * wy);
    o[3] = v * (-s * wx + c * wy);
  }
}

void steering_compute(const swk_school_params& prm, const float* pos, const float* vel, int n,
                      const SteerTarget& target, const Circle* circles, int ncircles, const HalfPlane* planes,
                      int nplanes, SteerScratch* s, float* out) {
  if (n <= 0) return;
  const float R = prm.neighbor_radius, R2 = R * R, inv = 1.f / R;
  const float S2 = prm.separation_radius * prm.separation_radius;
  const uint32_t mask = grid_build(pos, n, inv, s);
  for (int i = 0; i < n; i++) {
    const float px = pos[2 * i], py = pos[2 * i + 1], vx = vel[2 * i], vy = vel[2 * i + 1];
    const int32_t cx = cell_of(px, inv), cy = cell_of(py, inv);
    float sepx = 0, sepy = 0, alx = 0, aly = 0, cox = 0, coy = 0, crowd = 0;
    int count = 0;
    uint32_t seen[9];
    int nseen = 0;
    for (int oy = -1; oy <= 1; oy++)
      for (int ox = -1; ox <= 1; ox++) {
        uint32_t b = bucket_hash(cx + ox, cy + oy, mask);
        bool dup = false;  // two neighbour cells may hash to one bucket: read it once
        for (int k = 0; k < nseen; k++) dup |= seen[k] == b;
        if (dup) continue;
        seen[nseen++] = b;
        for (uint32_t q = s->bucket_start[b]; q < s->bucket_start[b + 1]; q++) {
          const uint32_t j = s->order[q];
          if ((int)j == i) continue;
          float dx = pos[2 * j] - px, dy = pos[2 * j + 1] - py;
          float d2 = dx * dx + dy * dy;
          if (!(d2 <= R2)) continue;  // a NaN neighbour is never counted
          count++;
          alx += vel[2 * j];
          aly += vel[2 * j + 1];
          cox += dx;
          coy += dy;
          if (d2 < S2 && d2 > 1e-10f) {
            sepx -= dx / d2 * prm.separation_radius;
            sepy -= dy / d2 * prm.separation_radius;
            // A swimmer cannot sidestep, only turn: one close ahead also makes it slow down.
            if (dx * vx + dy * vy > 0.f) crowd = std::fmax(crowd, 1.f - std::sqrt(d2) / prm.separation_radius);
          }
        }
      }
    float dx = 0, dy = 0;
    if (count > 0) {
      const float ic = 1.f / (float)count;
      float am = std::sqrt(alx * alx + aly * aly);
      if (am > 1e-6f) { dx += prm.w_alignment * alx / am; dy += prm.w_alignment * aly / am; }
      dx += prm.w_cohesion * cox * ic * inv;
      dy += prm.w_cohesion * coy * ic * inv;
      dx += prm.w_separation * sepx;
      dy += prm.w_separation * sepy;
    }
    if (target.active) {
      float gx = target.x - px, gy = target.y - py, gm = std::sqrt(gx * gx + gy * gy);
      if (gm > 1e-6f) { dx += prm.w_goal * gx / gm; dy += prm.w_goal * gy / gm; }
    }
    float ax = 0, ay = 0;
    // Avoid from where the member will be in half a second: it turns slowly, so it must start early.
    avoid_obstacles(px, py, vx, vy, prm.avoid_distance, circles, ncircles, planes, nplanes, &ax, &ay);
    avoid_obstacles(px + 0.5f * vx, py + 0.5f * vy, vx, vy, prm.avoid_distance, circles, ncircles, planes, nplanes, &ax, &ay);
    dx += prm.w_avoid * ax;
    dy += prm.w_avoid * ay;
    float m = std::sqrt(dx * dx + dy * dy);
    if (m < 1e-6f) {  // nothing pulls: keep the current heading
      float vm = std::sqrt(vx * vx + vy * vy);
      if (vm > 1e-6f) { dx = vx / vm; dy = vy / vm; } else { dx = 1.f; dy = 0.f; }
      m = 1.f;
    }
    const float speed = prm.speed * (1.f - 0.7f * crowd);
    out[2 * i] = dx / m * speed;
    out[2 * i + 1] = dy / m * speed;
  }
}

}  // namespace swk
