#include "coupling.h"

#include <algorithm>
#include <cmath>

namespace swimkit {

void coverage_init(FaceCoverage& cov, const FluidGrid& g) {
  cov.wu.assign((size_t)(g.nx + 1) * g.ny, 1.0);
  cov.wv.assign((size_t)g.nx * (g.ny + 1), 1.0);
  cov.link_u.assign(cov.wu.size(), -1);
  cov.link_v.assign(cov.wv.size(), -1);
  cov.touched_u.clear();
  cov.touched_v.clear();
  cov.corner_phi.assign((size_t)(g.nx + 1) * (g.ny + 1), 1e9);
  cov.active.assign((size_t)g.nx * g.ny, 1);
}

namespace {

// Fraction of the segment between two corner distances that lies in water (phi > 0).
inline double water_fraction(double p0, double p1) {
  if (p0 > 0.0 && p1 > 0.0) return 1.0;
  if (p0 <= 0.0 && p1 <= 0.0) return 0.0;
  return std::max(p0, p1) / (std::abs(p0) + std::abs(p1));
}

inline double body_distance(const SwimmerBody& body, const std::vector<Eigen::Vector3d>& poses, const Vec2& p, int* which) {
  double best = 1e9;
  int arg = -1;
  for (size_t k = 0; k < body.capsules.size(); ++k) {
    const double d = body_capsule_distance(body.capsules[k], poses[k], p);
    if (d < best) { best = d; arg = (int)k; }
  }
  if (which) *which = arg;
  return best;
}

struct Box {
  double xmin = 1e30, xmax = -1e30, ymin = 1e30, ymax = -1e30;
};

// Bounding box of the capsules at their poses (NaN where a pose or a capsule is not finite).
Box capsule_box(const SwimmerBody& body, const std::vector<Eigen::Vector3d>& poses) {
  Box b;
  bool finite = true;
  for (size_t k = 0; k < body.capsules.size(); ++k) {
    const Capsule& c = body.capsules[k];
    const double cs = std::cos(poses[k].z()), sn = std::sin(poses[k].z());
    for (const Vec2& e : {c.a, c.b}) {
      const double x = poses[k].x() + cs * e.x() - sn * e.y(), y = poses[k].y() + sn * e.x() + cs * e.y();
      finite = finite && std::isfinite(x - c.radius) && std::isfinite(x + c.radius) && std::isfinite(y - c.radius) &&
               std::isfinite(y + c.radius);
      b.xmin = std::min(b.xmin, x - c.radius); b.xmax = std::max(b.xmax, x + c.radius);
      b.ymin = std::min(b.ymin, y - c.radius); b.ymax = std::max(b.ymax, y + c.radius);
    }
  }
  if (!finite) b.xmin = b.xmax = b.ymin = b.ymax = std::nan("");
  return b;
}

CoverageStatus box_status(const FluidGrid& g, const Box& b) {
  if (!std::isfinite(b.xmin)) return CoverageStatus::NonFinite;
  const double x1 = g.ox + g.nx * g.dx, y1 = g.oy + g.ny * g.dx;
  return b.xmin >= g.ox && b.xmax <= x1 && b.ymin >= g.oy && b.ymax <= y1 ? CoverageStatus::Inside
                                                                          : CoverageStatus::OutsideWindow;
}

// floor/ceil of a position in cells as a clamped int: the cast itself is undefined for NaN or
// anything beyond int's range (a body 1e300 m wide), so clamp in double first; NaN gives lo.
inline int cell_index(double x, int lo, int hi) { return x > lo ? (x < hi ? (int)x : hi) : lo; }

// Normal-velocity row (1 x nv) of link k's material point p along axis (0: x, 1: y).
inline void point_row(const Eigen::Matrix<double, 3, Eigen::Dynamic>& J, const Eigen::Vector3d& pose, const Vec2& p,
                      int axis, Eigen::Ref<Eigen::RowVectorXd> out) {
  if (axis == 0) out = J.row(0) - (p.y() - pose.y()) * J.row(2);
  else out = J.row(1) + (p.x() - pose.x()) * J.row(2);
}

}  // namespace

void coverage_shift(FaceCoverage& cov, const FluidGrid& g, int di, int dj) {
  const int nx = g.nx, ny = g.ny;
  std::vector<double> wu(cov.wu.size(), 1.0), wv(cov.wv.size(), 1.0);
  std::vector<int> lu(cov.link_u.size(), -1), lv(cov.link_v.size(), -1);
  cov.touched_u.clear();
  cov.touched_v.clear();
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const int si = i + di, sj = j + dj;
      if (si < 0 || si > nx || sj < 0 || sj >= ny) continue;
      const int k = j * (nx + 1) + i, sk = sj * (nx + 1) + si;
      wu[k] = cov.wu[sk];
      lu[k] = cov.link_u[sk];
      if (wu[k] < 1.0) cov.touched_u.push_back(k);
    }
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int si = i + di, sj = j + dj;
      if (si < 0 || si >= nx || sj < 0 || sj > ny) continue;
      const int k = j * nx + i, sk = sj * nx + si;
      wv[k] = cov.wv[sk];
      lv[k] = cov.link_v[sk];
      if (wv[k] < 1.0) cov.touched_v.push_back(k);
    }
  cov.wu.swap(wu);
  cov.wv.swap(wv);
  cov.link_u.swap(lu);
  cov.link_v.swap(lv);
}

