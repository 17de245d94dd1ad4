#include "simplified_hydro.h"

#include <algorithm>
#include <cmath>

#include "simd.h"

namespace swimkit {

static void element_push(SimplifiedHydro& h, const Vec2& p, const Vec2& n, double length) {
  const Vec2 t(-n.y(), n.x());
  h.gx.push_back(n.x());
  h.gy.push_back(n.y());
  h.gz.push_back(p.x() * n.y() - p.y() * n.x());
  h.hx.push_back(t.x());
  h.hy.push_back(t.y());
  h.hz.push_back(p.x() * t.y() - p.y() * t.x());
  h.k_normal.push_back(h.rho * h.c_normal * length);
  h.k_tangent.push_back(h.rho * h.c_tangent * length);
}

void hydro_init(SimplifiedHydro& h, const SwimmerBody& body, double rho, double c_normal, double c_tangent, int per_side) {
  h = SimplifiedHydro();
  h.rho = rho;
  h.c_normal = c_normal;
  h.c_tangent = c_tangent;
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
      for (double side : {1.0, -1.0}) element_push(h, mid + side * c.radius * nrm, side * nrm, L / per_side);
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
        element_push(h, centre + c.radius * n, n, M_PI * c.radius / cap_n);
      }
    }
    // Zero-drag padding: a unit normal keeps the geometry harmless, k = 0 makes its force exactly 0.
    while (h.gx.size() % kHydroLanes) element_push(h, Vec2(0, 0), Vec2(1, 0), 0.0);
    h.link_first.push_back((int)h.gx.size());
  }
}

namespace {

// One link's drag wrench f (link frame) and its damping D = -df/dtwist (symmetric 3x3, upper
// triangle d00 d01 d02 d11 d12 d22) for the link twist tw, summed over elements [first, last).
// Each lane accumulates every kHydroLanes-th element; the lanes are added in a fixed order.
SWIMKIT_SIMD_CLONES
void link_drag(const SimplifiedHydro& h, int first, int last, const double tw[3], double f[3], double d[6]) {
  constexpr int L = kHydroLanes;
  double af0[L] = {}, af1[L] = {}, af2[L] = {};
  double ad00[L] = {}, ad01[L] = {}, ad02[L] = {}, ad11[L] = {}, ad12[L] = {}, ad22[L] = {};
  const double* gx = h.gx.data(); const double* gy = h.gy.data(); const double* gz = h.gz.data();
  const double* hx = h.hx.data(); const double* hy = h.hy.data(); const double* hz = h.hz.data();
  const double* kn = h.k_normal.data(); const double* kt = h.k_tangent.data();
  for (int i = first; i < last; i += L) {
    for (int l = 0; l < L; ++l) {
      const int e = i + l;
      // Pressure drag only when pushing into the water (branch-free: half the elements flip each stroke).
      const double vn = std::max(gx[e] * tw[0] + gy[e] * tw[1] + gz[e] * tw[2], 0.0);
      const double vs = hx[e] * tw[0] + hy[e] * tw[1] + hz[e] * tw[2];
      const double avs = std::abs(vs);
      const double fn = kn[e] * vn * vn, fs = kt[e] * avs * vs;
      const double dn = 2.0 * kn[e] * vn, ds = 2.0 * kt[e] * avs;
      af0[l] -= fn * gx[e] + fs * hx[e];
      af1[l] -= fn * gy[e] + fs * hy[e];
      af2[l] -= fn * gz[e] + fs * hz[e];
      ad00[l] += dn * gx[e] * gx[e] + ds * hx[e] * hx[e];
      ad01[l] += dn * gx[e] * gy[e] + ds * hx[e] * hy[e];
      ad02[l] += dn * gx[e] * gz[e] + ds * hx[e] * hz[e];
      ad11[l] += dn * gy[e] * gy[e] + ds * hy[e] * hy[e];
      ad12[l] += dn * gy[e] * gz[e] + ds * hy[e] * hz[e];
      ad22[l] += dn * gz[e] * gz[e] + ds * hz[e] * hz[e];
    }
  }
  static_assert(kHydroLanes == 4, "the lane sums below add four lanes");
  auto sum = [](const double* a) { return (a[0] + a[1]) + (a[2] + a[3]); };
  f[0] = sum(af0); f[1] = sum(af1); f[2] = sum(af2);
  d[0] = sum(ad00); d[1] = sum(ad01); d[2] = sum(ad02); d[3] = sum(ad11); d[4] = sum(ad12); d[5] = sum(ad22);
}

}  // namespace

void hydro_forces(const SimplifiedHydro& h, const SwimmerBody& body, const std::vector<Eigen::Vector2d>& link_rot,
                  const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& link_J, Eigen::VectorXd& Q, Eigen::MatrixXd& B) {
  const int nv = body.model.nv;
  Q.setZero(nv);
  B.setZero(nv, nv);
  // Per link: its twist in its own frame, the elements' wrench and damping summed there, then one
  // mapping to joint space through the Jacobian in the link's frame, over only the columns that move
  // the link (a tail link of a chain has all of them, the root three). Plain loops: at these sizes
  // (nv ~ 10) Eigen's dynamic-size product kernels cost more than the arithmetic. The buffer is
  // thread_local so a batch's threads never share it and nothing is allocated per step.
  thread_local std::vector<double> JL;
  JL.resize(3 * (size_t)nv);
  for (size_t k = 0; k < link_rot.size(); ++k) {
    const std::vector<int>& cols = body.link_columns[k];
    const int m = (int)cols.size();
    const double cs = link_rot[k].x(), sn = link_rot[k].y();
    double tw[3] = {0.0, 0.0, 0.0};
    for (int a = 0; a < m; ++a) {
      const int c = cols[a];
      const double jx = link_J[k](0, c), jy = link_J[k](1, c), jw = link_J[k](2, c);
      JL[3 * a + 0] = cs * jx + sn * jy;  // world-aligned -> link frame
      JL[3 * a + 1] = -sn * jx + cs * jy;
      JL[3 * a + 2] = jw;
      for (int r = 0; r < 3; ++r) tw[r] += JL[3 * a + r] * body.v[c];
    }
    double f[3], d[6];
    link_drag(h, h.link_first[k], h.link_first[k + 1], tw, f, d);
    const double D[3][3] = {{d[0], d[1], d[2]}, {d[1], d[3], d[4]}, {d[2], d[4], d[5]}};
    for (int a = 0; a < m; ++a) {
      const double* ja = &JL[3 * a];
      Q[cols[a]] += ja[0] * f[0] + ja[1] * f[1] + ja[2] * f[2];
      const double da[3] = {D[0][0] * ja[0] + D[0][1] * ja[1] + D[0][2] * ja[2],
                            D[1][0] * ja[0] + D[1][1] * ja[1] + D[1][2] * ja[2],
                            D[2][0] * ja[0] + D[2][1] * ja[1] + D[2][2] * ja[2]};
      // B is symmetric: fill its upper triangle here (cols ascend, so b <= a is row <= column), mirror once below.
      for (int b = 0; b <= a; ++b) {
        const double* jb = &JL[3 * b];
        B(cols[b], cols[a]) += jb[0] * da[0] + jb[1] * da[1] + jb[2] * da[2];
      }
    }
  }
  B.triangularView<Eigen::StrictlyLower>() = B.transpose();
}

}  // namespace swimkit
