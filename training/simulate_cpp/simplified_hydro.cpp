#include "simplified_hydro.h"

#include <algorithm>
#include <cmath>

namespace swimkit {

static SurfaceElement element_make(int link, const Vec2& p, const Vec2& n, double length, const SimplifiedHydro& h) {
  const Vec2 t(-n.y(), n.x());
  SurfaceElement e;
  e.link = link;
  e.g = Eigen::Vector3d(n.x(), n.y(), p.x() * n.y() - p.y() * n.x());
  e.h = Eigen::Vector3d(t.x(), t.y(), p.x() * t.y() - p.y() * t.x());
  e.k_normal = h.rho * h.c_normal * length;
  e.k_tangent = h.rho * h.c_tangent * length;
  return e;
}

void hydro_init(SimplifiedHydro& h, const SwimmerBody& body, double rho, double c_normal, double c_tangent, int per_side) {
  h.rho = rho;
  h.c_normal = c_normal;
  h.c_tangent = c_tangent;
  h.elements.clear();
  h.link_first.assign(1, 0);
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
        h.elements.push_back(element_make((int)k, mid + side * c.radius * nrm, side * nrm, L / per_side, h));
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
        h.elements.push_back(element_make((int)k, centre + c.radius * n, n, M_PI * c.radius / cap_n, h));
      }
    }
    h.link_first.push_back((int)h.elements.size());
  }
}

void hydro_forces(const SimplifiedHydro& h, const SwimmerBody& body, const std::vector<Eigen::Vector2d>& link_rot,
                  const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& link_J, Eigen::VectorXd& Q, Eigen::MatrixXd& B) {
  const int nv = body.model.nv;
  Q.setZero(nv);
  B.setZero(nv, nv);
  // Per link: its twist in its own frame; every element's wrench and 3x3 damping summed there in
  // scalar registers (branch-free: the normal-drag switch is a max, half the elements flip each
  // stroke); then one mapping to joint space per link through the Jacobian in the link's frame.
  // Buffers are thread_local so a batch's threads never share them and nothing is allocated per step.
  thread_local Eigen::Matrix<double, 3, Eigen::Dynamic> JL, DJ;
  JL.resize(3, nv);
  DJ.resize(3, nv);
  for (size_t k = 0; k < link_rot.size(); ++k) {
    const double cs = link_rot[k].x(), sn = link_rot[k].y();
    JL.row(0) = cs * link_J[k].row(0) + sn * link_J[k].row(1);
    JL.row(1) = -sn * link_J[k].row(0) + cs * link_J[k].row(1);
    JL.row(2) = link_J[k].row(2);
    const Eigen::Vector3d tw = JL * body.v;
    double f0 = 0, f1 = 0, f2 = 0, d00 = 0, d01 = 0, d02 = 0, d11 = 0, d12 = 0, d22 = 0;
    for (int i = h.link_first[k]; i < h.link_first[k + 1]; ++i) {
      const SurfaceElement& e = h.elements[i];
      const double vn = std::max(e.g.dot(tw), 0.0);  // pressure drag only when pushing into the water
      const double vs = e.h.dot(tw);
      const double avs = std::abs(vs);
      const double fn = e.k_normal * vn * vn, fs = e.k_tangent * avs * vs;
      const double dn = 2.0 * e.k_normal * vn, ds = 2.0 * e.k_tangent * avs;
      const Eigen::Vector3d& g = e.g;
      const Eigen::Vector3d& t = e.h;
      f0 -= fn * g[0] + fs * t[0];
      f1 -= fn * g[1] + fs * t[1];
      f2 -= fn * g[2] + fs * t[2];
      d00 += dn * g[0] * g[0] + ds * t[0] * t[0];
      d01 += dn * g[0] * g[1] + ds * t[0] * t[1];
      d02 += dn * g[0] * g[2] + ds * t[0] * t[2];
      d11 += dn * g[1] * g[1] + ds * t[1] * t[1];
      d12 += dn * g[1] * g[2] + ds * t[1] * t[2];
      d22 += dn * g[2] * g[2] + ds * t[2] * t[2];
    }
    Eigen::Matrix3d D;
    D << d00, d01, d02, d01, d11, d12, d02, d12, d22;
    Q.noalias() += JL.transpose() * Eigen::Vector3d(f0, f1, f2);
    DJ.noalias() = D * JL;
    B.noalias() += JL.transpose() * DJ;
  }
}

}  // namespace swimkit
