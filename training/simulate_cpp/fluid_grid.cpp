#include "fluid_grid.h"

#include <algorithm>
#include <cmath>

namespace swimkit {

void fluid_init(FluidGrid& g, int nx, int ny, double dx, FluidBoundary boundary) {
  g.nx = nx;
  g.ny = ny;
  g.dx = dx;
  g.boundary = boundary;
  const size_t nu = (size_t)(nx + 1) * (ny + 2), nv = (size_t)(nx + 2) * (ny + 1);
  g.u.assign(nu, 0.0);
  g.v.assign(nv, 0.0);
  g.u_scratch.assign(nu, 0.0);
  g.v_scratch.assign(nv, 0.0);
  g.u_back.assign(nu, 0.0);
  g.v_back.assign(nv, 0.0);
}

void fluid_clear(FluidGrid& g) {
  std::fill(g.u.begin(), g.u.end(), 0.0);
  std::fill(g.v.begin(), g.v.end(), 0.0);
}

static void fill_ghosts(FluidGrid& g, std::vector<double>& u, std::vector<double>& v) {
  const int nx = g.nx, ny = g.ny;
  auto U = [&](int i, int j) -> double& { return u[(size_t)(j + 1) * (nx + 1) + i]; };
  auto V = [&](int i, int j) -> double& { return v[(size_t)j * (nx + 2) + (i + 1)]; };
  if (g.boundary == FluidBoundary::Open) {
    for (int i = 0; i <= nx; ++i) { U(i, -1) = U(i, 0); U(i, ny) = U(i, ny - 1); }
    for (int j = 0; j <= ny; ++j) { V(-1, j) = V(0, j); V(nx, j) = V(nx - 1, j); }
  } else {
    // No-slip: the ghost mirrors the interior so the wall value (average) equals the wall velocity.
    for (int i = 0; i <= nx; ++i) { U(i, -1) = -U(i, 0); U(i, ny) = 2.0 * g.lid_speed - U(i, ny - 1); }
    for (int j = 0; j <= ny; ++j) { V(-1, j) = -V(0, j); V(nx, j) = -V(nx - 1, j); }
    for (int j = 0; j < ny; ++j) { U(0, j) = 0.0; U(nx, j) = 0.0; }
    for (int i = 0; i < nx; ++i) { V(i, 0) = 0.0; V(i, ny) = 0.0; }
  }
}

void fluid_fill_ghosts(FluidGrid& g) { fill_ghosts(g, g.u, g.v); }

namespace {

struct Stencil {
  double value, lo, hi;
};

// Bilinear sample of a component stored with row stride `stride`; (gx, gy) in index units of that array.
inline Stencil sample(const std::vector<double>& a, int stride, int imax, int jmax, double gx, double gy) {
  gx = std::min(std::max(gx, 0.0), (double)imax);
  gy = std::min(std::max(gy, 0.0), (double)jmax);
  int i = std::min((int)gx, imax - 1), j = std::min((int)gy, jmax - 1);
  const double fx = gx - i, fy = gy - j;
  const double a00 = a[(size_t)j * stride + i], a10 = a[(size_t)j * stride + i + 1];
  const double a01 = a[(size_t)(j + 1) * stride + i], a11 = a[(size_t)(j + 1) * stride + i + 1];
  Stencil s;
  s.value = (1 - fy) * ((1 - fx) * a00 + fx * a10) + fy * ((1 - fx) * a01 + fx * a11);
  s.lo = std::min(std::min(a00, a10), std::min(a01, a11));
  s.hi = std::max(std::max(a00, a10), std::max(a01, a11));
  return s;
}

// u array index space: column i = x/dx, row r = y/dx - 0.5 + 1 (ghost row first).
inline Stencil sample_u(const FluidGrid& g, const std::vector<double>& u, double x, double y) {
  return sample(u, g.nx + 1, g.nx, g.ny + 1, (x - g.ox) / g.dx, (y - g.oy) / g.dx + 0.5);
}
inline Stencil sample_v(const FluidGrid& g, const std::vector<double>& v, double x, double y) {
  return sample(v, g.nx + 2, g.nx + 1, g.ny, (x - g.ox) / g.dx + 0.5, (y - g.oy) / g.dx);
}

}  // namespace

double fluid_sample_u(const FluidGrid& g, const std::vector<double>& u, double x, double y) { return sample_u(g, u, x, y).value; }
double fluid_sample_v(const FluidGrid& g, const std::vector<double>& v, double x, double y) { return sample_v(g, v, x, y).value; }

// Semi-Lagrangian step of both components from (us, vs) into (ud, vd): RK2 back-trace through the
// current velocity, starting from the exact staggered velocity at the face. With lo/hi given, the
// source stencil's bounds are stored too (the MacCormack limiter needs them).
static void advect_pass(FluidGrid& g, double dt, const std::vector<double>& us, const std::vector<double>& vs,
                        std::vector<double>& ud, std::vector<double>& vd, std::vector<double>* u_lo,
                        std::vector<double>* u_hi, std::vector<double>* v_lo, std::vector<double>* v_hi) {
  const int nx = g.nx, ny = g.ny;
  const double dx = g.dx;
  auto trace = [&](double x, double y, double u0, double v0, double& bx, double& by) {
    const double mx = x - 0.5 * dt * u0, my = y - 0.5 * dt * v0;
    bx = x - dt * sample_u(g, g.u, mx, my).value;
    by = y - dt * sample_v(g, g.v, mx, my).value;
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = g.ox + i * dx, y = g.oy + (j + 0.5) * dx;
      const double v0 = 0.25 * (g.V(i - 1, j) + g.V(i, j) + g.V(i - 1, j + 1) + g.V(i, j + 1));
      double bx, by;
      trace(x, y, g.U(i, j), v0, bx, by);
      const Stencil st = sample_u(g, us, bx, by);
      const size_t k = (size_t)(j + 1) * (nx + 1) + i;
      ud[k] = st.value;
      if (u_lo) { (*u_lo)[k] = st.lo; (*u_hi)[k] = st.hi; }
    }
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = g.ox + (i + 0.5) * dx, y = g.oy + j * dx;
      const double u0 = 0.25 * (g.U(i, j - 1) + g.U(i + 1, j - 1) + g.U(i, j) + g.U(i + 1, j));
      double bx, by;
      trace(x, y, u0, g.V(i, j), bx, by);
      const Stencil st = sample_v(g, vs, bx, by);
      const size_t k = (size_t)j * (nx + 2) + (i + 1);
      vd[k] = st.value;
      if (v_lo) { (*v_lo)[k] = st.lo; (*v_hi)[k] = st.hi; }
    }
}

