#include "fluid_grid.h"

#include "simd.h"

#include <algorithm>
#include <cmath>

#ifdef SWIMKIT_X86_DISPATCH
#include <immintrin.h>
#endif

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

// Bilinear sample of a component stored with row stride `stride`, (gx, gy) in index units of that
// array, clamped to the stored ghosts; with lo/hi, also the stencil's min and max.
inline double bilerp(const double* q, int stride, int imax, int jmax, double gx, double gy, double* lo, double* hi) {
  // max(0, g) (this operand order) maps NaN to 0, so no NaN position can reach the int cast below.
  gx = std::min(std::max(0.0, gx), (double)imax);
  gy = std::min(std::max(0.0, gy), (double)jmax);
  const int i = std::min((int)gx, imax - 1), j = std::min((int)gy, jmax - 1);
  const double fx = gx - (double)i, fy = gy - (double)j;
  const int k = j * stride + i;
  const double a00 = q[k], a10 = q[k + 1], a01 = q[k + stride], a11 = q[k + stride + 1];
  if (lo) {
    *lo = std::min(std::min(a00, a10), std::min(a01, a11));
    *hi = std::max(std::max(a00, a10), std::max(a01, a11));
  }
  return (1.0 - fy) * ((1.0 - fx) * a00 + fx * a10) + fy * ((1.0 - fx) * a01 + fx * a11);
}

}  // namespace

// World position to the u array's index space: column = x/dx, row = y/dx - 0.5 + 1 (ghost row first).
double fluid_sample_u(const FluidGrid& g, const std::vector<double>& u, double x, double y) {
  return bilerp(u.data(), g.nx + 1, g.nx, g.ny + 1, (x - g.ox) / g.dx, (y - g.oy) / g.dx + 0.5, nullptr, nullptr);
}
double fluid_sample_v(const FluidGrid& g, const std::vector<double>& v, double x, double y) {
  return bilerp(v.data(), g.nx + 2, g.nx + 1, g.ny, (x - g.ox) / g.dx + 0.5, (y - g.oy) / g.dx, nullptr, nullptr);
}

