#include "pressure_solver.h"

#include <algorithm>
#include <cmath>

namespace swimkit {

namespace {

inline size_t uidx(const PoissonLevel& L, int i, int j) { return (size_t)j * (L.nx + 1) + i; }
inline size_t vidx(const PoissonLevel& L, int i, int j) { return (size_t)j * L.nx + i; }

void level_finish(PoissonLevel& L) {
  const size_t n = (size_t)L.nx * L.ny;
  L.diag.assign(n, 0.0);
  for (int j = 0; j < L.ny; ++j)
    for (int i = 0; i < L.nx; ++i) {
      const size_t c = (size_t)j * L.nx + i;
      L.diag[c] = L.wu[uidx(L, i, j)] + L.wu[uidx(L, i + 1, j)] + L.wv[vidx(L, i, j)] + L.wv[vidx(L, i, j + 1)];
      if (L.diag[c] <= 1e-12) L.active[c] = 0;  // no fluid face: the cell carries no pressure
    }
  L.x.assign(n, 0.0);
  L.b.assign(n, 0.0);
  L.r.assign(n, 0.0);
}

// Neighbour value with p = 0 outside the domain and in inactive cells (Dirichlet).
inline double nb(const PoissonLevel& L, const std::vector<double>& x, int i, int j) {
  if (i < 0 || j < 0 || i >= L.nx || j >= L.ny) return 0.0;
  const size_t c = (size_t)j * L.nx + i;
  return L.active[c] ? x[c] : 0.0;
}

inline double offdiag_sum(const PoissonLevel& L, const std::vector<double>& x, int i, int j) {
  return L.wu[uidx(L, i, j)] * nb(L, x, i - 1, j) + L.wu[uidx(L, i + 1, j)] * nb(L, x, i + 1, j) +
         L.wv[vidx(L, i, j)] * nb(L, x, i, j - 1) + L.wv[vidx(L, i, j + 1)] * nb(L, x, i, j + 1);
}

void level_apply(const PoissonLevel& L, const std::vector<double>& x, std::vector<double>& y) {
  for (int j = 0; j < L.ny; ++j)
    for (int i = 0; i < L.nx; ++i) {
      const size_t c = (size_t)j * L.nx + i;
      y[c] = L.active[c] ? L.diag[c] * x[c] - offdiag_sum(L, x, i, j) : 0.0;
    }
}

// One red-black Gauss-Seidel sweep; `first` picks which colour goes first (the reverse order on the
// way up keeps the V-cycle symmetric, which CG needs of a preconditioner).
void level_smooth(PoissonLevel& L, int first) {
  for (int colour = 0; colour < 2; ++colour) {
    const int parity = (first + colour) & 1;
    for (int j = 0; j < L.ny; ++j)
      for (int i = ((j + parity) & 1); i < L.nx; i += 2) {
        const size_t c = (size_t)j * L.nx + i;
        if (!L.active[c]) continue;
        L.x[c] = (L.b[c] + offdiag_sum(L, L.x, i, j)) / L.diag[c];
      }
  }
}

void vcycle(std::vector<PoissonLevel>& levels, size_t l) {
  PoissonLevel& L = levels[l];
  std::fill(L.x.begin(), L.x.end(), 0.0);
  if (l + 1 == levels.size()) {
    for (int it = 0; it < 20; ++it) { level_smooth(L, 0); level_smooth(L, 1); }
    return;
  }
  level_smooth(L, 0);
  level_smooth(L, 0);
  level_apply(L, L.x, L.r);
  for (size_t c = 0; c < L.r.size(); ++c) L.r[c] = L.active[c] ? L.b[c] - L.r[c] : 0.0;
  PoissonLevel& C = levels[l + 1];
  // Restriction sums the four children: the coarse operator has the same dimensionless scaling.
  for (int J = 0; J < C.ny; ++J)
    for (int I = 0; I < C.nx; ++I) {
      const size_t cc = (size_t)J * C.nx + I;
      const size_t f = (size_t)(2 * J) * L.nx + 2 * I;
      C.b[cc] = C.active[cc] ? L.r[f] + L.r[f + 1] + L.r[f + L.nx] + L.r[f + L.nx + 1] : 0.0;
    }
  vcycle(levels, l + 1);
  for (int j = 0; j < L.ny; ++j)
    for (int i = 0; i < L.nx; ++i) {
      const size_t c = (size_t)j * L.nx + i;
      if (L.active[c]) L.x[c] += C.x[(size_t)(j / 2) * C.nx + i / 2];
    }
  level_smooth(L, 1);
  level_smooth(L, 1);
}

inline double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

}  // namespace

void pressure_setup(PressureSolver& s, int nx, int ny, const std::vector<double>& wu, const std::vector<double>& wv,
                    const std::vector<uint8_t>& active) {
  if (s.levels.empty() || s.levels[0].nx != nx || s.levels[0].ny != ny) {
    s.levels.clear();
    int lx = nx, ly = ny;
    while (true) {
      PoissonLevel L;
      L.nx = lx;
      L.ny = ly;
      s.levels.push_back(L);
      if (lx % 2 || ly % 2 || lx < 8 || ly < 8) break;
      lx /= 2;
      ly /= 2;
    }
    const size_t n = (size_t)nx * ny;
    s.p.assign(n, 0.0);
    s.r.assign(n, 0.0);
    s.z.assign(n, 0.0);
    s.d.assign(n, 0.0);
    s.q.assign(n, 0.0);
  }
  PoissonLevel& L0 = s.levels[0];
  L0.wu = wu;
  L0.wv = wv;
  L0.active = active;
  level_finish(L0);
  for (size_t l = 1; l < s.levels.size(); ++l) {
    const PoissonLevel& F = s.levels[l - 1];
    PoissonLevel& C = s.levels[l];
    C.wu.assign((size_t)(C.nx + 1) * C.ny, 0.0);
    C.wv.assign((size_t)C.nx * (C.ny + 1), 0.0);
    C.active.assign((size_t)C.nx * C.ny, 0);
    for (int J = 0; J < C.ny; ++J)
      for (int I = 0; I <= C.nx; ++I)
        C.wu[uidx(C, I, J)] = 0.5 * (F.wu[uidx(F, 2 * I, 2 * J)] + F.wu[uidx(F, 2 * I, 2 * J + 1)]);
    for (int J = 0; J <= C.ny; ++J)
      for (int I = 0; I < C.nx; ++I)
        C.wv[vidx(C, I, J)] = 0.5 * (F.wv[vidx(F, 2 * I, 2 * J)] + F.wv[vidx(F, 2 * I + 1, 2 * J)]);
    for (int J = 0; J < C.ny; ++J)
      for (int I = 0; I < C.nx; ++I) {
        bool any_active = false, any_pinned = false;
        for (int dj = 0; dj < 2; ++dj)
          for (int di = 0; di < 2; ++di) {
            const size_t f = (size_t)(2 * J + dj) * F.nx + 2 * I + di;
            any_active |= F.active[f] != 0;
            any_pinned |= (!F.active[f] && F.diag[f] > 1e-12);  // a Dirichlet cell with fluid faces
          }
        C.active[(size_t)J * C.nx + I] = (any_active && !any_pinned) ? 1 : 0;
      }
    level_finish(C);
  }
  for (size_t c = 0; c < s.p.size(); ++c)
    if (!L0.active[c]) s.p[c] = 0.0;
}

void pressure_apply(const PressureSolver& s, const std::vector<double>& x, std::vector<double>& y, LowRankCoupling* k) {
  level_apply(s.levels[0], x, y);
  if (!k || k->cells.empty()) return;
  const int nd = (int)k->rows.cols();
  k->tmp_a.setZero(nd);
  for (size_t r = 0; r < k->cells.size(); ++r) k->tmp_a += k->rows.row(r).transpose() * x[k->cells[r]];
  k->tmp_b.noalias() = k->S * k->tmp_a;
  for (size_t r = 0; r < k->cells.size(); ++r) y[k->cells[r]] += k->rows.row(r).dot(k->tmp_b);
}

int pressure_solve(PressureSolver& s, const std::vector<double>& b, LowRankCoupling* coupling, double tol, int max_iters) {
  PoissonLevel& L0 = s.levels[0];
  const size_t n = s.p.size();
  std::vector<double>& p = s.p;
  double bnorm = 0.0;
  for (size_t c = 0; c < n; ++c)
    if (L0.active[c]) bnorm += b[c] * b[c];
  bnorm = std::sqrt(bnorm);
  if (bnorm == 0.0) {
    std::fill(p.begin(), p.end(), 0.0);
    s.last_iterations = 0;
    s.last_residual = 0.0;
    return 0;
  }
  pressure_apply(s, p, s.q, coupling);
  for (size_t c = 0; c < n; ++c) s.r[c] = L0.active[c] ? b[c] - s.q[c] : 0.0;
  auto precondition = [&]() {
    L0.b = s.r;
    vcycle(s.levels, 0);
    s.z = L0.x;
  };
  double rnorm = std::sqrt(dot(s.r, s.r));
  int it = 0;
  if (rnorm > tol * bnorm) {
    precondition();
    s.d = s.z;
    double rz = dot(s.r, s.z);
    for (it = 1; it <= max_iters; ++it) {
      pressure_apply(s, s.d, s.q, coupling);
      const double dq = dot(s.d, s.q);
      if (!(dq > 0.0)) break;  // breakdown (should not happen for SPD A); keep the best iterate
      const double alpha = rz / dq;
      for (size_t c = 0; c < n; ++c) {
        p[c] += alpha * s.d[c];
        s.r[c] -= alpha * s.q[c];
      }
      rnorm = std::sqrt(dot(s.r, s.r));
      if (rnorm <= tol * bnorm) break;
      precondition();
      const double rz_new = dot(s.r, s.z);
      const double beta = rz_new / rz;
      rz = rz_new;
      for (size_t c = 0; c < n; ++c) s.d[c] = s.z[c] + beta * s.d[c];
    }
    it = std::min(it, max_iters);
  }
  s.last_iterations = it;
  s.last_residual = rnorm / bnorm;
  return it;
}

}  // namespace swimkit
