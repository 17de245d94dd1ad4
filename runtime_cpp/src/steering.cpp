#include "steering.h"

#include <algorithm>
#include <cmath>

#include "kinematics.h"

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

// Calls f(j) once for every member in the 3x3 cells around cell (cx, cy) of the grid grid_build made
// (two neighbour cells may hash to one bucket: it is read once).
template <class F>
static inline void grid_visit(const SteerScratch* s, uint32_t mask, int32_t cx, int32_t cy, F&& f) {
  uint32_t seen[9];
  int nseen = 0;
  for (int oy = -1; oy <= 1; oy++)
    for (int ox = -1; ox <= 1; ox++) {
      const uint32_t bk = bucket_hash(cx + ox, cy + oy, mask);
      bool dup = false;
      for (int k = 0; k < nseen; k++) dup |= seen[k] == bk;
      if (dup) continue;
      seen[nseen++] = bk;
      for (uint32_t q = s->bucket_start[bk]; q < s->bucket_start[bk + 1]; q++) f(s->order[q]);
    }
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

float body_rest_length(const ControllerSpec& sp) {
  Bodies b;
  b.clear();
  std::vector<float> zeros(sp.joints.size(), 0.f);
  bodies_add(&b, sp, swk_pose2{0.f, 0.f, 0.f}, zeros.data(), 0.f);
  float lo = 0.f, hi = 0.f;
  for (uint32_t k = 0; k < b.start[1]; k++) {
    const float* c = &b.caps[5 * k];
    lo = std::min({lo, c[0] - c[4], c[2] - c[4]});
    hi = std::max({hi, c[0] + c[4], c[2] + c[4]});
  }
  return hi - lo;
}

void bodies_add(Bodies* b, const ControllerSpec& sp, const swk_pose2& root, const float* joint_angles, float length) {
  // links_compute's frames, each link's cosine and sine taken once (joints are ordered parent-first).
  const size_t L = sp.links.size();
  float fx[MAX_LINKS], fy[MAX_LINKS], fa[MAX_LINKS], fc[MAX_LINKS], fs[MAX_LINKS];
  fx[0] = root.x, fy[0] = root.y, fa[0] = root.heading, fc[0] = std::cos(root.heading), fs[0] = std::sin(root.heading);
  for (size_t j = 0; j < sp.joints.size(); j++) {
    const swk_joint_desc& jd = sp.joints[j];
    const int p = jd.parent, c = jd.child;
    fx[c] = fx[p] + fc[p] * jd.anchor_x - fs[p] * jd.anchor_y;
    fy[c] = fy[p] + fs[p] * jd.anchor_x + fc[p] * jd.anchor_y;
    fa[c] = fa[p] + joint_angles[j];
    fc[c] = std::cos(fa[c]), fs[c] = std::sin(fa[c]);
  }
  const size_t k0 = b->caps.size() / 5;
  b->caps.resize(5 * (k0 + L));
  b->mid.resize(3 * (k0 + L));
  float lox = INFINITY, loy = INFINITY, hix = -INFINITY, hiy = -INFINITY;
  for (size_t k = 0; k < L; k++) {
    const swk_link_shape& sh = sp.links[k];
    const float c = fc[k], s = fs[k];
    float* cap = &b->caps[5 * (k0 + k)];
    cap[0] = fx[k] + c * sh.p0x - s * sh.p0y, cap[1] = fy[k] + s * sh.p0x + c * sh.p0y;
    cap[2] = fx[k] + c * sh.p1x - s * sh.p1y, cap[3] = fy[k] + s * sh.p1x + c * sh.p1y, cap[4] = sh.radius;
    const float hx = 0.5f * (cap[2] - cap[0]), hy = 0.5f * (cap[3] - cap[1]);
    float* m = &b->mid[3 * (k0 + k)];
    m[0] = cap[0] + hx, m[1] = cap[1] + hy, m[2] = std::sqrt(hx * hx + hy * hy) + cap[4];
    lox = std::min(lox, std::min(cap[0], cap[2]));
    hix = std::max(hix, std::max(cap[0], cap[2]));
    loy = std::min(loy, std::min(cap[1], cap[3]));
    hiy = std::max(hiy, std::max(cap[1], cap[3]));
  }
  // The disc: centred on the box of the capsule ends, reaching the farthest capsule surface.
  const float cx = 0.5f * (lox + hix), cy = 0.5f * (loy + hiy);
  float r2 = 0.f, rad = 0.f;
  for (size_t k = k0; k < k0 + L; k++) {
    const float* cap = &b->caps[5 * k];
    const float e0 = (cap[0] - cx) * (cap[0] - cx) + (cap[1] - cy) * (cap[1] - cy);
    const float e1 = (cap[2] - cx) * (cap[2] - cx) + (cap[3] - cy) * (cap[3] - cy);
    r2 = std::max(r2, std::max(e0, e1));
    rad = std::max(rad, cap[4]);
  }
  float r = std::sqrt(r2) + rad;
  if (!std::isfinite(r)) r = 0.f;  // only a degenerate model; such a body then reads as its root point
  // The hull: the capsule ends' spread along the root's heading and across it, as a segment along the
  // heading through the middle of the spread, its radius reaching every capsule's surface. Every point of
  // every capsule axis lies in that box, so within the hull; a long, thin body fills it far better than
  // its disc (a NaN hull bounds nothing: body_hull_gap is then NaN and nothing is skipped).
  float amin = INFINITY, amax = -INFINITY, lmin = INFINITY, lmax = -INFINITY;
  for (size_t k = k0; k < k0 + L; k++)
    for (int e = 0; e < 4; e += 2) {
      const float* q = &b->caps[5 * k + e];
      const float along = (q[0] - cx) * fc[0] + (q[1] - cy) * fs[0], lat = (q[1] - cy) * fc[0] - (q[0] - cx) * fs[0];
      amin = std::min(amin, along), amax = std::max(amax, along);
      lmin = std::min(lmin, lat), lmax = std::max(lmax, lat);
    }
  const float lm = 0.5f * (lmin + lmax);
  b->hull.insert(b->hull.end(), {cx + fc[0] * amin - fs[0] * lm, cy + fs[0] * amin + fc[0] * lm,
                                 cx + fc[0] * amax - fs[0] * lm, cy + fs[0] * amax + fc[0] * lm,
                                 0.5f * (lmax - lmin) + rad});
  b->disc.push_back(std::isfinite(cx) ? cx : root.x);
  b->disc.push_back(std::isfinite(cy) ? cy : root.y);
  b->disc.push_back(r);
  b->frame.push_back(root.x);
  b->frame.push_back(root.y);
  b->frame.push_back(fc[0]);
  b->frame.push_back(fs[0]);
  b->length.push_back(length);
  b->n++;
  b->start.push_back((uint32_t)(k0 + L));
}

float segment_closest(float p0x, float p0y, float p1x, float p1y, float q0x, float q0y, float q1x, float q1y, float* s,
                      float* t) {
  // Ericson, Real-Time Collision Detection 5.1.9, in the plane.
  const float d1x = p1x - p0x, d1y = p1y - p0y, d2x = q1x - q0x, d2y = q1y - q0y, rx = p0x - q0x, ry = p0y - q0y;
  const float a = d1x * d1x + d1y * d1y, e = d2x * d2x + d2y * d2y, f = d2x * rx + d2y * ry;
  const float eps = 1e-12f;
  float u = 0.f, v = 0.f;
  auto clamp01 = [](float x) { return x < 0.f ? 0.f : (x > 1.f ? 1.f : x); };
  if (a > eps || e > eps) {
    if (a <= eps) {
      v = clamp01(f / e);
    } else {
      const float c = d1x * rx + d1y * ry;
      if (e <= eps) {
        u = clamp01(-c / a);
      } else {
        const float bb = d1x * d2x + d1y * d2y, denom = a * e - bb * bb;
        u = denom > eps * a * e ? clamp01((bb * f - c * e) / denom) : 0.f;
        v = (bb * u + f) / e;
        if (v < 0.f) v = 0.f, u = clamp01(-c / a);
        else if (v > 1.f) v = 1.f, u = clamp01((bb - c) / a);
      }
    }
  }
  *s = u;
  *t = v;
  const float dx = p0x + d1x * u - (q0x + d2x * v), dy = p0y + d1y * u - (q0y + d2y * v);
  return dx * dx + dy * dy;
}

float body_hull_gap(const Bodies& b, int i, int j) {
  const float* A = &b.hull[5 * i];
  const float* B = &b.hull[5 * j];
  float u, v;
  return std::sqrt(segment_closest(A[0], A[1], A[2], A[3], B[0], B[1], B[2], B[3], &u, &v)) - A[4] - B[4];
}

float body_gap(const Bodies& b, int i, int j, float* pix, float* piy, float* pjx, float* pjy, float cutoff) {
  // Each capsule pair is bounded below by the discs around its capsules (centre, half length + radius):
  // only pairs whose bound is below the best gap so far (at first the cutoff) are measured exactly,
  // starting with the pair of nearest centres.
  *pix = b.frame[4 * i], *piy = b.frame[4 * i + 1], *pjx = b.frame[4 * j], *pjy = b.frame[4 * j + 1];
  const uint32_t a0 = b.start[i], a1 = b.start[i + 1], b0 = b.start[j], b1 = b.start[j + 1];
  float best = cutoff;
  bool found = false;
  auto exact = [&](uint32_t ka, uint32_t kb) {
    const float* A = &b.caps[5 * ka];
    const float* B = &b.caps[5 * kb];
    float u, v;
    const float gap = std::sqrt(segment_closest(A[0], A[1], A[2], A[3], B[0], B[1], B[2], B[3], &u, &v)) - A[4] - B[4];
    if (gap < best || (!found && gap <= best)) {  // NaN never wins
      best = gap;
      found = true;
      *pix = A[0] + u * (A[2] - A[0]);
      *piy = A[1] + u * (A[3] - A[1]);
      *pjx = B[0] + v * (B[2] - B[0]);
      *pjy = B[1] + v * (B[3] - B[1]);
    }
  };
  uint32_t sa = a0, sb = b0;
  float near2 = INFINITY;
  for (uint32_t ka = a0; ka < a1; ka++)
    for (uint32_t kb = b0; kb < b1; kb++) {
      const float dx = b.mid[3 * ka] - b.mid[3 * kb], dy = b.mid[3 * ka + 1] - b.mid[3 * kb + 1];
      const float d2 = dx * dx + dy * dy;
      if (d2 < near2) near2 = d2, sa = ka, sb = kb;
    }
  if (a1 > a0 && b1 > b0) {
    const float reach = best + b.mid[3 * sa + 2] + b.mid[3 * sb + 2];
    if (!(reach > 0.f && near2 >= reach * reach)) exact(sa, sb);
  }
  for (uint32_t ka = a0; ka < a1; ka++)
    for (uint32_t kb = b0; kb < b1; kb++) {
      if (ka == sa && kb == sb) continue;
      const float dx = b.mid[3 * ka] - b.mid[3 * kb], dy = b.mid[3 * ka + 1] - b.mid[3 * kb + 1];
      const float reach = best + b.mid[3 * ka + 2] + b.mid[3 * kb + 2];
      if (reach > 0.f && dx * dx + dy * dy >= reach * reach) continue;  // cannot beat the best
      exact(ka, kb);
    }
  return found ? best : INFINITY;
}

// How much a push on the body point (px, py) of member i counts: fully on its front, less toward the
// tail (which follows the head's track: turning the head away swings the tail toward what pushed it).
static inline float front_weight(const Bodies& b, int i, float px, float py) {
  const float* f = &b.frame[4 * i];
  const float L = std::max(b.length[i], 1e-3f);
  const float along = (px - f[0]) * f[2] + (py - f[1]) * f[3];  // <= 0 behind the root
  const float u = (-along / L - 0.35f) / 0.5f;                    // 0 at 0.35 L behind the root, 1 at 0.85 L
  return 1.f - 0.7f * std::min(1.f, std::max(0.f, u));
}

// A push (px, py) for a swimmer heading (hx, hy) that cannot sidestep or swim backward: its backward part
// becomes a turn toward the side the push leans to (the swimmer's right when it points straight back).
static inline void turn_not_back(float hx, float hy, float* px, float* py) {
  const float back = -(*px * hx + *py * hy);
  if (!(back > 0.f)) return;
  float lx = *px + back * hx, ly = *py + back * hy;  // the lateral part
  const float lm = std::sqrt(lx * lx + ly * ly);
  const float scale = lm > 1e-3f * back ? (lm + back) / lm : 0.f;
  if (scale > 0.f) {
    *px = lx * scale;
    *py = ly * scale;
  } else {
    *px = hy * back;
    *py = -hx * back;
  }
}

// An obstacle's push at gap g: rising from 0 at dist to 1 at contact, and within clearance growing like
// 1 / gap, so that no neighbour's push (separation_radius / gap) presses a body into a solid.
static inline float obstacle_weight(float g, float dist, float clearance) {
  float w = 1.f - std::max(g, 0.f) / dist;
  w *= w;
  if (clearance > 0.f && g < clearance) w += 2.f * (clearance / std::max(g, 0.05f * clearance) - 1.f);
  return w;
}

float avoid_obstacles_body(const Bodies& b, int i, float ox, float oy, float vx, float vy, float wx, float wy, float dist,
                           float clearance, const Circle* circles, int nc, const HalfPlane* planes, int np, float* ax,
                           float* ay) {
  const float* disc = &b.disc[3 * i];
  const float* fr = &b.frame[4 * i];
  const float dcx = disc[0] + ox, dcy = disc[1] + oy;
  float crowd = 0.f, px = 0.f, py = 0.f;
  // A gap ahead closing on the swimmer (its heading against the obstacle's normal) slows it.
  auto slow = [&](float gap, float nx, float ny, float fw) {
    if (clearance > 0.f && gap < clearance && fw >= 1.f && nx * fr[2] + ny * fr[3] < -0.2f)
      crowd = std::max(crowd, 1.f - std::max(gap, 0.f) / clearance);
  };
  for (int k = 0; k < nc; k++) {
    const Circle& c = circles[k];
    const float ddx = dcx - c.cx, ddy = dcy - c.cy;
    if (!(std::sqrt(ddx * ddx + ddy * ddy) - disc[2] - c.r < dist)) continue;  // the disc is far (or NaN)
    float best = INFINITY, qx = 0.f, qy = 0.f;
    for (uint32_t kc = b.start[i]; kc < b.start[i + 1]; kc++) {
      const float* A = &b.caps[5 * kc];
      float u, v;
      const float d2 = segment_closest(A[0] + ox, A[1] + oy, A[2] + ox, A[3] + oy, c.cx, c.cy, c.cx, c.cy, &u, &v);
      const float gap = std::sqrt(d2) - c.r - A[4];
      if (gap < best) {
        best = gap;
        qx = A[0] + u * (A[2] - A[0]);  // on the body where it is, not where it is predicted
        qy = A[1] + u * (A[3] - A[1]);
      }
    }
    if (!(best < dist)) continue;
    float nx = qx + ox - c.cx, ny = qy + oy - c.cy;
    float d = std::sqrt(nx * nx + ny * ny);
    if (d < 1e-6f) nx = dcx - c.cx, ny = dcy - c.cy, d = std::sqrt(nx * nx + ny * ny);
    if (d < 1e-6f) continue;
    nx /= d, ny /= d;
    const float w = obstacle_weight(best, dist, clearance);
    const float fw = front_weight(b, i, qx, qy);
    // Out along the normal and along the tangent on the side of the way it wants to go while that way
    // is ahead of it (else the side it already heads to), so it goes around toward its goal: chosen by
    // its heading alone, a swimmer meeting a rock head on goes round whichever side its stroke swung it
    // to, and may leave its school round the far side; chosen by the goal while turning back, members
    // of a dense school mill (docs/results/2026-12-25-lane-points-beside-rocks.md). Choosing by the goal
    // also while heading away from a rock it was pushed off, the goal beside it, lost no fewer members
    // over 16 seeds (docs/results/2026-12-25-leaders-and-rock-flanks.md).
    float tx = -ny, ty = nx;
    const bool wants = wx * fr[2] + wy * fr[3] > 0.f;
    if (tx * (wants ? wx : vx + fr[2]) + ty * (wants ? wy : vy + fr[3]) < 0.f) tx = -tx, ty = -ty;
    px += fw * w * (nx + tx);
    py += fw * w * (ny + ty);
    slow(best, nx, ny, fw);
  }
  for (int k = 0; k < np; k++) {
    const HalfPlane& h = planes[k];
    if (!(h.nx * dcx + h.ny * dcy - h.offset - disc[2] < dist)) continue;
    float best = INFINITY, qx = 0.f, qy = 0.f;
    for (uint32_t kc = b.start[i]; kc < b.start[i + 1]; kc++) {
      const float* A = &b.caps[5 * kc];
      for (int e = 0; e < 2; e++) {
        const float gap = h.nx * (A[2 * e] + ox) + h.ny * (A[2 * e + 1] + oy) - h.offset - A[4];
        if (gap < best) best = gap, qx = A[2 * e], qy = A[2 * e + 1];
      }
    }
    if (!(best < dist)) continue;
    const float w = obstacle_weight(best, dist, clearance);
    const float fw = front_weight(b, i, qx, qy);
    px += fw * w * h.nx * 2.f;
    py += fw * w * h.ny * 2.f;
    slow(best, h.nx, h.ny, fw);
  }
  turn_not_back(fr[2], fr[3], &px, &py);
  *ax += px;
  *ay += py;
  return crowd;
}

// Moves member i of `b` by (dx, dy): its capsules, disc and frame.
static void body_translate(Bodies& b, int i, float dx, float dy) {
  for (uint32_t k = b.start[i]; k < b.start[i + 1]; k++) {
    float* c = &b.caps[5 * k];
    c[0] += dx, c[1] += dy, c[2] += dx, c[3] += dy;
    b.mid[3 * k] += dx, b.mid[3 * k + 1] += dy;
  }
  b.disc[3 * i] += dx, b.disc[3 * i + 1] += dy;
  float* h = &b.hull[5 * i];
  h[0] += dx, h[1] += dy, h[2] += dx, h[3] += dy;
  b.frame[4 * i] += dx, b.frame[4 * i + 1] += dy;
}

// Gap from member i's body to circle c (nearest point on its capsule axes in *qx, *qy).
static float circle_gap(const Bodies& b, int i, const Circle& c, float* qx, float* qy) {
  float best = INFINITY;
  for (uint32_t k = b.start[i]; k < b.start[i + 1]; k++) {
    const float* A = &b.caps[5 * k];
    float u, v;
    const float g = std::sqrt(segment_closest(A[0], A[1], A[2], A[3], c.cx, c.cy, c.cx, c.cy, &u, &v)) - c.r - A[4];
    if (g < best) best = g, *qx = A[0] + u * (A[2] - A[0]), *qy = A[1] + u * (A[3] - A[1]);
  }
  return best;
}

static float plane_gap(const Bodies& b, int i, const HalfPlane& h) {
  float best = INFINITY;
  for (uint32_t k = b.start[i]; k < b.start[i + 1]; k++) {
    const float* A = &b.caps[5 * k];
    best = std::min(best, std::min(h.nx * A[0] + h.ny * A[1], h.nx * A[2] + h.ny * A[3]) - h.offset - A[4]);
  }
  return best;
}

ContactStats contacts_resolve(Bodies& b, const Circle* circles, int nc, const HalfPlane* planes, int np,
                              bool members, bool near_valid, SteerScratch* s, float* disp) {
  ContactStats st;
  const int n = b.n;
  std::fill(disp, disp + 2 * (size_t)n, 0.f);
  if (n <= 0) return st;
  std::vector<float>& moved = s->moved;  // how far each body moved (see the bounds below)
  moved.assign(n, 0.f);
  auto move = [&](int i, float dx, float dy) {
    if (!(std::isfinite(dx) && std::isfinite(dy))) return;
    body_translate(b, i, dx, dy);
    disp[2 * i] += dx, disp[2 * i + 1] += dy;
    moved[i] += std::sqrt(dx * dx + dy * dy);
  };
  // Candidate pairs: those the steering found within CONTACT_GUARD before this tick (`near`), or else
  // those in reach by one pass through the spatial hash; each round below measures again every one a
  // push may have brought together.
  std::vector<uint64_t>& cand = s->touching;
  cand.clear();
  if (members && n > 1 && near_valid && s->near_n == n) {
    cand.assign(s->near.begin(), s->near.end());
  } else if (members && n > 1) {
    float disc_max = 0.f;
    for (int i = 0; i < n; i++) disc_max = std::max(disc_max, b.disc[3 * i + 2]);
    const float cell = std::min(std::max(2.f * disc_max + CONTACT_GUARD, 1e-3f), 1e6f), inv = 1.f / cell;
    s->centre.resize(2 * (size_t)n);
    for (int i = 0; i < n; i++) s->centre[2 * i] = b.disc[3 * i], s->centre[2 * i + 1] = b.disc[3 * i + 1];
    const uint32_t mask = grid_build(s->centre.data(), n, inv, s);
    for (int i = 0; i < n; i++) {
      grid_visit(s, mask, cell_of(s->centre[2 * i], inv), cell_of(s->centre[2 * i + 1], inv), [&](uint32_t q) {
        const int j = (int)q;
        if (j <= i) return;  // each pair once
        const float ddx = b.disc[3 * j] - b.disc[3 * i], ddy = b.disc[3 * j + 1] - b.disc[3 * i + 1];
        const float reach = b.disc[3 * i + 2] + b.disc[3 * j + 2] + CONTACT_GUARD;
        if (ddx * ddx + ddy * ddy < reach * reach) cand.push_back(((uint64_t)(uint32_t)i << 32) | (uint32_t)j);
      });
    }
  }
  // Lower bounds of the candidates' gaps: a body's surface points move no farther than its capsule
  // ends, so a gap shrinks by at most both bodies' largest end motion (since the steering measured it,
  // then in each push here). A pair whose bound keeps it apart cannot be touching: it is not measured.
  std::vector<float>& bound = s->cand_bound;
  std::vector<float>& base = s->cand_moved;
  bound.assign(cand.size(), -INFINITY);
  base.assign(cand.size(), 0.f);
  const bool reuse = !cand.empty() && near_valid && s->near_n == n && s->near_gap.size() == cand.size() &&
                     s->steer_caps.size() == b.caps.size();
  if (reuse) {
    for (int i = 0; i < n; i++) {  // moved[i]: the farthest any capsule end of i moved since the steering
      float m2 = 0.f;
      for (uint32_t k = 5 * b.start[i]; k < 5 * b.start[i + 1]; k += 5)
        for (int e = 0; e < 4; e += 2) {
          const float dx = b.caps[k + e] - s->steer_caps[k + e], dy = b.caps[k + e + 1] - s->steer_caps[k + e + 1];
          m2 = std::max(m2, dx * dx + dy * dy);
        }
      moved[i] = std::isfinite(m2) ? std::sqrt(m2) : INFINITY;
    }
    for (size_t k = 0; k < cand.size(); k++) {
      const int i = (int)(cand[k] >> 32);
      // Rounding: both gaps are float sums of coordinates this large.
      const float eps = 1e-4f + 1e-6f * (std::fabs(b.frame[4 * i]) + std::fabs(b.frame[4 * i + 1]));
      const float g = s->near_gap[k] - eps;
      bound[k] = g == g ? g : -INFINITY;
    }
  }
  for (int it = 0; it < CONTACT_ITERATIONS; it++) {
    bool any = false;
    for (size_t k = 0; k < cand.size(); k++) {
      const int i = (int)(cand[k] >> 32), j = (int)(cand[k] & 0xFFFFFFFFu);
      const float since = moved[i] + moved[j] - base[k];
      if (bound[k] - since >= 0.5f * CONTACT_MARGIN) continue;  // provably apart (NaN or Inf motion: measured)
      float pix, piy, pjx, pjy;
      const float gap = body_gap(b, i, j, &pix, &piy, &pjx, &pjy, CONTACT_MARGIN);
      base[k] = moved[i] + moved[j];
      bound[k] = std::isfinite(gap) ? gap - 1e-4f : (std::isinf(gap) ? CONTACT_MARGIN - 1e-4f : -INFINITY);
      if (!(gap < 0.5f * CONTACT_MARGIN)) continue;  // touching: within half the margin
      float nx = pix - pjx, ny = piy - pjy, nm = std::sqrt(nx * nx + ny * ny);
      if (nm < 1e-6f) nx = b.disc[3 * i] - b.disc[3 * j], ny = b.disc[3 * i + 1] - b.disc[3 * j + 1], nm = std::sqrt(nx * nx + ny * ny);
      if (nm < 1e-6f) nx = 1.f, ny = 0.f, nm = 1.f;
      const float push = 0.5f * CONTACT_RELAX * (CONTACT_MARGIN - gap);
      nx /= nm, ny /= nm;
      move(i, push * nx, push * ny);
      move(j, -push * nx, -push * ny);
      st.member_pairs++;
      st.max_move = std::max(st.max_move, (double)push);
      any = true;
    }
    // Obstacles last: a solid always wins over a neighbour (a few passes, for a body between two solids).
    for (int pass = 0; pass < 3 && nc + np > 0; pass++) {
      bool moved = false;
      for (int i = 0; i < n; i++) {
        for (int k = 0; k < nc; k++) {
          const Circle& c = circles[k];
          const float ddx = b.disc[3 * i] - c.cx, ddy = b.disc[3 * i + 1] - c.cy;
          const float reach = b.disc[3 * i + 2] + c.r + CONTACT_MARGIN;
          if (!(ddx * ddx + ddy * ddy < reach * reach)) continue;
          float qx = 0.f, qy = 0.f;
          const float gap = circle_gap(b, i, c, &qx, &qy);
          if (!(gap < 0.5f * CONTACT_MARGIN)) continue;
          float nx = qx - c.cx, ny = qy - c.cy, nm = std::sqrt(nx * nx + ny * ny);
          if (nm < 1e-6f) nx = ddx, ny = ddy, nm = std::sqrt(ddx * ddx + ddy * ddy);
          if (nm < 1e-6f) continue;
          const float push = CONTACT_MARGIN - gap;
          move(i, push * nx / nm, push * ny / nm);
          st.obstacle_contacts++;
          st.max_move = std::max(st.max_move, (double)push);
          moved = true;
        }
        for (int k = 0; k < np; k++) {
          const HalfPlane& h = planes[k];
          if (!(h.nx * b.disc[3 * i] + h.ny * b.disc[3 * i + 1] - h.offset < b.disc[3 * i + 2] + CONTACT_MARGIN)) continue;
          const float gap = plane_gap(b, i, h);
          if (!(gap < 0.5f * CONTACT_MARGIN)) continue;
          const float push = CONTACT_MARGIN - gap;
          move(i, push * h.nx, push * h.ny);
          st.obstacle_contacts++;
          st.max_move = std::max(st.max_move, (double)push);
          moved = true;
        }
      }
      if (!moved) break;
      any = true;
    }
    if (!any) break;
  }
  for (int i = 0; i < n; i++) {
    const float m = std::sqrt(disp[2 * i] * disp[2 * i] + disp[2 * i + 1] * disp[2 * i + 1]);
    if (m > 0.f) st.moved++, st.total_move += m;
  }
  return st;
}

// Segment k of a path (its points k and k + 1, the last one closing a loop): the projection of (x, y)
// onto it (u in [0, 1]) and the squared distance.
static inline float path_on(const float* path, int npts, int k, float x, float y, float* u) {
  const int k1 = (k + 1) % npts;
  const float ax = path[2 * k], ay = path[2 * k + 1], sx = path[2 * k1] - ax, sy = path[2 * k1 + 1] - ay;
  const float l2 = sx * sx + sy * sy;
  float t = l2 > 1e-12f ? ((x - ax) * sx + (y - ay) * sy) / l2 : 0.f;
  t = t < 0.f ? 0.f : (t > 1.f ? 1.f : t);
  const float dx = x - (ax + t * sx), dy = y - (ay + t * sy);
  *u = t;
  return dx * dx + dy * dy;
}

// The circle among `circles` (inflated by margin) the straight way from (px, py) to (*gx, *gy) runs into
// first: the goal becomes the point beside it on the tangent from the member, on the side of the line
// its centre is not (a member already inside the inflated circle heads along it, slightly outward).
static void path_detour(float px, float py, float* gx, float* gy, float margin, const Circle* circles, int nc) {
  const float wx = *gx - px, wy = *gy - py, w2 = wx * wx + wy * wy;
  if (!(w2 > 1e-12f)) return;
  int hit = -1;
  float first = INFINITY;
  for (int k = 0; k < nc; k++) {
    const Circle& c = circles[k];
    const float rho = c.r + margin, cx = c.cx - px, cy = c.cy - py;
    const float t = (cx * wx + cy * wy) / w2;  // the centre's place along the way
    if (!(t > 0.f)) continue;                    // behind the member (or NaN)
    const float tt = std::min(t, 1.f), ex = cx - tt * wx, ey = cy - tt * wy;
    if (ex * ex + ey * ey < rho * rho && t < first) first = t, hit = k;
  }
  if (hit < 0) return;
  const Circle& c = circles[hit];
  const float rho = c.r + margin, cx = c.cx - px, cy = c.cy - py, d = std::sqrt(cx * cx + cy * cy);
  if (!(d > 1e-6f)) return;
  const float side = wx * cy - wy * cx >= 0.f ? -1.f : 1.f;  // centre left of the way: pass it on the right
  const float base = std::atan2(cy, cx);
  const float off = d > rho ? std::asin(rho / d) : 1.5707964f + 0.3f;
  const float a = base + side * off;
  const float reach = std::max(std::sqrt(w2), d > rho ? std::sqrt(d * d - rho * rho) : rho);
  *gx = px + reach * std::cos(a);
  *gy = py + reach * std::sin(a);
}

float path_follow(const float* path, int npts, bool loop, float x, float y, float ahead, float lane, float margin,
                  const Circle* circles, int nc, const HalfPlane* planes, int np, PathCursor* cur, float* gx, float* gy) {
  if (npts <= 1 || !std::isfinite(x) || !std::isfinite(y)) {
    *gx = path[0], *gy = path[1];
    return 0.f;
  }
  const int nseg = loop ? npts : npts - 1;
  auto seg_len = [&](int k) {
    const int k1 = (k + 1) % npts;
    return std::hypot(path[2 * k1] - path[2 * k], path[2 * k1 + 1] - path[2 * k + 1]);
  };
  float u = 0.f;
  if (cur->seg < 0 || cur->seg >= nseg) {  // placed anew: the nearest segment, on a tie the one to point 0
    float best = INFINITY;
    cur->seg = 0, cur->laps = 0;
    for (int k0 = 0; k0 < nseg; k0++) {
      const int k = loop ? (k0 + nseg - 1) % nseg : k0;  // a loop's closing segment first
      float t;
      const float d2 = path_on(path, npts, k, x, y, &t);
      if (d2 < best) best = d2, cur->seg = k;
    }
  }
  float d2 = path_on(path, npts, cur->seg, x, y, &u);
  for (int guard = 0; guard < nseg; guard++) {
    const int nk = cur->seg + 1;
    if (nk >= nseg && !loop) break;
    float un;
    const float dn = path_on(path, npts, nk % nseg, x, y, &un);
    if (!(dn < d2 || (u >= 1.f && dn <= d2 + 1e-9f))) break;
    cur->seg = nk % nseg;
    cur->laps += nk >= nseg;
    d2 = dn, u = un;
  }
  const int k = cur->seg, k1 = (k + 1) % npts;
  float progress = 0.f, total = 0.f;
  for (int j = 0; j < nseg; j++) {
    const float l = seg_len(j);
    if (j < k) progress += l;
    total += l;
  }
  const float lk = seg_len(k);
  progress += u * lk + (float)cur->laps * total;
  // The member's signed offset from the path (> 0: on its left).
  const float sx = path[2 * k1] - path[2 * k], sy = path[2 * k1 + 1] - path[2 * k + 1];
  const float px = path[2 * k] + u * sx, py = path[2 * k + 1] + u * sy;
  const float offset = lk > 1e-6f ? (sx * (y - py) - sy * (x - px)) / lk : 0.f;
  // Walk `ahead` on from the nearest point.
  int j = k;
  float at = u * lk, left = std::max(ahead, 0.f);
  float tx = sx, ty = sy, ex = px, ey = py;
  for (int guard = 0; guard <= nseg; guard++) {
    const int j1 = (j + 1) % npts;
    const float l = seg_len(j);
    const float jx = path[2 * j1] - path[2 * j], jy = path[2 * j1 + 1] - path[2 * j + 1];
    if (l > 1e-6f) tx = jx, ty = jy;
    if (at + left <= l || (!loop && j + 1 >= nseg)) {
      const float v = l > 1e-6f ? std::min(1.f, (at + left) / l) : 1.f;
      ex = path[2 * j] + v * jx, ey = path[2 * j + 1] + v * jy;
      break;
    }
    left -= l - at;
    at = 0.f;
    j = (j + 1) % nseg;
  }
  const float tm = std::sqrt(tx * tx + ty * ty);
  const float keep = std::min(std::max(offset, -lane), lane);
  const float ox = ex, oy = ey;  // the point on the path
  if (tm > 1e-6f) ex += -ty / tm * keep, ey += tx / tm * keep;
  // A lane offset may reach past a wall: the lane point is kept 2 margin clear of every half-plane.
  for (int h = 0; h < np; h++) {
    const float depth = planes[h].nx * ex + planes[h].ny * ey - planes[h].offset;
    if (depth < 2.f * margin) ex += (2.f * margin - depth) * planes[h].nx, ey += (2.f * margin - depth) * planes[h].ny;
  }
  // A lane point inside a circle (inflated by margin): moved sideways across the path out to the
  // inflated edge, on the side the path passes the rock's centre (the side the point on the path is on;
  // a path through the centre itself: the lane point's side, else the member's), so that the school
  // passes a rock together, even where the path runs through the rock. Moved out from the centre instead, a point just short of it lands
  // on the face toward the member, which swims into that face and stays there while its place on the
  // path never moves on (docs/results/2026-12-25-lane-points-beside-rocks.md).
  const float ax = tm > 1e-6f ? tx / tm : 1.f, ay = tm > 1e-6f ? ty / tm : 0.f;  // the path's way there
  for (int c = 0; c < nc; c++) {
    const float dx = ex - circles[c].cx, dy = ey - circles[c].cy;
    const float rho = circles[c].r + margin;
    if (!(dx * dx + dy * dy < rho * rho)) continue;
    const float px0 = ox - circles[c].cx, py0 = oy - circles[c].cy;
    const float across_path = ay * px0 - ax * py0, across = ay * dx - ax * dy;  // > 0: right of the way
    const float pick = across_path != 0.f ? across_path : across;
    const float side = pick != 0.f ? (pick > 0.f ? 1.f : -1.f) : (keep > 0.f ? -1.f : 1.f);
    const float along = dx * ax + dy * ay;
    const float out = std::sqrt(std::max(rho * rho - along * along, 0.f));
    ex = circles[c].cx + along * ax + side * out * ay;
    ey = circles[c].cy + along * ay - side * out * ax;
  }
  path_detour(x, y, &ex, &ey, margin, circles, nc);
  *gx = ex, *gy = ey;
  cur->progress = progress;
  return progress;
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

// Body-aware steering (steering_compute with bodies): neighbours are found and counted by the centres of
// their bounding discs, separation reads the gaps between bodies.
static void steering_bodies(const swk_school_params& prm, const float* vel, int n, const SteerTarget& target,
                            const Circle* circles, int ncircles, const HalfPlane* planes, int nplanes, SteerScratch* s,
                            float* out, const Bodies& b, const swk_body_steering& bp, const uint8_t* active,
                            uint8_t* engaged) {
  const float R = prm.neighbor_radius, R2 = R * R, S = prm.separation_radius, tau = bp.lookahead;
  const float te = engaged ? 2.f * tau : tau;  // level of detail: a pair predicted this far ahead engages
  const float touch = 2.f * bp.clearance;      // a predicted gap this small (or a closing this fast) engages
  // Cells wide enough that any two bodies within S of each other (now or predicted) are in
  // neighbouring cells: the widest disc twice, S, and what both may close in the look-ahead.
  // Predictions move bodies along their headings at their forward speed: the head of an undulating
  // swimmer swings side to side, and that swing averages out over a look-ahead.
  float disc_max = 0.f, v_max = 0.f;
  s->centre.resize(2 * (size_t)n);
  s->fvel.resize(2 * (size_t)n);
  s->speed.resize(n);
  for (int i = 0; i < n; i++) {
    s->centre[2 * i] = b.disc[3 * i];
    s->centre[2 * i + 1] = b.disc[3 * i + 1];
    disc_max = std::max(disc_max, b.disc[3 * i + 2]);
    const float hx = b.frame[4 * i + 2], hy = b.frame[4 * i + 3];
    const float f = std::max(0.f, vel[2 * i] * hx + vel[2 * i + 1] * hy);
    s->fvel[2 * i] = std::isfinite(f) ? f * hx : 0.f;
    s->fvel[2 * i + 1] = std::isfinite(f) ? f * hy : 0.f;
    s->speed[i] = std::isfinite(f) ? f : 0.f;
    v_max = std::max(v_max, s->speed[i]);
  }
  vel = s->fvel.data();
  const float cell = std::max(R, std::min(2.f * disc_max + std::max(S + 2.f * te * v_max, CONTACT_GUARD), 1e6f));
  const float* pos = s->centre.data();
  float ccx = 0.f, ccy = 0.f, spread = 0.f, disc_mean = 0.f;  // the school's centre and size
  for (int i = 0; i < n; i++) ccx += pos[2 * i] / (float)n, ccy += pos[2 * i + 1] / (float)n;
  for (int i = 0; i < n; i++) {
    spread += ((pos[2 * i] - ccx) * (pos[2 * i] - ccx) + (pos[2 * i + 1] - ccy) * (pos[2 * i + 1] - ccy)) / (float)n;
    disc_mean += b.disc[3 * i + 2] / (float)n;
  }
  // The school's heading for its goal, as one body: from its centre, and sliding past obstacles by a
  // disc of its size (the part of it into an obstacle near the disc is taken away, never reversed), so
  // that all members turn together early instead of the front ones into those behind.
  float sgx = 0.f, sgy = 0.f;
  if (target.active && !target.points) {
    const float sx = target.x - ccx, sy = target.y - ccy, sm = std::sqrt(sx * sx + sy * sy);
    if (sm > 1e-6f) {
      sgx = sx / sm, sgy = sy / sm;
      const float rho = std::sqrt(spread) + disc_mean;
      auto slide = [&](float nx, float ny, float gap) {
        if (!(gap < prm.avoid_distance)) return;
        const float into = sgx * nx + sgy * ny;
        if (into >= 0.f) return;
        const float w = std::min(1.f, 1.f - gap / prm.avoid_distance);
        sgx -= w * into * nx, sgy -= w * into * ny;
      };
      for (int k = 0; k < ncircles; k++) {
        const Circle& c = circles[k];
        const float dx = ccx - c.cx, dy = ccy - c.cy, d = std::sqrt(dx * dx + dy * dy);
        if (d > 1e-6f) slide(dx / d, dy / d, d - c.r - rho);
      }
      for (int k = 0; k < nplanes; k++)
        slide(planes[k].nx, planes[k].ny, planes[k].nx * ccx + planes[k].ny * ccy - planes[k].offset - rho);
      // Boxed in (the slides took most of it away, or turned it back): straight for the goal instead.
      const float m = std::sqrt(sgx * sgx + sgy * sgy);
      if (m > 0.3f && std::isfinite(m) && sgx * sx + sgy * sy > 0.f) sgx /= m, sgy /= m;
      else sgx = sx / sm, sgy = sy / sm;
    }
  }
  // Neighbours pair by pair, each pair once (its bodies' gap measured once, read by both): per member
  // the sums of separation, alignment and cohesion, and how much it must hurry. Neighbours turn a member
  // and never slow it: slowing for a body ahead or on a crossing course jams a dense school (members slowed
  // in a crowd turn on the spot and mill: docs/results/2026-12-25-schools-turn-not-slow.md); a contact the
  // turns did not prevent is resolved after the tick.
  enum { SEPX, SEPY, ALX, ALY, COX, COY, HURRY, CLOSE, ACC };
  s->acc.assign(ACC * (size_t)n, 0.f);
  s->count.assign(n, 0);
  float* acc = s->acc.data();
  // i's response to j's body: pi, pj the nearest points, (nx, ny) from pj to pi, g the predicted gap,
  // (rvx, rvy) i's velocity relative to j's.
  auto react = [&](int i, int j, float pix, float piy, float pjx, float pjy, float nx, float ny, float g, float rvx,
                   float rvy) {
    float* a = acc + ACC * (size_t)i;
    const float* fr = &b.frame[4 * i];
    const float mag = S / std::max(g, 0.05f * S) - 1.f;  // 0 at S, 19 at contact
    const float fw = front_weight(b, i, pix, piy);
    const float along = nx * fr[2] + ny * fr[3];  // < 0: the other body is ahead
    const float near = std::min(1.f, std::max(0.f, (S - g) / std::max(S - bp.clearance, 1e-6f)));
    const float* fj = &b.frame[4 * j];
    const float rel = fr[2] * fj[2] + fr[3] * fj[3];  // cosine between the two headings
    const bool closing = nx * rvx + ny * rvy < 0.f;
    if (fw >= 1.f && closing && rel < 0.7f) {
      // Crossing or meeting courses, as ships keep them: one with the other on its right, or meeting it
      // head on, gives way (turns right, passing behind it); one with the other on its left stands on
      // (and hurries on).
      const float side = fr[2] * (pjy - fr[1]) - fr[3] * (pjx - fr[0]);  // > 0: the other on its left
      if (side < 0.f || rel < -0.85f) {
        a[SEPX] += mag * fr[3];
        a[SEPY] -= mag * fr[2];
      } else {
        a[HURRY] = std::max(a[HURRY], near);
      }
    } else if (fw >= 1.f) {
      // On its front: it turns away.
      a[SEPX] += mag * nx;
      a[SEPY] += mag * ny;
    } else if (along > 0.2f) {
      // Another's front closing on its rear: turning would swing its tail into it; it hurries on.
      a[HURRY] = std::max(a[HURRY], near);
    } else {
      a[SEPX] += fw * mag * nx;
      a[SEPY] += fw * mag * ny;
    }
  };
  s->near.clear();
  s->near_gap.clear();
  s->near_n = n;
  // One pair (i, j), whichever of the two is steered: counted by both, its bodies' gap measured once.
  auto pair = [&](int i, int j) {
    const float px = pos[2 * i], py = pos[2 * i + 1], vx = vel[2 * i], vy = vel[2 * i + 1];
    const float ri = b.disc[3 * i + 2], si = s->speed[i];
    const float dx = pos[2 * j] - px, dy = pos[2 * j + 1] - py;
    const float d2 = dx * dx + dy * dy;
    if (d2 <= R2) {  // a NaN neighbour is never counted
      float* ai = acc + ACC * (size_t)i;
      float* aj = acc + ACC * (size_t)j;
      s->count[i]++, s->count[j]++;
      // Headings: an undulating root's velocity swings side to side.
      ai[ALX] += b.frame[4 * j + 2], ai[ALY] += b.frame[4 * j + 3];
      aj[ALX] += b.frame[4 * i + 2], aj[ALY] += b.frame[4 * i + 3];
      ai[COX] += dx, ai[COY] += dy;
      aj[COX] -= dx, aj[COY] -= dy;
    }
    // Separation: only discs that may come within S in the look-ahead (te, for level of detail) are
    // measured closely.
    const float far = ri + b.disc[3 * j + 2] + std::max(S + te * (si + s->speed[j]), CONTACT_GUARD);  // >= reach
    if (!(d2 < far * far)) return;
    const float rvx = vx - vel[2 * j], rvy = vy - vel[2 * j + 1];
    // Within te only a pair closing fast enough to engage (below) is measured: the others react within tau.
    const float rv = std::sqrt(rvx * rvx + rvy * rvy);
    const float closing = (te * rv > touch ? te : tau) * rv;
    const float reach = ri + b.disc[3 * j + 2] + std::max(S + closing, CONTACT_GUARD);
    if (!(d2 < reach * reach)) return;
    const float cutoff = std::max(S + closing, CONTACT_GUARD);
    if (body_hull_gap(b, i, j) > cutoff) return;  // body_gap would find no capsule pair within the cutoff
    float pix, piy, pjx, pjy;
    const float gap = body_gap(b, i, j, &pix, &piy, &pjx, &pjy, cutoff);
    if (!std::isfinite(gap)) return;
    if (gap < CONTACT_GUARD) {
      s->near.push_back(((uint64_t)(uint32_t)i << 32) | (uint32_t)j);
      s->near_gap.push_back(gap);
    }
    float nx = pix - pjx, ny = piy - pjy, nm = std::sqrt(nx * nx + ny * ny);
    if (nm < 1e-6f) nx = -dx, ny = -dy, nm = std::sqrt(d2);  // axes cross: apart by the centres
    if (!(nm > 1e-6f)) return;
    nx /= nm, ny /= nm;
    // The gap predicted tau ahead when it closes (members move at their velocities meanwhile).
    const float g = std::min(gap, gap + tau * (nx * rvx + ny * rvy));
    // Level of detail: a pair about to touch, or closing fast (by more than twice `clearance` over te) to
    // within S, steers both every tick. Within S alone does not: a school's members keep about that far
    // apart and their bodies' swing closes and opens each gap, so most of a big school would.
    const float nrv = nx * rvx + ny * rvy;
    const bool eng = g < touch || (gap + te * nrv < S && -nrv * te > touch);
    if (engaged && eng) acc[ACC * (size_t)i + CLOSE] = acc[ACC * (size_t)j + CLOSE] = 1.f;  // both steered every tick
    if (!(g < S) || S <= 0.f) return;
    react(i, j, pix, piy, pjx, pjy, nx, ny, g, rvx, rvy);
    react(j, i, pjx, pjy, pix, piy, -nx, -ny, g, -rvx, -rvy);
  };
  // The pairs are read from a list (a Verlet list) of every pair whose centres were within `list_reach`
  // when it was built: a pair not on it is now farther apart than that less both centres' moves since,
  // so while twice the largest move plus this tick's cell (no pair farther apart than a cell matters)
  // stays within list_reach, the list holds every pair that can matter; else it is built again.
  bool rebuild = s->list_n != n;
  float move2 = 0.f;
  for (int i = 0; i < n && !rebuild; i++) {
    const float mx = pos[2 * i] - s->list_pos[2 * i], my = pos[2 * i + 1] - s->list_pos[2 * i + 1];
    const float m2 = mx * mx + my * my;
    if (!(m2 <= move2)) move2 = m2;
    rebuild = !(move2 <= move2);  // NaN: a centre not finite now or then
  }
  rebuild = rebuild || !(2.f * std::sqrt(move2) + cell <= s->list_reach);
  if (rebuild) {
    s->list_reach = cell + PAIR_LIST_SKIN;
    s->list_pos.assign(pos, pos + 2 * (size_t)n);
    s->list_n = n;
    s->pairs.clear();
    const float linv = 1.f / s->list_reach, reach2 = s->list_reach * s->list_reach;
    const uint32_t mask = grid_build(pos, n, linv, s);
    for (int i = 0; i < n; i++)
      grid_visit(s, mask, cell_of(pos[2 * i], linv), cell_of(pos[2 * i + 1], linv), [&](uint32_t q) {
        const int j = (int)q;
        if (j <= i) return;  // each pair once
        const float dx = pos[2 * j] - pos[2 * i], dy = pos[2 * j + 1] - pos[2 * i + 1];
        if (dx * dx + dy * dy < reach2) s->pairs.push_back(((uint64_t)(uint32_t)i << 32) | (uint32_t)j);
      });
  }
  for (const uint64_t pr : s->pairs) {
    const int i = (int)(pr >> 32), j = (int)(pr & 0xFFFFFFFFu);
    if (!active || active[i] || active[j]) pair(i, j);  // a pair of two not steered is not measured
  }
  for (int i = 0; i < n; i++) {
    if (active && !active[i]) continue;
    const float vx = vel[2 * i], vy = vel[2 * i + 1];
    const float* fr = &b.frame[4 * i];
    const float* a = acc + ACC * (size_t)i;
    float sepx = a[SEPX], sepy = a[SEPY], alx = a[ALX], aly = a[ALY], cox = a[COX], coy = a[COY];
    float crowd = 0.f;  // how much an obstacle about to touch the front slows it
    const float hurry = a[HURRY];
    const int count = s->count[i];
    turn_not_back(fr[2], fr[3], &sepx, &sepy);
    float wgx = 0.f, wgy = 0.f;  // the way to its goal (unit; zero without one)
    if (target.points) {
      // Path following: each member heads for its own point on the path.
      const float gx = target.points[2 * i] - fr[0], gy = target.points[2 * i + 1] - fr[1];
      const float gm = std::sqrt(gx * gx + gy * gy);
      if (gm > 1e-6f) wgx = gx / gm, wgy = gy / gm;
    } else if (target.active) {
      // The school heads for its goal together: from its centre while the goal is farther than
      // 2 neighbor_radius (members steering each at one point would funnel into it), from each member's
      // own root when close.
      float gx = target.x - fr[0], gy = target.y - fr[1], gm = std::sqrt(gx * gx + gy * gy);
      const float sx = target.x - ccx, sy = target.y - ccy, sm = std::sqrt(sx * sx + sy * sy);
      const float u = std::min(1.f, std::max(0.f, (sm - 2.f * R) / R));  // 0 near, 1 far
      if (gm > 1e-6f && sm > 1e-6f) {
        gx = (1.f - u) * gx / gm + u * sgx;
        gy = (1.f - u) * gy / gm + u * sgy;
        gm = std::sqrt(gx * gx + gy * gy);
      }
      if (gm > 1e-6f) wgx = gx / gm, wgy = gy / gm;
    }
    if (!std::isfinite(wgx) || !std::isfinite(wgy)) wgx = wgy = 0.f;
    float ax = 0, ay = 0;
    // From where the body is and from where it will be `lookahead` on: it turns slowly, so it starts early.
    crowd = std::max(crowd, avoid_obstacles_body(b, i, 0.f, 0.f, vx, vy, wgx, wgy, prm.avoid_distance, bp.clearance,
                                                 circles, ncircles, planes, nplanes, &ax, &ay));
    crowd = std::max(crowd, avoid_obstacles_body(b, i, tau * vx, tau * vy, vx, vy, wgx, wgy, prm.avoid_distance,
                                                 bp.clearance, circles, ncircles, planes, nplanes, &ax, &ay));
    // Obstacles come first: a neighbour's push toward one is dropped (the neighbour avoids it too).
    const float am2 = ax * ax + ay * ay;
    if (engaged) engaged[i] = a[CLOSE] > 0.f || am2 > 0.f;
    if (am2 > 1e-12f) {
      const float toward = (sepx * ax + sepy * ay) / am2;
      if (toward < 0.f) sepx -= toward * ax, sepy -= toward * ay;
    }
    float dx = 0, dy = 0;
    if (count > 0) {
      const float ic = 1.f / (float)count;
      float am = std::sqrt(alx * alx + aly * aly);
      if (am > 1e-6f) { dx += prm.w_alignment * alx / am; dy += prm.w_alignment * aly / am; }
      dx += prm.w_cohesion * cox * ic / R;
      dy += prm.w_cohesion * coy * ic / R;
    }
    dx += prm.w_separation * sepx;
    dy += prm.w_separation * sepy;
    dx += prm.w_goal * wgx;
    dy += prm.w_goal * wgy;
    dx += prm.w_avoid * ax;
    dy += prm.w_avoid * ay;
    float m = std::sqrt(dx * dx + dy * dy);
    if (!(m >= 1e-6f) || !std::isfinite(m)) {  // nothing pulls: keep the current heading
      dx = fr[2], dy = fr[3], m = 1.f;
      if (!(std::fabs(dx) <= 1.f && std::fabs(dy) <= 1.f)) dx = 1.f, dy = 0.f;
    }
    // A learned swimmer asked to turn far curls up: it is asked at most turn_limit off its heading.
    dx /= m, dy /= m, m = 1.f;
    const float cross = fr[2] * dy - fr[3] * dx, dot = fr[2] * dx + fr[3] * dy;
    if (std::atan2(std::fabs(cross), dot) > bp.turn_limit) {
      const float side = cross < 0.f ? -1.f : 1.f, c = std::cos(bp.turn_limit), sn = side * std::sin(bp.turn_limit);
      dx = c * fr[2] - sn * fr[3];
      dy = sn * fr[2] + c * fr[3];
    }
    // Hurrying (a body closing on its tail) and catching up (path following) do not add up.
    const float pace = target.pace ? target.pace[i] : 1.f;
    const float speed = prm.speed * (1.f - 0.75f * crowd) * std::max(pace, 1.f + 0.3f * hurry * (1.f - crowd));
    out[2 * i] = dx / m * speed;
    out[2 * i + 1] = dy / m * speed;
  }
}

void steering_compute(const swk_school_params& prm, const float* pos, const float* vel, int n,
                      const SteerTarget& target, const Circle* circles, int ncircles, const HalfPlane* planes,
                      int nplanes, SteerScratch* s, float* out, const Bodies* bodies, const swk_body_steering* body,
                      const uint8_t* active, uint8_t* engaged) {
  if (n <= 0) return;
  if (bodies && body && body->enabled && bodies->n == n) {
    steering_bodies(prm, vel, n, target, circles, ncircles, planes, nplanes, s, out, *bodies, *body, active, engaged);
    return;
  }
  const float R = prm.neighbor_radius, R2 = R * R, inv = 1.f / R;
  const float S2 = prm.separation_radius * prm.separation_radius;
  const uint32_t mask = grid_build(pos, n, inv, s);
  for (int i = 0; i < n; i++) {
    if (active && !active[i]) continue;
    const float px = pos[2 * i], py = pos[2 * i + 1], vx = vel[2 * i], vy = vel[2 * i + 1];
    const int32_t cx = cell_of(px, inv), cy = cell_of(py, inv);
    float sepx = 0, sepy = 0, alx = 0, aly = 0, cox = 0, coy = 0, crowd = 0;
    int count = 0;
    grid_visit(s, mask, cx, cy, [&](uint32_t j) {
      if ((int)j == i) return;
      float dx = pos[2 * j] - px, dy = pos[2 * j + 1] - py;
      float d2 = dx * dx + dy * dy;
      if (!(d2 <= R2)) return;  // a NaN neighbour is never counted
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
    });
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
    if (target.active || target.points) {
      const float tx = target.points ? target.points[2 * i] : target.x;
      const float ty = target.points ? target.points[2 * i + 1] : target.y;
      float gx = tx - px, gy = ty - py, gm = std::sqrt(gx * gx + gy * gy);
      if (gm > 1e-6f) { dx += prm.w_goal * gx / gm; dy += prm.w_goal * gy / gm; }
    }
    float ax = 0, ay = 0;
    // Avoid from where the member will be in half a second: it turns slowly, so it must start early.
    avoid_obstacles(px, py, vx, vy, prm.avoid_distance, circles, ncircles, planes, nplanes, &ax, &ay);
    avoid_obstacles(px + 0.5f * vx, py + 0.5f * vy, vx, vy, prm.avoid_distance, circles, ncircles, planes, nplanes, &ax, &ay);
    dx += prm.w_avoid * ax;
    dy += prm.w_avoid * ay;
    if (engaged) engaged[i] = ax != 0.f || ay != 0.f || crowd > 0.f;
    float m = std::sqrt(dx * dx + dy * dy);
    if (m < 1e-6f) {  // nothing pulls: keep the current heading
      float vm = std::sqrt(vx * vx + vy * vy);
      if (vm > 1e-6f) { dx = vx / vm; dy = vy / vm; } else { dx = 1.f; dy = 0.f; }
      m = 1.f;
    }
    const float speed = prm.speed * (1.f - 0.7f * crowd) * (target.pace ? target.pace[i] : 1.f);
    out[2 * i] = dx / m * speed;
    out[2 * i + 1] = dy / m * speed;
  }
}

}  // namespace swk
