// Boids-style school steering: separation, alignment, cohesion, goal or path following, and avoidance
// of circles and half-planes, producing each member's desired velocity.
#pragma once
#include <cstdint>
#include <vector>

#include "swimkit/swimkit.h"

namespace swk {

struct Circle {
  float cx, cy, r;
};
struct HalfPlane {  // solid where dot(n, p) < offset; n is unit length
  float nx, ny, offset;
};

// Preallocated per school; grows only when the school does.
struct SteerScratch {
  std::vector<uint32_t> bucket_start;  // [buckets + 1]
  std::vector<uint32_t> order;         // member indices sorted by bucket
  std::vector<uint32_t> bucket_of;     // [members]
  std::vector<uint32_t> cursor;        // [buckets], fill position while sorting
};

struct SteerTarget {
  bool active = false;
  float x = 0.f, y = 0.f;
};

// Adds to (ax, ay) the push away from (and along) every circle and half-plane closer than dist to the
// point (px, py) moving at (vx, vy).
void avoid_obstacles(float px, float py, float vx, float vy, float dist, const Circle* circles, int nc,
                     const HalfPlane* planes, int np, float* ax, float* ay);

// A designer trajectory: the route from the root at (px, py) through `route` ([npts][2] world points,
// in order) walked at `speed`, sampled at `times` (seconds > 0): out[k] = (x, y, vx, vy) relative to a
// root frame at (px, py) facing `heading`. Beyond the route's last point a sample rests there with zero
// velocity. With no points it is the straight line along `heading`.
void route_trajectory(float px, float py, float heading, const float* route, int npts, float speed,
                      const float* times, int ntimes, float* out);

// pos, vel: [n][2] world positions and velocities of the members; out: [n][2] desired velocities.
void steering_compute(const swk_school_params& prm, const float* pos, const float* vel, int n,
                      const SteerTarget& target, const Circle* circles, int ncircles, const HalfPlane* planes,
                      int nplanes, SteerScratch* scratch, float* out);

}  // namespace swk
