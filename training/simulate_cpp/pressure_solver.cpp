#include "pressure_solver.h"

#include "simd.h"

#include <algorithm>
#include <cmath>

namespace swimkit {

namespace {

inline size_t pad(const PoissonLevel& L, int i, int j) { return (size_t)(j + 1) * L.stride + (i + 1); }

void level_alloc(PoissonLevel& L, int nx, int ny) {
  L.nx = nx;
  L.ny = ny;
  L.stride = nx + 2;
  const size_t n = (size_t)(nx + 2) * (ny + 2);
  for (auto* v : {&L.ce, &L.cn, &L.diag, &L.diag_active, &L.inv_diag, &L.x, &L.b, &L.r}) v->assign(n, 0.0);
  L.active.assign((size_t)nx * ny, 0);
  L.row.assign((size_t)nx, 0.0);
  for (int c = 0; c < 2; ++c) {
    L.colour_mask[c].assign((size_t)nx, 0.0);
    for (int i = c; i < nx; i += 2) L.colour_mask[c][i] = 1.0;
  }
}

// Face weights (unpadded face arrays) to per-cell coefficients; a coefficient towards an inactive
// neighbour stays in the diagonal (Dirichlet p = 0 there) but is dropped from the off-diagonals.
void level_from_faces(PoissonLevel& L, const std::vector<double>& wu, const std::vector<double>& wv) {
  const int nx = L.nx, ny = L.ny;
  auto U = [&](int i, int j) { return wu[(size_t)j * (nx + 1) + i]; };
  auto V = [&](int i, int j) { return wv[(size_t)j * nx + i]; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const size_t c = (size_t)j * nx + i;
      const double d = U(i, j) + U(i + 1, j) + V(i, j) + V(i, j + 1);
      if (d <= 1e-12) L.active[c] = 0;
    }
  auto act = [&](int i, int j) { return i >= 0 && j >= 0 && i < nx && j < ny && L.active[(size_t)j * nx + i]; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const size_t k = pad(L, i, j);
      const bool a = L.active[(size_t)j * nx + i];
      L.diag[k] = U(i, j) + U(i + 1, j) + V(i, j) + V(i, j + 1);
      L.inv_diag[k] = a ? 1.0 / L.diag[k] : 0.0;
      L.diag_active[k] = a ? L.diag[k] : 0.0;
      L.ce[k] = a && act(i + 1, j) ? U(i + 1, j) : 0.0;
      L.cn[k] = a && act(i, j + 1) ? V(i, j + 1) : 0.0;
    }
}

// r = b - L x in one pass (the V-cycle's residual before restriction).
SWIMKIT_SIMD_CLONES
void level_residual(PoissonLevel& L) {
  const double* x = L.x.data();
  const double *b = L.b.data(), *ce = L.ce.data(), *cn = L.cn.data();
  const double* dg = L.diag_active.data();
  double* r = L.r.data();
  const int st = L.stride;
  for (int j = 0; j < L.ny; ++j) {
    const size_t row = (size_t)(j + 1) * st + 1;
    for (size_t k = row; k < row + L.nx; ++k)
      r[k] = b[k] - (dg[k] * x[k] - (ce[k - 1] * x[k - 1] + ce[k] * x[k + 1] + cn[k - st] * x[k - st] + cn[k] * x[k + st]));
  }
}

// One colour of a red-black Gauss-Seidel sweep (cells with (i + j) % 2 == parity). Each row is
// computed for every cell into a scratch row and then only the colour's cells are kept: the
// neighbours all have the other colour, so this is the same update, but in contiguous loops that
// vectorise (a stride-2 store does not).
SWIMKIT_SIMD_CLONES
void level_half_sweep(PoissonLevel& L, int parity) {
  double* x = L.x.data();
  const double *b = L.b.data(), *id = L.inv_diag.data();
  const double *ce = L.ce.data(), *cn = L.cn.data();
  const int st = L.stride, nx = L.nx;
  double* t = L.row.data();
  for (int j = 0; j < L.ny; ++j) {
    const size_t row = (size_t)(j + 1) * st + 1;
    for (int i = 0; i < nx; ++i) {
      const size_t k = row + i;
      t[i] = (b[k] + (ce[k - 1] * x[k - 1] + ce[k] * x[k + 1] + cn[k - st] * x[k - st] + cn[k] * x[k + st])) * id[k];
    }
    const double* keep = L.colour_mask[(j + parity) & 1].data();
    double* xr = x + row;
    for (int i = 0; i < nx; ++i) xr[i] = keep[i] != 0.0 ? t[i] : xr[i];
  }
}

// One red-black Gauss-Seidel sweep; `first` picks the colour that goes first (reversing it on the
// way up keeps the V-cycle symmetric, which CG needs of a preconditioner).
void level_smooth(PoissonLevel& L, int first) {
  level_half_sweep(L, first);
  level_half_sweep(L, first ^ 1);
}

// The same sweep started from x = 0: the first colour sees only zero neighbours, so it is
// x = b / diag; writing that to every cell is harmless (the second colour overwrites its own cells
// from first-colour values only) and replaces clearing x.
void level_smooth_from_zero(PoissonLevel& L, int first) {
  double* x = L.x.data();
  const double *b = L.b.data(), *id = L.inv_diag.data();
  for (size_t k = 0; k < L.x.size(); ++k) x[k] = b[k] * id[k];
  level_half_sweep(L, first ^ 1);
}

// Restriction sums the four children of each coarse cell (the coarse operator has the same
// dimensionless scaling); inactive coarse cells get 0.
SWIMKIT_SIMD_CLONES
void restrict_row(const double* r0, const double* r1, const double* coarse_inv_diag, double* coarse_b, int cnx) {
  for (int I = 0; I < cnx; ++I) {
    const double sum = r0[2 * I] + r0[2 * I + 1] + r1[2 * I] + r1[2 * I + 1];
    coarse_b[I] = coarse_inv_diag[I] != 0.0 ? sum : 0.0;
  }
}

// Piecewise-constant prolongation, added to every fine cell: an inactive fine cell has zero
// coefficients to its neighbours and the post-smoothing sweep resets it to 0, so it needs no mask
// (the mask and the i / 2 index kept this loop scalar).
SWIMKIT_SIMD_CLONES
void prolong_row(const double* coarse_x, double* fine_x, int cnx) {
  for (int I = 0; I < cnx; ++I) {
    const double c = coarse_x[I];
    fine_x[2 * I] += c;
    fine_x[2 * I + 1] += c;
  }
}

// Symmetric sweep pairs on the coarsest level (after the first pair from zero). It is not solved
// exactly: 2 pairs took fewer MGPCG iterations than 10 (12.6 vs 12.95 at 80², 11.1 vs 11.2 at 40²,
// 13.7 vs 13.7 at 160²) and cost less.
constexpr int kCoarsestSweepPairs = 2;

void vcycle(std::vector<PoissonLevel>& levels, size_t l) {
  PoissonLevel& L = levels[l];
  if (l + 1 == levels.size()) {
    level_smooth_from_zero(L, 0);
    level_smooth(L, 1);
    for (int it = 1; it < kCoarsestSweepPairs; ++it) { level_smooth(L, 0); level_smooth(L, 1); }
    return;
  }
  level_smooth_from_zero(L, 0);
  level_residual(L);
  PoissonLevel& C = levels[l + 1];
  const int fs = L.stride;
  for (int J = 0; J < C.ny; ++J) {
    const double* r0 = L.r.data() + (size_t)(2 * J + 1) * fs + 1;
    const size_t crow = (size_t)(J + 1) * C.stride + 1;
    restrict_row(r0, r0 + fs, C.inv_diag.data() + crow, C.b.data() + crow, C.nx);
  }
  vcycle(levels, l + 1);
  for (int j = 0; j < L.ny; ++j)
    prolong_row(C.x.data() + (size_t)(j / 2 + 1) * C.stride + 1, L.x.data() + (size_t)(j + 1) * fs + 1, C.nx);
  level_smooth(L, 1);
}

// ------------------------------------------------------------------ the finest level, colour-split
inline size_t split_index(const SplitLevel& F, int pi, int pj) {
  return (size_t)((pi + pj) & 1) * F.block + (size_t)pj * F.half + (size_t)(pi >> 1);
}

void split_alloc(SplitLevel& F, int nx, int ny) {
  F.nx = nx;
  F.ny = ny;
  F.half = (nx + 3) / 2;
  F.block = (size_t)F.half * (ny + 2);
  for (auto* v : {&F.cw, &F.ce, &F.cs, &F.cn, &F.diag_active, &F.inv_diag, &F.x, &F.b, &F.r}) v->assign(2 * F.block, 0.0);
}

// Level 0 straight from the face weights: the active mask and the diagonal that the coarse levels
// are built from (natural order), and the operator in colour-split order. The ring (and, for odd nx,
// one unused slot per row) keeps zero weights and 1/diag = 0, so the row kernels below run over
// whole rows. Same arithmetic as level_from_faces.
void split_from_faces(SplitLevel& F, PoissonLevel& L0, const std::vector<double>& wu, const std::vector<double>& wv) {
  const int nx = L0.nx, ny = L0.ny;
  uint8_t* act = L0.active.data();
  for (int j = 0; j < ny; ++j) {
    const double* u = wu.data() + (size_t)j * (nx + 1);
    const double* v0 = wv.data() + (size_t)j * nx;
    const double* v1 = v0 + nx;
    double* dg = L0.diag.data() + (size_t)(j + 1) * L0.stride + 1;
    for (int i = 0; i < nx; ++i) {
      dg[i] = u[i] + u[i + 1] + v0[i] + v1[i];
      if (dg[i] <= 1e-12) act[(size_t)j * nx + i] = 0;
    }
  }
  for (int j = 0; j < ny; ++j) {
    const double* u = wu.data() + (size_t)j * (nx + 1);
    const double* v0 = wv.data() + (size_t)j * nx;
    const double* v1 = v0 + nx;
    const double* dg = L0.diag.data() + (size_t)(j + 1) * L0.stride + 1;
    const uint8_t* a = act + (size_t)j * nx;
    for (int i = 0; i < nx; ++i) {
      const size_t k = split_index(F, i + 1, j + 1);
      const bool on = a[i] != 0;
      F.inv_diag[k] = on ? 1.0 / dg[i] : 0.0;
      F.diag_active[k] = on ? dg[i] : 0.0;
      F.cw[k] = on && i > 0 && a[i - 1] ? u[i] : 0.0;
      F.ce[k] = on && i + 1 < nx && a[i + 1] ? u[i + 1] : 0.0;
      F.cs[k] = on && j > 0 && a[i - nx] ? v0[i] : 0.0;
      F.cn[k] = on && j + 1 < ny && a[i + nx] ? v1[i] : 0.0;
    }
  }
}

// Pointers to one padded row of colour c and to its four neighbours (other colour): the row's
// cell m is padded column 2m + s, s = (c + pj) % 2, so its west and east neighbours are the other
// colour's cells m + s - 1 and m + s in the same row, north and south its cells m in the rows
// above and below. The neighbour sum keeps the natural kernels' order (west, east, south, north).
struct SplitRow {
  size_t own;                 // first cell of the row, colour c
  size_t west, south, north;  // first west / south / north neighbour (east = west + 1)
};

inline SplitRow split_row(const SplitLevel& F, int c, int pj) {
  const size_t h = (size_t)F.half, other = (size_t)(c ^ 1) * F.block;
  const size_t s = (size_t)((c + pj) & 1);
  SplitRow r;
  r.own = (size_t)c * F.block + (size_t)pj * h;
  r.west = other + (size_t)pj * h + s - 1;  // may be the last cell of the row below: its weight is 0
  r.south = other + (size_t)(pj - 1) * h;
  r.north = other + (size_t)(pj + 1) * h;
  return r;
}

SWIMKIT_SIMD_CLONES
void sweep_row(double* __restrict x, const double* __restrict xw, const double* __restrict xs,
               const double* __restrict xn, const double* __restrict b, const double* __restrict cw,
               const double* __restrict ce, const double* __restrict cs, const double* __restrict cn,
               const double* __restrict id, int n) {
  for (int m = 0; m < n; ++m)
    x[m] = (b[m] + (cw[m] * xw[m] + ce[m] * xw[m + 1] + cs[m] * xs[m] + cn[m] * xn[m])) * id[m];
}

// y = b - A x (with b = null: y = A x) on one row.
SWIMKIT_SIMD_CLONES
void apply_row(double* __restrict y, const double* __restrict x, const double* __restrict xw,
               const double* __restrict xs, const double* __restrict xn, const double* __restrict b,
               const double* __restrict cw, const double* __restrict ce, const double* __restrict cs,
               const double* __restrict cn, const double* __restrict dg, int n) {
  if (b) {
    for (int m = 0; m < n; ++m)
      y[m] = b[m] - (dg[m] * x[m] - (cw[m] * xw[m] + ce[m] * xw[m + 1] + cs[m] * xs[m] + cn[m] * xn[m]));
  } else {
    for (int m = 0; m < n; ++m)
      y[m] = dg[m] * x[m] - (cw[m] * xw[m] + ce[m] * xw[m + 1] + cs[m] * xs[m] + cn[m] * xn[m]);
  }
}

// The neighbour sum alone: the residual of colour 0 right after the pre-smoothing from zero (see
// fine_vcycle).
SWIMKIT_SIMD_CLONES
void neighbour_sum_row(double* __restrict y, const double* __restrict xw, const double* __restrict xs,
                       const double* __restrict xn, const double* __restrict cw, const double* __restrict ce,
                       const double* __restrict cs, const double* __restrict cn, int n) {
  for (int m = 0; m < n; ++m) y[m] = cw[m] * xw[m] + ce[m] * xw[m + 1] + cs[m] * xs[m] + cn[m] * xn[m];
}

// One colour of a red-black Gauss-Seidel sweep, every cell of that colour (ring cells have b, the
// weights and 1/diag at 0, so they stay 0).
void split_half_sweep(SplitLevel& F, int c) {
  double* x = F.x.data();
  for (int pj = 1; pj <= F.ny; ++pj) {
    const SplitRow r = split_row(F, c, pj);
    sweep_row(x + r.own, x + r.west, x + r.south, x + r.north, F.b.data() + r.own, F.cw.data() + r.own,
              F.ce.data() + r.own, F.cs.data() + r.own, F.cn.data() + r.own, F.inv_diag.data() + r.own, F.half);
  }
}

// y = A x (b = null) or y = b - A x over both colours.
void split_apply(const SplitLevel& F, const double* x, const double* b, double* y) {
  for (int c = 0; c < 2; ++c)
    for (int pj = 1; pj <= F.ny; ++pj) {
      const SplitRow r = split_row(F, c, pj);
      apply_row(y + r.own, x + r.own, x + r.west, x + r.south, x + r.north, b ? b + r.own : nullptr,
                F.cw.data() + r.own, F.ce.data() + r.own, F.cs.data() + r.own, F.cn.data() + r.own,
                F.diag_active.data() + r.own, F.half);
    }
}

// Restriction from the split fine residual: coarse cell I of row J sums its four children, fine
// padded cells (2I+1..2I+2, 2J+1..2J+2); the two of colour 0 are cell I of colour 0 in padded row
// 2J+1 and cell I+1 in row 2J+2 (the colour-1 ones have zero residual).
SWIMKIT_SIMD_CLONES
void restrict_split_row(const double* __restrict a, const double* __restrict d, const double* __restrict coarse_inv_diag,
                        double* __restrict coarse_b, int cnx) {
  for (int I = 0; I < cnx; ++I) {
    const double sum = a[I] + d[I];
    coarse_b[I] = coarse_inv_diag[I] != 0.0 ? sum : 0.0;
  }
}

// Piecewise-constant prolongation onto one split row: fine cell m (padded column 2m + s) lies in
// coarse padded column m + s; the ring's coarse values are 0. Added to every cell, as prolong_row.
SWIMKIT_SIMD_CLONES
void prolong_split_row(const double* __restrict coarse_x, double* __restrict fine_x, int n) {
  for (int m = 0; m < n; ++m) fine_x[m] += coarse_x[m];
}

void fine_vcycle(PressureSolver& s) {
  SplitLevel& F = s.fine;
  // Pre-smoothing from x = 0: colour 0 is x = b / diag, then colour 1 sees only colour-0 values.
  {
    double* x = F.x.data();
    const double *b = F.b.data(), *id = F.inv_diag.data();
    for (size_t k = 0; k < F.block; ++k) x[k] = b[k] * id[k];
  }
  split_half_sweep(F, 1);
  if (s.levels.size() == 1) {  // level 0 is also the coarsest: same sweeps as vcycle's coarsest
    split_half_sweep(F, 1);
    split_half_sweep(F, 0);
    for (int it = 1; it < kCoarsestSweepPairs; ++it) {
      split_half_sweep(F, 0);
      split_half_sweep(F, 1);
      split_half_sweep(F, 1);
      split_half_sweep(F, 0);
    }
    return;
  }
  // Residual after that sweep, in exact arithmetic: 0 on colour 1 (just relaxed) and on colour 0
  // b - diag (b / diag) + neighbours = the neighbour sum; so only colour 0 is computed and the
  // restriction adds its two colour-0 children.
  double* x = F.x.data();
  double* R = F.r.data();
  for (int pj = 1; pj <= F.ny; ++pj) {
    const SplitRow r = split_row(F, 0, pj);
    neighbour_sum_row(R + r.own, x + r.west, x + r.south, x + r.north, F.cw.data() + r.own, F.ce.data() + r.own,
                      F.cs.data() + r.own, F.cn.data() + r.own, F.half);
  }
  PoissonLevel& C = s.levels[1];
  const size_t h = (size_t)F.half;
  for (int J = 0; J < C.ny; ++J) {
    const size_t row0 = (size_t)(2 * J + 1) * h, row1 = row0 + h;
    const size_t crow = (size_t)(J + 1) * C.stride + 1;
    restrict_split_row(R + row0, R + row1 + 1, C.inv_diag.data() + crow, C.b.data() + crow, C.nx);
  }
  vcycle(s.levels, 1);
  for (int pj = 1; pj <= F.ny; ++pj) {
    const double* cx = C.x.data() + (size_t)((pj - 1) / 2 + 1) * C.stride;
    for (int c = 0; c < 2; ++c)
      prolong_split_row(cx + ((c + pj) & 1), F.x.data() + (size_t)c * F.block + (size_t)pj * h, F.half);
  }
  split_half_sweep(F, 1);
  split_half_sweep(F, 0);
}

// Reductions keep four partial sums (in a fixed order, so results stay deterministic): one running
// sum is a chain of dependent adds that runs at the adder's latency, not its throughput.
SWIMKIT_SIMD_CLONES
double dot(const double* a, const double* b, size_t n) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += a[i] * b[i];
    s1 += a[i + 1] * b[i + 1];
    s2 += a[i + 2] * b[i + 2];
    s3 += a[i + 3] * b[i + 3];
  }
  for (; i < n; ++i) s0 += a[i] * b[i];
  return (s0 + s1) + (s2 + s3);
}

