#include "pressure_solver.h"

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
  for (auto* v : {&L.cw, &L.ce, &L.cs, &L.cn, &L.diag, &L.diag_active, &L.inv_diag, &L.x, &L.b, &L.r}) v->assign(n, 0.0);
  L.active.assign((size_t)nx * ny, 0);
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
      L.cw[k] = a && act(i - 1, j) ? U(i, j) : 0.0;
      L.ce[k] = a && act(i + 1, j) ? U(i + 1, j) : 0.0;
      L.cs[k] = a && act(i, j - 1) ? V(i, j) : 0.0;
      L.cn[k] = a && act(i, j + 1) ? V(i, j + 1) : 0.0;
    }
}

inline double neighbours(const PoissonLevel& L, const double* x, size_t k) {
  return L.cw[k] * x[k - 1] + L.ce[k] * x[k + 1] + L.cs[k] * x[k - L.stride] + L.cn[k] * x[k + L.stride];
}

// y = L x. Inactive cells have zero diagonal and coefficients (and x = 0 there), so no branch.
void level_apply(const PoissonLevel& L, const std::vector<double>& xv, std::vector<double>& y) {
  const double* x = xv.data();
  const double *cw = L.cw.data(), *ce = L.ce.data(), *cs = L.cs.data(), *cn = L.cn.data(), *dg = L.diag_active.data();
  const int st = L.stride;
  for (int j = 0; j < L.ny; ++j) {
    const size_t row = (size_t)(j + 1) * st + 1;
    for (size_t k = row; k < row + L.nx; ++k)
      y[k] = dg[k] * x[k] - (cw[k] * x[k - 1] + ce[k] * x[k + 1] + cs[k] * x[k - st] + cn[k] * x[k + st]);
  }
}

// One red-black Gauss-Seidel sweep; `first` picks the colour that goes first (reversing it on the
// way up keeps the V-cycle symmetric, which CG needs of a preconditioner).
void level_smooth(PoissonLevel& L, int first) {
  double* x = L.x.data();
  for (int colour = 0; colour < 2; ++colour) {
    const int parity = (first + colour) & 1;
    for (int j = 0; j < L.ny; ++j) {
      const size_t row = (size_t)(j + 1) * L.stride + 1;
      for (int i = (j + parity) & 1; i < L.nx; i += 2) {
        const size_t k = row + i;
        x[k] = (L.b[k] + neighbours(L, x, k)) * L.inv_diag[k];
      }
    }
  }
}

void vcycle(std::vector<PoissonLevel>& levels, size_t l) {
  PoissonLevel& L = levels[l];
  std::fill(L.x.begin(), L.x.end(), 0.0);
  if (l + 1 == levels.size()) {
    for (int it = 0; it < 10; ++it) { level_smooth(L, 0); level_smooth(L, 1); }
    return;
  }
  level_smooth(L, 0);
  level_apply(L, L.x, L.r);
  for (size_t k = 0; k < L.r.size(); ++k) L.r[k] = L.b[k] - L.r[k];
  PoissonLevel& C = levels[l + 1];
  // Restriction sums the four children: the coarse operator has the same dimensionless scaling.
  for (int J = 0; J < C.ny; ++J)
    for (int I = 0; I < C.nx; ++I) {
      const size_t f = pad(L, 2 * I, 2 * J), cc = pad(C, I, J);
      C.b[cc] = C.inv_diag[cc] != 0.0 ? L.r[f] + L.r[f + 1] + L.r[f + L.stride] + L.r[f + L.stride + 1] : 0.0;
    }
  vcycle(levels, l + 1);
  for (int j = 0; j < L.ny; ++j)
    for (int i = 0; i < L.nx; ++i) {
      const size_t k = pad(L, i, j);
      if (L.inv_diag[k] != 0.0) L.x[k] += C.x[pad(C, i / 2, j / 2)];
    }
  level_smooth(L, 1);
}

inline double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

void apply_full(PressureSolver& s, const std::vector<double>& x, std::vector<double>& y, LowRankCoupling* k) {
  level_apply(s.levels[0], x, y);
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
    const size_t np = (size_t)(nx + 2) * (ny + 2);
    s.p.assign((size_t)nx * ny, 0.0);
    for (auto* v : {&s.xp, &s.bp, &s.r, &s.z, &s.d, &s.q}) v->assign(np, 0.0);
  }
  PoissonLevel& L0 = s.levels[0];
  L0.active = active;
  level_from_faces(L0, wu, wv);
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
  PoissonLevel& L0 = s.levels[0];
  const int nx = L0.nx, ny = L0.ny;
  std::vector<double>& x = s.xp;
  std::vector<double>& bp = s.bp;
  std::fill(x.begin(), x.end(), 0.0);
  std::fill(bp.begin(), bp.end(), 0.0);
  double bnorm = 0.0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const size_t c = (size_t)j * nx + i, k = pad(L0, i, j);
      if (L0.inv_diag[k] == 0.0) continue;
      bp[k] = b_unpadded[c];
      x[k] = s.p[c];
      bnorm += bp[k] * bp[k];
    }
  bnorm = std::sqrt(bnorm);
  s.padded_cells.clear();
  if (coupling)
    for (int c : coupling->cells) s.padded_cells.push_back((int)pad(L0, c % nx, c / nx));
  int it = 0;
  double rnorm = 0.0;
  if (bnorm > 0.0) {
    apply_full(s, x, s.q, coupling);
    for (size_t k = 0; k < x.size(); ++k) s.r[k] = bp[k] - s.q[k];
    rnorm = std::sqrt(dot(s.r, s.r));
    auto precondition = [&]() {
      std::copy(s.r.begin(), s.r.end(), L0.b.begin());
      vcycle(s.levels, 0);
      std::copy(L0.x.begin(), L0.x.end(), s.z.begin());
    };
    if (rnorm > tol * bnorm) {
      precondition();
      s.d = s.z;
      double rz = dot(s.r, s.z);
      for (it = 1; it <= max_iters; ++it) {
        apply_full(s, s.d, s.q, coupling);
        const double dq = dot(s.d, s.q);
        if (!(dq > 0.0)) break;  // breakdown (not expected for SPD A): keep the best iterate
        const double alpha = rz / dq;
        for (size_t k = 0; k < x.size(); ++k) {
          x[k] += alpha * s.d[k];
          s.r[k] -= alpha * s.q[k];
        }
        rnorm = std::sqrt(dot(s.r, s.r));
        if (rnorm <= tol * bnorm) break;
        precondition();
        const double rz_new = dot(s.r, s.z);
        const double beta = rz_new / rz;
        rz = rz_new;
        for (size_t k = 0; k < x.size(); ++k) s.d[k] = s.z[k] + beta * s.d[k];
      }
      it = std::min(it, max_iters);
    }
  } else {
    std::fill(x.begin(), x.end(), 0.0);
  }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) s.p[(size_t)j * nx + i] = x[pad(L0, i, j)];
  s.last_iterations = it;
  s.last_residual = bnorm > 0.0 ? rnorm / bnorm : 0.0;
  return it;
}

}  // namespace swimkit
