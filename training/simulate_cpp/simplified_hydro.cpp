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
  Q.setZero(nv);
  B.setZero(nv, nv);
  Eigen::Matrix<double, 2, Eigen::Dynamic> Jp(2, nv);
  for (const SurfaceElement& e : h.elements) {
    const Eigen::Vector3d& pose = poses[e.link];
    const double cs = std::cos(pose.z()), sn = std::sin(pose.z());
    const Vec2 r(cs * e.p.x() - sn * e.p.y(), sn * e.p.x() + cs * e.p.y());  // from link origin, world
    const Vec2 n(cs * e.n.x() - sn * e.n.y(), sn * e.n.x() + cs * e.n.y());
    const auto& J = link_J[e.link];
    Jp.row(0) = J.row(0) - r.y() * J.row(2);
    Jp.row(1) = J.row(1) + r.x() * J.row(2);
    const Vec2 vel = Jp * body.v;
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
    Q.noalias() += Jp.transpose() * f;
    B.noalias() += Jp.transpose() * D * Jp;
  }
}

}  // namespace swimkit