inline double dot(const std::vector<double>& a, const std::vector<double>& b) { return dot(a.data(), b.data(), a.size()); }

// x += alpha d, r -= alpha q; returns |r|^2.
SWIMKIT_SIMD_CLONES
double cg_update(double* x, double* r, const double* d, const double* q, double alpha, size_t n) {
  for (size_t k = 0; k < n; ++k) {
    x[k] += alpha * d[k];
    r[k] -= alpha * q[k];
  }
  return dot(r, r, n);
}

// d = z + beta d.
SWIMKIT_SIMD_CLONES
void cg_direction(double* d, const double* z, double beta, size_t n) {
  for (size_t k = 0; k < n; ++k) d[k] = z[k] + beta * d[k];
}

void apply_full(PressureSolver& s, const std::vector<double>& x, std::vector<double>& y, LowRankCoupling* k) {
  split_apply(s.fine, x.data(), nullptr, y.data());
  if (!k || k->cells.empty()) return;
  const int nd = (int)k->rows.cols();
  k->tmp_a.setZero(nd);
  for (size_t r = 0; r < s.padded_cells.size(); ++r) k->tmp_a += k->rows.row(r).transpose() * x[s.padded_cells[r]];
  k->tmp_b.noalias() = k->S * k->tmp_a;
  for (size_t r = 0; r < s.padded_cells.size(); ++r) y[s.padded_cells[r]] += k->rows.row(r).dot(k->tmp_b);
}

}  // namespace

