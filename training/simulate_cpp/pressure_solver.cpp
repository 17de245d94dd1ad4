#include "pressure_solver.h"

#include "simd.h"

#include <algorithm>
#include <cmath>

namespace swimkit {

namespace {

inline size_t cell_index(const PoissonLevel& L, int pi, int pj) {
  return (size_t)((pi + pj) & 1) * L.block + (size_t)pj * L.half + (size_t)(pi >> 1);
}

void level_alloc(PoissonLevel& L, int nx, int ny) {
  L.nx = nx;
  L.ny = ny;
  L.half = (nx + 3) / 2;
  L.block = (size_t)L.half * (ny + 2);
  for (auto* v : {&L.cw, &L.ce, &L.cs, &L.cn, &L.diag_active, &L.inv_diag, &L.x, &L.b, &L.r}) v->assign(2 * L.block, 0.0);
  L.active.assign((size_t)nx * ny, 0);
  L.diag.assign((size_t)nx * ny, 0.0);
}

// Face weights (natural order: (nx+1) x ny and nx x (ny+1)) to the level's operator. A weight
// towards an inactive neighbour stays in the diagonal (Dirichlet p = 0 there) but is dropped from
// the neighbour weights; cells without a water face become inactive. The ring (and, for odd nx, one
// unused slot per row) keeps zero weights and 1/diag = 0, so the row kernels run over whole rows.
void level_from_faces(PoissonLevel& L, const std::vector<double>& wu, const std::vector<double>& wv) {
  const int nx = L.nx, ny = L.ny;
  uint8_t* act = L.active.data();
  for (int j = 0; j < ny; ++j) {
    const double* u = wu.data() + (size_t)j * (nx + 1);
    const double* v0 = wv.data() + (size_t)j * nx;
    const double* v1 = v0 + nx;
    double* dg = L.diag.data() + (size_t)j * nx;
    for (int i = 0; i < nx; ++i) {
      dg[i] = u[i] + u[i + 1] + v0[i] + v1[i];
      if (dg[i] <= 1e-12) act[(size_t)j * nx + i] = 0;
    }
  }
  for (int j = 0; j < ny; ++j) {
    const double* u = wu.data() + (size_t)j * (nx + 1);
    const double* v0 = wv.data() + (size_t)j * nx;
    const double* v1 = v0 + nx;
    const double* dg = L.diag.data() + (size_t)j * nx;
    const uint8_t* a = act + (size_t)j * nx;
    for (int i = 0; i < nx; ++i) {
      const size_t k = cell_index(L, i + 1, j + 1);
      const bool on = a[i] != 0;
      L.inv_diag[k] = on ? 1.0 / dg[i] : 0.0;
      L.diag_active[k] = on ? dg[i] : 0.0;
      L.cw[k] = on && i > 0 && a[i - 1] ? u[i] : 0.0;
      L.ce[k] = on && i + 1 < nx && a[i + 1] ? u[i + 1] : 0.0;
      L.cs[k] = on && j > 0 && a[i - nx] ? v0[i] : 0.0;
      L.cn[k] = on && j + 1 < ny && a[i + nx] ? v1[i] : 0.0;
    }
  }
}

// Where one padded row of colour c starts and where its neighbours start: the row's cell m is padded
// column 2m + s, s = (c + pj) % 2, so its west and east neighbours are the other colour's cells
// m + s - 1 and m + s in the same row, south and north its cells m in the rows below and above.
struct RowStart {
  size_t own;                 // colour c, cell 0
  size_t west, south, north;  // other colour (east = west + 1)
};

inline RowStart row_start(const PoissonLevel& L, int c, int pj) {
  const size_t h = (size_t)L.half, other = (size_t)(c ^ 1) * L.block;
  const size_t s = (size_t)((c + pj) & 1);
  RowStart r;
  r.own = (size_t)c * L.block + (size_t)pj * h;
  r.west = other + (size_t)pj * h + s - 1;  // may be the last cell of the row below: its weight is 0
  r.south = other + (size_t)(pj - 1) * h;
  r.north = other + (size_t)(pj + 1) * h;
  return r;
}

// What a row pass writes for cell m, with S its neighbour sum: the Gauss-Seidel update
// (b + S) / diag, the operator diag x - S, or S alone.
enum class RowPass { Relax, Apply, NeighbourSum };

// One pass over a padded row of colour c. S has one order everywhere (west, east, south, north), so
// every pass rounds alike. d is 1/diag for Relax and the active diagonal for Apply.
SWIMKIT_SIMD_CLONES
void row_pass(RowPass pass, double* __restrict y, const double* __restrict x, const double* __restrict xw,
              const double* __restrict xs, const double* __restrict xn, const double* __restrict cw,
              const double* __restrict ce, const double* __restrict cs, const double* __restrict cn,
              const double* __restrict b, const double* __restrict d, int n) {
  auto sum = [&](int m) { return cw[m] * xw[m] + ce[m] * xw[m + 1] + cs[m] * xs[m] + cn[m] * xn[m]; };
  switch (pass) {
    case RowPass::Relax:
      for (int m = 0; m < n; ++m) y[m] = (b[m] + sum(m)) * d[m];
      break;
    case RowPass::Apply:
      for (int m = 0; m < n; ++m) y[m] = d[m] * x[m] - sum(m);
      break;
    case RowPass::NeighbourSum:
      for (int m = 0; m < n; ++m) y[m] = sum(m);
      break;
  }
}

// The pass over every row of colour c; x, b, y are level-sized vectors in its layout (y may be x for
// Relax: it writes colour c and reads only the other colour).
void level_pass(const PoissonLevel& L, RowPass pass, int c, const double* x, const double* b, double* y) {
  const double* d = pass == RowPass::Relax ? L.inv_diag.data() : L.diag_active.data();
  for (int pj = 1; pj <= L.ny; ++pj) {
    const RowStart r = row_start(L, c, pj);
    const size_t o = r.own;
    row_pass(pass, y + o, x + o, x + r.west, x + r.south, x + r.north, L.cw.data() + o, L.ce.data() + o,
             L.cs.data() + o, L.cn.data() + o, b ? b + o : nullptr, d + o, L.half);
  }
}

// One colour of a red-black Gauss-Seidel sweep, every cell of that colour (ring cells have b, the
// weights and 1/diag at 0, so they stay 0).
void level_half_sweep(PoissonLevel& L, int c) { level_pass(L, RowPass::Relax, c, L.x.data(), L.b.data(), L.x.data()); }

// A full sweep; `first` picks the colour that goes first (reversing it on the way up keeps the
// V-cycle symmetric, which CG needs of a preconditioner).
void level_smooth(PoissonLevel& L, int first) {
  level_half_sweep(L, first);
  level_half_sweep(L, first ^ 1);
}

// The same sweep started from x = 0: colour 0 sees only zero neighbours, so it is x = b / diag;
// colour 1 then reads colour-0 values only.
void level_smooth_from_zero(PoissonLevel& L) {
  double* x = L.x.data();
  const double *b = L.b.data(), *id = L.inv_diag.data();
  for (size_t k = 0; k < L.block; ++k) x[k] = b[k] * id[k];
  level_half_sweep(L, 1);
}

// y = L x over both colours.
void level_apply(const PoissonLevel& L, const double* x, double* y) {
  for (int c = 0; c < 2; ++c) level_pass(L, RowPass::Apply, c, x, nullptr, y);
}

// Restriction of one coarse padded row PJ: cell PI sums its four fine children (2PI-1 .. 2PI,
// 2PJ-1 .. 2PJ); right after the pre-smoothing from zero only the two of colour 0 have a residual
// (see vcycle): colour-0 cell PI - 1 of fine padded row 2PJ - 1 (`a` points one before that row) and
// cell PI of row 2PJ (`d`). Even PI go to the coarse colour-(PJ % 2) row, odd PI to the other, both
// at PI / 2; ring cells have 1/diag = 0 and get 0.
SWIMKIT_SIMD_CLONES
void restrict_row(const double* __restrict a, const double* __restrict d, const double* __restrict even_inv_diag,
                  double* __restrict even_b, const double* __restrict odd_inv_diag, double* __restrict odd_b, int n) {
  for (int M = 0; M < n; ++M) {
    const double se = a[2 * M] + d[2 * M], so = a[2 * M + 1] + d[2 * M + 1];
    even_b[M] = even_inv_diag[M] != 0.0 ? se : 0.0;
    odd_b[M] = odd_inv_diag[M] != 0.0 ? so : 0.0;
  }
}

// Piecewise-constant prolongation onto one fine row of colour c: fine cell m (padded column 2m + s)
// lies in coarse padded column m + s, whose colour alternates with m: even m read coarse row `even`
// at m / 2, odd m coarse row `odd` at (m - 1) / 2 + s. Added to every cell of the row, ring included
// (the coarse ring is 0): an inactive fine cell has no weight to its neighbours and the
// post-smoothing resets it to 0, so it needs no mask.
SWIMKIT_SIMD_CLONES
void prolong_row(const double* __restrict even, const double* __restrict odd, double* __restrict fine, int n) {
  const int pairs = n / 2;
  for (int q = 0; q < pairs; ++q) {
    fine[2 * q] += even[q];
    fine[2 * q + 1] += odd[q];
  }
  if (n & 1) fine[n - 1] += even[pairs];
}

// Symmetric sweep pairs on the coarsest level (after the first pair from zero). It is not solved
// exactly. Where the hierarchy reaches a few cells (at most 8 per side: 40², 80², 160² end at 5²)
// 2 pairs took fewer MGPCG iterations than 10 (12.6 vs 12.95 at 80², 11.1 vs 11.2 at 40², 13.7 vs
// 13.7 at 160²) and cost less; a large coarsest level (an odd grid such as 41² has only one level)
// needs the 10 (18-24 iterations at 41², 39-46 with 2).
int coarsest_sweep_pairs(const PoissonLevel& L) { return std::max(L.nx, L.ny) <= 8 ? 2 : 10; }

void vcycle(std::vector<PoissonLevel>& levels, size_t l) {
  PoissonLevel& L = levels[l];
  level_smooth_from_zero(L);
  if (l + 1 == levels.size()) {
    level_smooth(L, 1);
    const int pairs = coarsest_sweep_pairs(L);
    for (int it = 1; it < pairs; ++it) { level_smooth(L, 0); level_smooth(L, 1); }
    return;
  }
  // Residual after that sweep, in exact arithmetic: 0 on colour 1 (just relaxed) and on colour 0
  // b - diag (b / diag) + neighbours = the neighbour sum. Only colour 0 is computed.
  double* x = L.x.data();
  double* R = L.r.data();
  level_pass(L, RowPass::NeighbourSum, 0, x, nullptr, R);
  PoissonLevel& C = levels[l + 1];
  const size_t h = (size_t)L.half, ch = (size_t)C.half;
  for (int PJ = 1; PJ <= C.ny; ++PJ) {
    const size_t even = (size_t)(PJ & 1) * C.block + (size_t)PJ * ch, odd = (size_t)((PJ + 1) & 1) * C.block + (size_t)PJ * ch;
    // a[0] is the cell before the row (PI = 0, the ring): read, then masked.
    restrict_row(R + (size_t)(2 * PJ - 1) * h - 1, R + (size_t)(2 * PJ) * h, C.inv_diag.data() + even, C.b.data() + even,
                 C.inv_diag.data() + odd, C.b.data() + odd, C.half);
  }
  vcycle(levels, l + 1);
  // Only colour 0 is corrected: the post-smoothing's first half sweep recomputes every colour-1 cell
  // from its colour-0 neighbours alone, so a correction there would be overwritten unread.
  for (int pj = 1; pj <= L.ny; ++pj) {
    const int PJ = (pj + 1) / 2;
    const int s = pj & 1, ce = (s + PJ) & 1;
    const double* even = C.x.data() + (size_t)ce * C.block + (size_t)PJ * ch;
    const double* odd = C.x.data() + (size_t)(ce ^ 1) * C.block + (size_t)PJ * ch + s;
    prolong_row(even, odd, x + (size_t)pj * h, L.half);
  }
  level_smooth(L, 1);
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
  level_apply(s.levels[0], x.data(), y.data());
  if (!k || k->cells.empty()) return;
  const int nd = (int)k->rows.cols();
  k->tmp_a.setZero(nd);
  for (size_t r = 0; r < s.coupled_cells.size(); ++r) k->tmp_a += k->rows.row(r).transpose() * x[s.coupled_cells[r]];
  k->tmp_b.noalias() = k->S * k->tmp_a;
  for (size_t r = 0; r < s.coupled_cells.size(); ++r) y[s.coupled_cells[r]] += k->rows.row(r).dot(k->tmp_b);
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
    s.p.assign((size_t)nx * ny, 0.0);
    for (auto* v : {&s.xp, &s.bp, &s.r, &s.z, &s.d, &s.q}) v->assign(2 * s.levels[0].block, 0.0);
  }
  PoissonLevel& L0 = s.levels[0];
  L0.active = active;
  level_from_faces(L0, wu, wv);
  // The finer level's face weights: the caller's arrays for level 1, then the last coarse ones
  // (read in place, not copied each sub-step).
  std::vector<double> cu, cv, prev_u, prev_v;
  const std::vector<double>* fu_ptr = &wu;
  const std::vector<double>* fv_ptr = &wv;
  for (size_t l = 1; l < s.levels.size(); ++l) {
    const PoissonLevel& F = s.levels[l - 1];
    PoissonLevel& C = s.levels[l];
    // Coarse face weight: mean of the two fine faces it covers.
    const std::vector<double>& fu = *fu_ptr;
    const std::vector<double>& fv = *fv_ptr;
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
            const size_t f = (size_t)(2 * J + dj) * F.nx + (2 * I + di);
            any_active |= F.active[f] != 0;
            any_pinned |= (!F.active[f] && F.diag[f] > 1e-12);  // a Dirichlet cell with water faces
          }
        C.active[(size_t)J * C.nx + I] = (any_active && !any_pinned) ? 1 : 0;
      }
    level_from_faces(C, cu, cv);
    prev_u.swap(cu);
    prev_v.swap(cv);
    fu_ptr = &prev_u;
    fv_ptr = &prev_v;
  }
  for (size_t c = 0; c < s.p.size(); ++c)
    if (!L0.active[c]) s.p[c] = 0.0;
}