void fluid_advect(FluidGrid& g, double dt, Advection scheme) {
  fluid_fill_ghosts(g);
  if (scheme == Advection::SemiLagrangian) {
    advect_pass(g, dt, g.u, g.v, g.u_scratch, g.v_scratch, nullptr, nullptr, nullptr, nullptr);
  } else {
    // MacCormack (Selle et al. 2008): forward step, backward step, half the round-trip error added
    // back, clamped to the forward step's source stencil so no new extrema appear.
    g.u_lo.resize(g.u.size()); g.u_hi.resize(g.u.size()); g.v_lo.resize(g.v.size()); g.v_hi.resize(g.v.size());
    advect_pass(g, dt, g.u, g.v, g.u_scratch, g.v_scratch, &g.u_lo, &g.u_hi, &g.v_lo, &g.v_hi);
    fill_ghosts(g, g.u_scratch, g.v_scratch);
    advect_pass(g, -dt, g.u_scratch, g.v_scratch, g.u_back, g.v_back, nullptr, nullptr, nullptr, nullptr);
    for (size_t k = 0; k < g.u.size(); ++k)
      g.u_scratch[k] = std::min(std::max(g.u_scratch[k] + 0.5 * (g.u[k] - g.u_back[k]), g.u_lo[k]), g.u_hi[k]);
    for (size_t k = 0; k < g.v.size(); ++k)
      g.v_scratch[k] = std::min(std::max(g.v_scratch[k] + 0.5 * (g.v[k] - g.v_back[k]), g.v_lo[k]), g.v_hi[k]);
  }
  g.u.swap(g.u_scratch);
  g.v.swap(g.v_scratch);
  fluid_fill_ghosts(g);
}