void pressure_setup(PressureSolver& s, int nx, int ny, const std::vector<double>& wu, const std::vector<double>& wv,
                    const std::vector<uint8_t>& active) {
  if (s.levels.empty() || s.levels[0].nx != nx || s.levels[0].ny != ny) {
    s.levels.clear();
    int lx = nx, ly = ny;
    while (true) {
      s.levels.emplace_back();
      level_alloc(s.levels.back(), lx, ly);
      if (lx % 2 || ly % 2 || lx < 8 || ly < 8) break;
      lx /= 2;
      ly /= 2;
    }
    split_alloc(s.fine, nx, ny);
    s.p.assign((size_t)nx * ny, 0.0);
    for (auto* v : {&s.xp, &s.bp, &s.r, &s.z, &s.d, &s.q}) v->assign(2 * s.fine.block, 0.0);
  }
  PoissonLevel& L0 = s.levels[0];
  L0.active = active;
  split_from_faces(s.fine, L0, wu, wv);
  std::vector<double> fu = wu, fv = wv, cu, cv;
  for (size_t l = 1; l < s.levels.size(); ++l) {
    const PoissonLevel& F = s.levels[l - 1];
    PoissonLevel& C = s.levels[l];
    // Coarse face weight: mean of the two fine faces it covers.
    cu.assign((size_t)(C.nx + 1) * C.ny, 0.0);
    cv.assign((size_t)C.nx * (C.ny + 1), 0.0);
    for (int J = 0; J < C.ny; ++J)
      for (int I = 0; I <= C.nx; ++I)
        cu[(size_t)J * (C.nx + 1) + I] = 0.5 * (fu[(size_t)(2 * J) * (F.nx + 1) + 2 * I] + fu[(size_t)(2 * J + 1) * (F.nx + 1) + 2 * I]);
    for (int J = 0; J <= C.ny; ++J)
      for (int I = 0; I < C.nx; ++I)
        cv[(size_t)J * C.nx + I] = 0.5 * (fv[(size_t)(2 * J) * F.nx + 2 * I] + fv[(size_t)(2 * J) * F.nx + 2 * I + 1]);
    for (int J = 0; J < C.ny; ++J)
      for (int I = 0; I < C.nx; ++I) {
        bool any_active = false, any_pinned = false;
        for (int dj = 0; dj < 2; ++dj)
          for (int di = 0; di < 2; ++di) {
            const int fi = 2 * I + di, fj = 2 * J + dj;
            const bool a = F.active[(size_t)fj * F.nx + fi];
            any_active |= a;
            any_pinned |= (!a && F.diag[pad(F, fi, fj)] > 1e-12);  // a Dirichlet cell with water faces
          }
        C.active[(size_t)J * C.nx + I] = (any_active && !any_pinned) ? 1 : 0;
      }
    level_from_faces(C, cu, cv);
    fu.swap(cu);
    fv.swap(cv);
  }
  for (size_t c = 0; c < s.p.size(); ++c)
    if (!L0.active[c]) s.p[c] = 0.0;
}

