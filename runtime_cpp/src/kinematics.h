// Root integration and per-link transforms of a planar articulated swimmer.
#pragma once
#include <cmath>

#include "metadata.h"

namespace swk {

// Any finite angle into [-pi, pi] (a remainder in double, so 1e30 wraps as exactly as float allows).
inline float wrap_angle(float a) {
  const double pi = 3.14159265358979323846;
  double r = std::remainder((double)a, 2.0 * pi);
  if (r < -pi) r += 2.0 * pi;
  return (float)r;
}

// Advances the root by its local velocity. The midpoint heading makes a constant turn trace an arc
// instead of spiralling outward.
inline void root_integrate(swk_pose2* p, float vx_local, float vy_local, float w, float dt) {
  const float mid = p->heading + 0.5f * w * dt;
  const float c = std::cos(mid), s = std::sin(mid);
  p->x += (c * vx_local - s * vy_local) * dt;
  p->y += (s * vx_local + c * vy_local) * dt;
  // Keep heading in [-pi, pi] so float precision does not decay over a long run.
  p->heading = wrap_angle(p->heading + w * dt);
}

// World velocity of the root from the local one.
inline void root_world_velocity(const swk_pose2& p, float vx_local, float vy_local, float* vx, float* vy) {
  const float c = std::cos(p.heading), s = std::sin(p.heading);
  *vx = c * vx_local - s * vy_local;
  *vy = s * vx_local + c * vy_local;
}

// out[link] for every link: link 0 is the root; each joint places its child at its anchor in the
// parent frame, rotated by the joint angle. Joints are ordered parent-first (checked at load). The
// angles written are accumulated unwrapped; callers wrap them for read-back.
inline void links_compute(const ControllerSpec& sp, const swk_pose2& root, const float* joint_angles,
                          swk_transform2* out) {
  out[0] = swk_transform2{root.x, root.y, root.heading};
  for (size_t j = 0; j < sp.joints.size(); j++) {
    const swk_joint_desc& jd = sp.joints[j];
    const swk_transform2& pt = out[jd.parent];
    const float c = std::cos(pt.angle), s = std::sin(pt.angle);
    out[jd.child] = swk_transform2{pt.x + c * jd.anchor_x - s * jd.anchor_y, pt.y + s * jd.anchor_x + c * jd.anchor_y,
                                   pt.angle + joint_angles[j]};
  }
}

}  // namespace swk