void fluid_diffuse(FluidGrid& g, double nu, double dt) {
  if (nu <= 0.0) return;
  fluid_fill_ghosts(g);
  const int nx = g.nx, ny = g.ny;
  const double a = nu * dt / (g.dx * g.dx);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double c = g.U(i, j);
      const double e = g.U(std::min(i + 1, nx), j), w = g.U(std::max(i - 1, 0), j);
      g.u_scratch[(size_t)(j + 1) * (nx + 1) + i] = c + a * (e + w + g.U(i, j + 1) + g.U(i, j - 1) - 4.0 * c);
    }
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double c = g.V(i, j);
      const double n = g.V(i, std::min(j + 1, ny)), s = g.V(i, std::max(j - 1, 0));
      g.v_scratch[(size_t)j * (nx + 2) + (i + 1)] = c + a * (n + s + g.V(i + 1, j) + g.V(i - 1, j) - 4.0 * c);
    }
  g.u.swap(g.u_scratch);
  g.v.swap(g.v_scratch);
  fluid_fill_ghosts(g);
}

void fluid_shift(FluidGrid& g, int di, int dj) {
  if (di == 0 && dj == 0) return;
  const int nx = g.nx, ny = g.ny;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const int si = i + di, sj = j + dj;
      g.u_scratch[(size_t)(j + 1) * (nx + 1) + i] = (si >= 0 && si <= nx && sj >= 0 && sj < ny) ? g.U(si, sj) : 0.0;
    }
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int si = i + di, sj = j + dj;
      g.v_scratch[(size_t)j * (nx + 2) + (i + 1)] = (si >= 0 && si < nx && sj >= 0 && sj <= ny) ? g.V(si, sj) : 0.0;
    }
  g.u.swap(g.u_scratch);
  g.v.swap(g.v_scratch);
  g.ox += di * g.dx;
  g.oy += dj * g.dx;
  fluid_fill_ghosts(g);
}

double fluid_max_speed(const FluidGrid& g) {
  double m = 0.0;
  for (double x : g.u) m = std::max(m, std::abs(x));
  for (double x : g.v) m = std::max(m, std::abs(x));
  return m;
}

double fluid_kinetic_energy(const FluidGrid& g, double rho, const std::vector<double>& wu, const std::vector<double>& wv) {
  double e = 0.0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i <= g.nx; ++i) {
      const double w = wu.empty() ? 1.0 : wu[(size_t)j * (g.nx + 1) + i];
      e += w * g.U(i, j) * g.U(i, j);
    }
  for (int j = 0; j <= g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double w = wv.empty() ? 1.0 : wv[(size_t)j * g.nx + i];
      e += w * g.V(i, j) * g.V(i, j);
    }
  return 0.5 * rho * g.dx * g.dx * e;
}

void fluid_vorticity(const FluidGrid& g, std::vector<double>& out) {
  const int nx = g.nx, ny = g.ny;
  out.assign((size_t)(nx + 1) * (ny + 1), 0.0);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      // dv/dx - du/dy at corner (i, j); ghosts give the one-sided values at the boundary.
      const double dvdx = (g.V(std::min(i, nx), j) - g.V(std::max(i - 1, -1), j)) / g.dx;
      const double dudy = (g.U(i, std::min(j, ny)) - g.U(i, std::max(j - 1, -1))) / g.dx;
      out[(size_t)j * (nx + 1) + i] = dvdx - dudy;
    }
}

}  // namespace swimkit