int pressure_solve(PressureSolver& s, const std::vector<double>& b_unpadded, LowRankCoupling* coupling, double tol, int max_iters) {
  SplitLevel& F = s.fine;
  const int nx = F.nx, ny = F.ny;
  std::vector<double>& x = s.xp;
  std::vector<double>& bp = s.bp;
  std::fill(x.begin(), x.end(), 0.0);
  std::fill(bp.begin(), bp.end(), 0.0);
  double bnorm = 0.0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const size_t c = (size_t)j * nx + i, k = split_index(F, i + 1, j + 1);
      if (F.inv_diag[k] == 0.0) continue;
      bp[k] = b_unpadded[c];
      x[k] = s.p[c];
      bnorm += bp[k] * bp[k];
    }
  bnorm = std::sqrt(bnorm);
  s.padded_cells.clear();
  if (coupling)
    for (int c : coupling->cells) s.padded_cells.push_back((int)split_index(F, c % nx + 1, c / nx + 1));
  int it = 0;
  double rnorm = 0.0;
  const size_t n = x.size();
  double *xv = x.data(), *r = s.r.data(), *d = s.d.data(), *q = s.q.data();
  if (bnorm > 0.0) {
    apply_full(s, x, s.q, coupling);
    for (size_t k = 0; k < n; ++k) r[k] = bp[k] - q[k];
    rnorm = std::sqrt(dot(s.r, s.r));
    // z = V-cycle(r). The level-0 buffers are swapped in rather than copied.
    auto precondition = [&]() {
      F.b.swap(s.r);
      fine_vcycle(s);
      F.b.swap(s.r);
      F.x.swap(s.z);
      r = s.r.data();
    };
    if (rnorm > tol * bnorm) {
      precondition();
      s.d = s.z;
      d = s.d.data();
      double rz = dot(s.r, s.z);
      for (it = 1; it <= max_iters; ++it) {
        apply_full(s, s.d, s.q, coupling);
        q = s.q.data();
        const double dq = dot(s.d, s.q);
        if (!(dq > 0.0)) break;  // breakdown (not expected for SPD A): keep the best iterate
        const double alpha = rz / dq;
        rnorm = std::sqrt(cg_update(xv, r, d, q, alpha, n));
        if (rnorm <= tol * bnorm) break;
        precondition();
        const double rz_new = dot(s.r, s.z);
        const double beta = rz_new / rz;
        rz = rz_new;
        cg_direction(d, s.z.data(), beta, n);
      }
      it = std::min(it, max_iters);
    }
  } else {
    std::fill(x.begin(), x.end(), 0.0);
  }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) s.p[(size_t)j * nx + i] = x[split_index(F, i + 1, j + 1)];
  s.last_iterations = it;
  s.last_residual = bnorm > 0.0 ? rnorm / bnorm : 0.0;
  return it;
}

}  // namespace swimkit