CoverageStatus coverage_check(const FluidGrid& g, const SwimmerBody& body, const std::vector<Eigen::Vector3d>& poses) {
  return box_status(g, capsule_box(body, poses));
}

CoverageStatus coverage_update(FaceCoverage& cov, FluidGrid& g, const SwimmerBody& body,
                               const std::vector<Eigen::Vector3d>& poses) {
  const int nx = g.nx, ny = g.ny;
  // Only faces that had solid before can gain water: remember just those (not whole arrays).
  const std::vector<int> prev_touched_u = cov.touched_u, prev_touched_v = cov.touched_v;
  cov.prev_wu.resize(prev_touched_u.size());
  cov.prev_wv.resize(prev_touched_v.size());
  for (size_t n = 0; n < prev_touched_u.size(); ++n) cov.prev_wu[n] = cov.wu[prev_touched_u[n]];
  for (size_t n = 0; n < prev_touched_v.size(); ++n) cov.prev_wv[n] = cov.wv[prev_touched_v[n]];
  for (int k : cov.touched_u) { cov.wu[k] = 1.0; cov.link_u[k] = -1; }
  for (int k : cov.touched_v) { cov.wv[k] = 1.0; cov.link_v[k] = -1; }
  cov.touched_u.clear();
  cov.touched_v.clear();
  // Energy-neutral re-rasterisation (see the header); only faces that had solid before can gain water.
  auto rescale = [&]() {
    for (size_t n = 0; n < prev_touched_u.size(); ++n) {
      const int k = prev_touched_u[n];
      const double w0 = cov.prev_wu[n], w1 = cov.wu[k];
      if (w1 > w0) g.U(k % (nx + 1), k / (nx + 1)) *= std::sqrt(w0 / w1);
    }
    for (size_t n = 0; n < prev_touched_v.size(); ++n) {
      const int k = prev_touched_v[n];
      const double w0 = cov.prev_wv[n], w1 = cov.wv[k];
      if (w1 > w0) g.V(k % nx, k / nx) *= std::sqrt(w0 / w1);
    }
  };
  std::fill(cov.active.begin(), cov.active.end(), 1);

  // Bounding box of the capsules in corner indices, with a cell of margin.
  const Box box = capsule_box(body, poses);
  const CoverageStatus status = box_status(g, box);
  const int i0 = cell_index(std::floor((box.xmin - g.ox) / g.dx) - 1, 0, nx + 1);
  const int i1 = cell_index(std::ceil((box.xmax - g.ox) / g.dx) + 1, -1, nx);
  const int j0 = cell_index(std::floor((box.ymin - g.oy) / g.dx) - 1, 0, ny + 1);
  const int j1 = cell_index(std::ceil((box.ymax - g.oy) / g.dx) + 1, -1, ny);
  if (status == CoverageStatus::NonFinite || i0 > i1 || j0 > j1) { rescale(); return status; }  // nothing to rasterise

  auto phi = [&](int i, int j) -> double& { return cov.corner_phi[(size_t)j * (nx + 1) + i]; };
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) phi(i, j) = body_distance(body, poses, Vec2(g.ox + i * g.dx, g.oy + j * g.dx), nullptr);

  // u face (i, j) spans corners (i, j)-(i, j+1); v face (i, j) spans (i, j)-(i+1, j).
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      double w = water_fraction(phi(i, j), phi(i, j + 1));
      if (w >= 1.0) continue;
      if (w < cov.min_fraction) w = 0.0;
      const int k = j * (nx + 1) + i;
      cov.wu[k] = w;
      body_distance(body, poses, Vec2(g.ox + i * g.dx, g.oy + (j + 0.5) * g.dx), &cov.link_u[k]);
      cov.touched_u.push_back(k);
    }
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i < i1; ++i) {
      double w = water_fraction(phi(i, j), phi(i + 1, j));
      if (w >= 1.0) continue;
      if (w < cov.min_fraction) w = 0.0;
      const int k = j * nx + i;
      cov.wv[k] = w;
      body_distance(body, poses, Vec2(g.ox + (i + 0.5) * g.dx, g.oy + j * g.dx), &cov.link_v[k]);
      cov.touched_v.push_back(k);
    }
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) phi(i, j) = 1e9;
  rescale();
  return status;
}