// Semi-Lagrangian step of both components from (us, vs) into (ud, vd): RK2 back-trace through the
// current velocity (g.u, g.v), starting from the exact staggered velocity at the face. With bounds
// arrays, the source stencil's min and max are stored too (the MacCormack limiter needs them).
//
// Positions are in index units (distance / dx from the window origin): the u array is sampled at
// (X, Y + 0.5), the v array at (X + 0.5, Y), clamped to the stored ghosts. Rows go four faces at a
// time through an AVX2 kernel where the CPU has it (the compiler does not vectorise these gathers);
// it performs the same IEEE operations in the same order as the scalar code (min/max operands
// ordered like std::min/max, no FMA), so both give identical numbers.
namespace {

struct AdvectRow {
  const double *u, *v, *src;  // velocity (traced through) and the advected component
  double *dst, *lo, *hi;      // lo/hi may be null
  int su, sv;                 // row strides of u and v
  int s_stride, s_imax, s_jmax;  // the advected component's layout
  double s_ox, s_oy;          // its sample offset: (X + s_ox, Y + s_oy)
  double a, half_a;           // dt / dx and 0.5 dt / dx
};


// One face at (X, Y) with its own-component velocity w0 and the 4-neighbour mean of the other.
inline void advect_face(const AdvectRow& r, int nx, int ny, double X, double Y, double u0, double v0, int k) {
  const double mx = X - r.half_a * u0, my = Y - r.half_a * v0;
  const double um = bilerp(r.u, r.su, nx, ny + 1, mx, my + 0.5, nullptr, nullptr);
  const double vm = bilerp(r.v, r.sv, nx + 1, ny, mx + 0.5, my, nullptr, nullptr);
  const double bx = X - r.a * um, by = Y - r.a * vm;
  r.dst[k] = bilerp(r.src, r.s_stride, r.s_imax, r.s_jmax, bx + r.s_ox, by + r.s_oy, r.lo ? r.lo + k : nullptr,
                    r.hi ? r.hi + k : nullptr);
}

// u face (i, j) at (i, j + 0.5), v averaged from its four neighbours; v face (i, j) at (i + 0.5, j).
inline void advect_u_face(const AdvectRow& r, int nx, int ny, int i, int j) {
  const int k = (j + 1) * r.su + i;
  const double v0 = 0.25 * (r.v[j * r.sv + i] + r.v[j * r.sv + i + 1] + r.v[(j + 1) * r.sv + i] + r.v[(j + 1) * r.sv + i + 1]);
  advect_face(r, nx, ny, (double)i, j + 0.5, r.u[k], v0, k);
}
inline void advect_v_face(const AdvectRow& r, int nx, int ny, int i, int j) {
  const int k = j * r.sv + i + 1;
  const double u0 = 0.25 * (r.u[j * r.su + i] + r.u[j * r.su + i + 1] + r.u[(j + 1) * r.su + i] + r.u[(j + 1) * r.su + i + 1]);
  advect_face(r, nx, ny, i + 0.5, (double)j, u0, r.v[k], k);
}

#ifdef SWIMKIT_X86_DISPATCH
__attribute__((target("avx2"))) inline __m256d bilerp4(const double* q, int stride, int imax, int jmax, __m256d gx,
                                                       __m256d gy, __m256d* lo, __m256d* hi) {
  const __m256d zero = _mm256_setzero_pd();
  gx = _mm256_min_pd(_mm256_set1_pd((double)imax), _mm256_max_pd(gx, zero));  // == std::min(std::max(0, gx), imax)
  gy = _mm256_min_pd(_mm256_set1_pd((double)jmax), _mm256_max_pd(gy, zero));
  const __m128i i = _mm_min_epi32(_mm256_cvttpd_epi32(gx), _mm_set1_epi32(imax - 1));
  const __m128i j = _mm_min_epi32(_mm256_cvttpd_epi32(gy), _mm_set1_epi32(jmax - 1));
  const __m256d fx = _mm256_sub_pd(gx, _mm256_cvtepi32_pd(i)), fy = _mm256_sub_pd(gy, _mm256_cvtepi32_pd(j));
  const __m128i k = _mm_add_epi32(_mm_mullo_epi32(j, _mm_set1_epi32(stride)), i);
  const __m256d a00 = _mm256_i32gather_pd(q, k, 8), a10 = _mm256_i32gather_pd(q + 1, k, 8);
  const __m256d a01 = _mm256_i32gather_pd(q + stride, k, 8), a11 = _mm256_i32gather_pd(q + stride + 1, k, 8);
  if (lo) {
    // std::min(a, b) is (b < a) ? b : a == _mm256_min_pd(b, a); likewise for max.
    *lo = _mm256_min_pd(_mm256_min_pd(a11, a01), _mm256_min_pd(a10, a00));
    *hi = _mm256_max_pd(_mm256_max_pd(a11, a01), _mm256_max_pd(a10, a00));
  }
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d omfx = _mm256_sub_pd(one, fx), omfy = _mm256_sub_pd(one, fy);
  const __m256d r0 = _mm256_add_pd(_mm256_mul_pd(omfx, a00), _mm256_mul_pd(fx, a10));
  const __m256d r1 = _mm256_add_pd(_mm256_mul_pd(omfx, a01), _mm256_mul_pd(fx, a11));
  return _mm256_add_pd(_mm256_mul_pd(omfy, r0), _mm256_mul_pd(fy, r1));
}

// Four faces X0 .. X0 + 3 of one row; u0/v0 as in advect_face.
__attribute__((target("avx2"))) inline void advect_face4(const AdvectRow& r, int nx, int ny, double X0, double Y,
                                                         __m256d u0, __m256d v0, int k) {
  const __m256d X = _mm256_add_pd(_mm256_set1_pd(X0), _mm256_set_pd(3.0, 2.0, 1.0, 0.0)), Yv = _mm256_set1_pd(Y);
  const __m256d ha = _mm256_set1_pd(r.half_a), a = _mm256_set1_pd(r.a), h = _mm256_set1_pd(0.5);
  const __m256d mx = _mm256_sub_pd(X, _mm256_mul_pd(ha, u0)), my = _mm256_sub_pd(Yv, _mm256_mul_pd(ha, v0));
  const __m256d um = bilerp4(r.u, r.su, nx, ny + 1, mx, _mm256_add_pd(my, h), nullptr, nullptr);
  const __m256d vm = bilerp4(r.v, r.sv, nx + 1, ny, _mm256_add_pd(mx, h), my, nullptr, nullptr);
  const __m256d bx = _mm256_sub_pd(X, _mm256_mul_pd(a, um)), by = _mm256_sub_pd(Yv, _mm256_mul_pd(a, vm));
  __m256d lo, hi;
  const __m256d val = bilerp4(r.src, r.s_stride, r.s_imax, r.s_jmax, _mm256_add_pd(bx, _mm256_set1_pd(r.s_ox)),
                              _mm256_add_pd(by, _mm256_set1_pd(r.s_oy)), r.lo ? &lo : nullptr, r.lo ? &hi : nullptr);
  _mm256_storeu_pd(r.dst + k, val);
  if (r.lo) { _mm256_storeu_pd(r.lo + k, lo); _mm256_storeu_pd(r.hi + k, hi); }
}

__attribute__((target("avx2"))) void advect_rows_avx2(const AdvectRow& ru, const AdvectRow& rv, int nx, int ny) {
  const __m256d quarter = _mm256_set1_pd(0.25);
  for (int j = 0; j < ny; ++j) {
    int i = 0;
    for (; i + 3 <= nx; i += 4) {  // u faces i .. i + 3 (of 0 .. nx)
      const double* vr0 = ru.v + j * ru.sv + i;
      const double* vr1 = vr0 + ru.sv;
      const __m256d v0 = _mm256_mul_pd(quarter, _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_loadu_pd(vr0), _mm256_loadu_pd(vr0 + 1)),
                                                                               _mm256_loadu_pd(vr1)), _mm256_loadu_pd(vr1 + 1)));
      const int k = (j + 1) * ru.su + i;
      advect_face4(ru, nx, ny, (double)i, j + 0.5, _mm256_loadu_pd(ru.u + k), v0, k);
    }
    for (; i <= nx; ++i) advect_u_face(ru, nx, ny, i, j);
  }
  for (int j = 0; j <= ny; ++j) {
    int i = 0;
    for (; i + 4 <= nx; i += 4) {  // v faces i .. i + 3 (of 0 .. nx - 1)
      const double* ur0 = rv.u + j * rv.su + i;
      const double* ur1 = ur0 + rv.su;
      const __m256d u0 = _mm256_mul_pd(quarter, _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_loadu_pd(ur0), _mm256_loadu_pd(ur0 + 1)),
                                                                               _mm256_loadu_pd(ur1)), _mm256_loadu_pd(ur1 + 1)));
      const int k = j * rv.sv + i + 1;
      advect_face4(rv, nx, ny, i + 0.5, (double)j, u0, _mm256_loadu_pd(rv.v + k), k);
    }
    for (; i < nx; ++i) advect_v_face(rv, nx, ny, i, j);
  }
}
#endif