int pressure_solve(PressureSolver& s, const std::vector<double>& b_unpadded, LowRankCoupling* coupling, double tol, int max_iters) {
  PoissonLevel& L0 = s.levels[0];
  const int nx = L0.nx, ny = L0.ny;
  std::vector<double>& x = s.xp;
  std::vector<double>& bp = s.bp;
  std::fill(x.begin(), x.end(), 0.0);
  std::fill(bp.begin(), bp.end(), 0.0);
  double bnorm = 0.0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const size_t c = (size_t)j * nx + i, k = cell_index(L0, i + 1, j + 1);
      if (L0.inv_diag[k] == 0.0) continue;
      bp[k] = b_unpadded[c];
      x[k] = s.p[c];
      bnorm += bp[k] * bp[k];
    }
  bnorm = std::sqrt(bnorm);
  s.coupled_cells.clear();
  if (coupling)
    for (int c : coupling->cells) s.coupled_cells.push_back((int)cell_index(L0, c % nx + 1, c / nx + 1));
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
      L0.b.swap(s.r);
      vcycle(s.levels, 0);
      L0.b.swap(s.r);
      L0.x.swap(s.z);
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
    for (int i = 0; i < nx; ++i) s.p[(size_t)j * nx + i] = x[cell_index(L0, i + 1, j + 1)];
  s.last_iterations = it;
  s.last_residual = bnorm > 0.0 ? rnorm / bnorm : 0.0;
  return it;
}

}  // namespace swimkit