int coupling_project(FluidGrid& g, PressureSolver& solver, FaceCoverage& cov, CouplingWork& work, SwimmerBody* body_ptr,
                     const std::vector<Eigen::Vector3d>& poses, const Eigen::MatrixXd& Mt, double rho, double dt,
                     double tol, int max_iters) {
  // A null body is a fluid-only scene (the cavity): nv = 0 and no covered faces.
  const int nx = g.nx, ny = g.ny, nv = body_ptr ? body_ptr->model.nv : 0;
  const size_t nlinks = body_ptr ? body_ptr->capsules.size() : 0;
  const size_t ncells = (size_t)nx * ny;
  work.rhs.assign(ncells, 0.0);
  work.cell_row.assign(ncells, -1);
  work.link_J.resize(nlinks);
  for (size_t k = 0; k < nlinks; ++k) body_link_jacobian(*body_ptr, (int)k, work.link_J[k]);

  // Divergence of the predicted fluid velocity, weighted by water fractions (rows of D W u*).
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double div = cov.wu[(size_t)j * (nx + 1) + i + 1] * g.U(i + 1, j) - cov.wu[(size_t)j * (nx + 1) + i] * g.U(i, j) +
                         cov.wv[(size_t)(j + 1) * nx + i] * g.V(i, j + 1) - cov.wv[(size_t)j * nx + i] * g.V(i, j);
      work.rhs[(size_t)j * nx + i] = div;
    }

  // C = D (I - W) J: each covered face adds its solid part to the two cells beside it.
  LowRankCoupling& lr = work.low_rank;
  lr.cells.clear();
  std::vector<int>& row_of = work.cell_row;
  const size_t max_rows = cov.touched_u.size() * 2 + cov.touched_v.size() * 2;
  lr.rows.setZero((Eigen::Index)max_rows, nv);
  Eigen::RowVectorXd face_row(nv);
  auto add = [&](int ci, int cj, double sign, double solid) {
    if (ci < 0 || cj < 0 || ci >= nx || cj >= ny) return;
    const size_t c = (size_t)cj * nx + ci;
    if (row_of[c] < 0) { row_of[c] = (int)lr.cells.size(); lr.cells.push_back((int)c); }
    lr.rows.row(row_of[c]) += sign * solid * face_row;
  };
  for (int k : cov.touched_u) {
    const int i = k % (nx + 1), j = k / (nx + 1);
    const int link = cov.link_u[k];
    point_row(work.link_J[link], poses[link], Vec2(g.ox + i * g.dx, g.oy + (j + 0.5) * g.dx), 0, face_row);
    const double solid = 1.0 - cov.wu[k];
    add(i - 1, j, +1.0, solid);  // right face of the left cell
    add(i, j, -1.0, solid);      // left face of the right cell
  }
  for (int k : cov.touched_v) {
    const int i = k % nx, j = k / nx;
    const int link = cov.link_v[k];
    point_row(work.link_J[link], poses[link], Vec2(g.ox + (i + 0.5) * g.dx, g.oy + j * g.dx), 1, face_row);
    const double solid = 1.0 - cov.wv[k];
    add(i, j - 1, +1.0, solid);
    add(i, j, -1.0, solid);
  }
  lr.rows.conservativeResize((Eigen::Index)lr.cells.size(), nv);

  pressure_setup(solver, nx, ny, cov.wu, cov.wv, cov.active);
  const std::vector<uint8_t>& active = solver.levels[0].active;
  // Cells without any water face drop out; their coupling rows go with them.
  {
    size_t w = 0;
    for (size_t r = 0; r < lr.cells.size(); ++r) {
      if (!active[lr.cells[r]]) continue;
      if (w != r) { lr.cells[w] = lr.cells[r]; lr.rows.row(w) = lr.rows.row(r); }
      ++w;
    }
    lr.cells.resize(w);
    lr.rows.conservativeResize((Eigen::Index)w, nv);
  }
  const Eigen::MatrixXd Mt_inv = nv ? Eigen::MatrixXd(Mt.llt().solve(Eigen::MatrixXd::Identity(nv, nv))) : Eigen::MatrixXd();
  lr.S = (rho * g.dx * g.dx) * Mt_inv;
  if (nv && lr.cells.size()) {
    const Eigen::VectorXd cv = lr.rows * body_ptr->v;
    for (size_t r = 0; r < lr.cells.size(); ++r) work.rhs[lr.cells[r]] += cv[(Eigen::Index)r];
  }
  const double scale = -rho * g.dx / dt;
  for (size_t c = 0; c < ncells; ++c) work.rhs[c] = active[c] ? scale * work.rhs[c] : 0.0;

  const int iters = pressure_solve(solver, work.rhs, &lr, tol, max_iters);
  const std::vector<double>& p = solver.p;

  // Fluid: u -= dt/(rho dx) * (p_right - p_left) on faces with water; pressure 0 outside an open domain.
  const double k = dt / (rho * g.dx);
  auto P = [&](int i, int j) -> double {
    if (i < 0 || j < 0 || i >= nx || j >= ny) return 0.0;
    return p[(size_t)j * nx + i];
  };
  const bool open = g.boundary == FluidBoundary::Open;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      if (!open && (i == 0 || i == nx)) continue;
      if (cov.wu[(size_t)j * (nx + 1) + i] > 0.0) g.U(i, j) -= k * (P(i, j) - P(i - 1, j));
    }
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (!open && (j == 0 || j == ny)) continue;
      if (cov.wv[(size_t)j * nx + i] > 0.0) g.V(i, j) -= k * (P(i, j) - P(i, j - 1));
    }
  // Body: v = v* + dt dx Mt^{-1} C^T p.
  if (nv && lr.cells.size()) {
    Eigen::VectorXd ctp = Eigen::VectorXd::Zero(nv);
    for (size_t r = 0; r < lr.cells.size(); ++r) ctp += lr.rows.row(r).transpose() * p[lr.cells[r]];
    body_ptr->v += (dt * g.dx) * (Mt_inv * ctp);
  }
  // Faces fully inside the body carry the body's velocity, so advection near it sees the solid motion.
  Eigen::RowVectorXd row(nv);
  for (int kf : cov.touched_u) {
    if (cov.wu[kf] > 0.0) continue;
    const int i = kf % (nx + 1), j = kf / (nx + 1), link = cov.link_u[kf];
    point_row(work.link_J[link], poses[link], Vec2(g.ox + i * g.dx, g.oy + (j + 0.5) * g.dx), 0, row);
    g.U(i, j) = row.dot(body_ptr->v);
  }
  for (int kf : cov.touched_v) {
    if (cov.wv[kf] > 0.0) continue;
    const int i = kf % nx, j = kf / nx, link = cov.link_v[kf];
    point_row(work.link_J[link], poses[link], Vec2(g.ox + (i + 0.5) * g.dx, g.oy + j * g.dx), 1, row);
    g.V(i, j) = row.dot(body_ptr->v);
  }
  fluid_fill_ghosts(g);
  return iters;
}

}  // namespace swimkit