void advect_rows_scalar(const AdvectRow& ru, const AdvectRow& rv, int nx, int ny) {
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i <= nx; ++i) advect_u_face(ru, nx, ny, i, j);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i < nx; ++i) advect_v_face(rv, nx, ny, i, j);
}

}  // namespace

static void advect_pass(FluidGrid& g, double dt, const std::vector<double>& us, const std::vector<double>& vs,
                        std::vector<double>& ud, std::vector<double>& vd, std::vector<double>* u_lo,
                        std::vector<double>* u_hi, std::vector<double>* v_lo, std::vector<double>* v_hi) {
  const int nx = g.nx, ny = g.ny;
  const double a = dt / g.dx;
  const AdvectRow ru{g.u.data(), g.v.data(), us.data(), ud.data(), u_lo ? u_lo->data() : nullptr, u_hi ? u_hi->data() : nullptr,
                     nx + 1, nx + 2, nx + 1, nx, ny + 1, 0.0, 0.5, a, 0.5 * a};
  const AdvectRow rv{g.u.data(), g.v.data(), vs.data(), vd.data(), v_lo ? v_lo->data() : nullptr, v_hi ? v_hi->data() : nullptr,
                     nx + 1, nx + 2, nx + 2, nx + 1, ny, 0.5, 0.0, a, 0.5 * a};
#ifdef SWIMKIT_X86_DISPATCH
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2 && g.simd) return advect_rows_avx2(ru, rv, nx, ny);
#endif
  advect_rows_scalar(ru, rv, nx, ny);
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

namespace {
// Four running maxima: one is a chain of dependent compares. max is order-independent, so the
// result does not change. std::max skips NaNs; the z sums do not (x * 0 is 0 for finite x, NaN for
// NaN and Inf), so a field with any non-finite value gives NaN instead of passing for a slow one.
SWIMKIT_SIMD_CLONES
double max_abs(const double* x, size_t n) {
  double m0 = 0.0, m1 = 0.0, m2 = 0.0, m3 = 0.0, z0 = 0.0, z1 = 0.0, z2 = 0.0, z3 = 0.0;
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    m0 = std::max(m0, std::abs(x[i]));
    m1 = std::max(m1, std::abs(x[i + 1]));
    m2 = std::max(m2, std::abs(x[i + 2]));
    m3 = std::max(m3, std::abs(x[i + 3]));
    z0 += x[i] * 0.0;
    z1 += x[i + 1] * 0.0;
    z2 += x[i + 2] * 0.0;
    z3 += x[i + 3] * 0.0;
  }
  for (; i < n; ++i) {
    m0 = std::max(m0, std::abs(x[i]));
    z0 += x[i] * 0.0;
  }
  return std::max(std::max(m0, m1), std::max(m2, m3)) + ((z0 + z1) + (z2 + z3));
}
}  // namespace

double fluid_max_speed(const FluidGrid& g) {
  const double a = max_abs(g.u.data(), g.u.size()), b = max_abs(g.v.data(), g.v.size());
  return std::max(a, b) + ((a - a) + (b - b));  // NaN if either is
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
