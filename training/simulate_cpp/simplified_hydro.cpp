#include "simplified_hydro.h"

#include <cmath>

namespace swimkit {

void hydro_init(SimplifiedHydro& h, const SwimmerBody& body, double rho, double c_normal, double c_tangent, int per_side) {
  h.rho = rho;
  h.c_normal = c_normal;
  h.c_tangent = c_tangent;
  h.elements.clear();
  for (size_t k = 0; k < body.capsules.size(); ++k) {
    const Capsule& c = body.capsules[k];
    const Vec2 ab = c.b - c.a;
    const double L = ab.norm();
    const Vec2 t = L > 0 ? Vec2(ab / L) : Vec2(1, 0);
    const Vec2 nrm(-t.y(), t.x());
    // Two flat sides.
    for (int s = 0; s < per_side && L > 0; ++s) {
      const Vec2 mid = c.a + ab * ((s + 0.5) / per_side);
      for (double side : {1.0, -1.0})
        h.elements.push_back({(int)k, mid + side * c.radius * nrm, side * nrm, L / per_side});
    }
    // Two half-circle caps, a few elements each.
    const int cap_n = 4;
    for (int e = 0; e < 2; ++e) {
      const Vec2 centre = e == 0 ? c.b : c.a;
      const Vec2 axis = e == 0 ? t : Vec2(-t);
      const double base = std::atan2(axis.y(), axis.x());
      for (int s = 0; s < cap_n; ++s) {
        const double ang = base - M_PI / 2 + M_PI * (s + 0.5) / cap_n;
        const Vec2 n(std::cos(ang), std::sin(ang));
        h.elements.push_back({(int)k, centre + c.radius * n, n, M_PI * c.radius / cap_n});
      }
    }
  }
}

void hydro_forces(const SimplifiedHydro& h, const SwimmerBody& body, const std::vector<Eigen::Vector3d>& poses,
                  const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& link_J, Eigen::VectorXd& Q, Eigen::MatrixXd& B) {
  const int nv = body.model.nv;
  const size_t nlinks = poses.size();
  Q.setZero(nv);
  B.setZero(nv, nv);
  // Accumulate each link's wrench (fx, fy, tz about its origin) and 3x3 damping in link space with
  // fixed-size maths, then map to joint space once per link: Jp = A(r) J_link, A = [[1,0,-ry],[0,1,rx]].
  // Per-link work buffers: thread_local so a batch's threads never share them and nothing is
  // allocated per step after the first.
  thread_local std::vector<Eigen::Vector3d> twist, wrench;
  thread_local std::vector<Eigen::Matrix3d> damp;
  thread_local std::vector<Eigen::Vector2d> rot;
  twist.resize(nlinks);
  wrench.assign(nlinks, Eigen::Vector3d::Zero());
  damp.assign(nlinks, Eigen::Matrix3d::Zero());
  rot.resize(nlinks);
  for (size_t k = 0; k < nlinks; ++k) {
    twist[k].noalias() = link_J[k] * body.v;
    rot[k] = Eigen::Vector2d(std::cos(poses[k].z()), std::sin(poses[k].z()));
  }
  for (const SurfaceElement& e : h.elements) {
    const double cs = rot[e.link].x(), sn = rot[e.link].y();
    const Vec2 r(cs * e.p.x() - sn * e.p.y(), sn * e.p.x() + cs * e.p.y());  // from link origin, world
    const Vec2 n(cs * e.n.x() - sn * e.n.y(), sn * e.n.x() + cs * e.n.y());
    const Eigen::Vector3d& tw = twist[e.link];
    const Vec2 vel(tw.x() - r.y() * tw.z(), tw.y() + r.x() * tw.z());
    const double vn = vel.dot(n);
    const Vec2 vt = vel - vn * n;
    const double vt_norm = vt.norm();
    Vec2 f = Vec2::Zero();
    Eigen::Matrix2d D = Eigen::Matrix2d::Zero();  // -df/dvel
    if (vn > 0.0) {
      const double k = h.rho * h.c_normal * e.length;
      f -= k * vn * vn * n;
      D += 2.0 * k * vn * (n * n.transpose());
    }
    if (vt_norm > 1e-12) {
      const double k = h.rho * h.c_tangent * e.length;
      const Vec2 t = vt / vt_norm;
      f -= k * vt_norm * vt;
      D += 2.0 * k * vt_norm * (t * t.transpose());
    }
    Eigen::Matrix<double, 2, 3> A;
    A << 1.0, 0.0, -r.y(), 0.0, 1.0, r.x();
    wrench[e.link].noalias() += A.transpose() * f;
    damp[e.link].noalias() += A.transpose() * D * A;
  }
  for (size_t k = 0; k < nlinks; ++k) {
    Q.noalias() += link_J[k].transpose() * wrench[k];
    B.noalias() += link_J[k].transpose() * damp[k] * link_J[k];
  }
}

}  // namespace swimkit
