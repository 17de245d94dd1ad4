// Pressure projection: A p = b with A = L + C S C^T, where L is the fluid-fraction weighted Laplacian
// (dimensionless, 5-point) and C S C^T the rank-ndof body coupling term. A is SPD, so we run CG
// preconditioned by a geometric multigrid V-cycle on L alone (McAdams et al. 2010), warm-started.
//
// Every level is stored with a one-cell ring of zeros around it, and inactive cells have zero
// coefficients, so the smoother and the operator run without a single branch or bounds check.
//
// Cells are stored by colour: all red cells of the padded grid, then all black ones, each colour row
// by row (cell (pi, pj) of the padded grid, colour c = (pi + pj) % 2, sits at
// c * block + pj * half + pi / 2). A red-black half sweep then reads and writes contiguous memory and
// computes only its own colour; in natural order it had to compute whole rows and keep half (or use
// stride-2 stores that do not vectorise). A cell's four neighbours all have the other colour: west
// and east in the same row at pi / 2 - 1 and pi / 2 (even pi) or pi / 2 and pi / 2 + 1 (odd pi), south
// and north at pi / 2 in the rows below and above. The CG vectors use the finest level's layout.
#pragma once
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace swimkit {

struct PoissonLevel {
  int nx = 0, ny = 0;
  int half = 0;      // cells per colour per padded row: ceil((nx + 2) / 2)
  size_t block = 0;  // cells per colour: half * (ny + 2)
  std::vector<double> cw, ce, cs, cn;         // weight of each neighbour (0 across inactive cells / the ring)
  std::vector<double> diag_active, inv_diag;  // 0 where the cell is inactive (p = 0 there)
  std::vector<double> x, b, r;
  std::vector<uint8_t> active;  // natural order, nx * ny
  std::vector<double> diag;     // natural order, nx * ny, also where inactive (the next level's test)
};

// Rows of C for the cells the body touches (cells x ndof) and S = rho dx^2 Mtilde^{-1}.
struct LowRankCoupling {
  std::vector<int> cells;  // unpadded cell indices
  Eigen::MatrixXd rows;
  Eigen::MatrixXd S;
  Eigen::VectorXd tmp_a, tmp_b;
};

struct PressureSolver {
  std::vector<PoissonLevel> levels;
  std::vector<double> p;                // unpadded solution, kept between steps as the warm start
  std::vector<double> xp, bp, r, z, d, q;  // CG vectors, levels[0]'s layout
  std::vector<int> coupled_cells;       // the low-rank cells, indexed in that layout
  int last_iterations = 0;
  double last_residual = 0.0;
};

// Builds the multigrid hierarchy from level-0 face weights ((nx+1) x ny and nx x (ny+1)) and the
// active mask (nx x ny). Cells without a water face become inactive.
void pressure_setup(PressureSolver& s, int nx, int ny, const std::vector<double>& wu, const std::vector<double>& wv,
                    const std::vector<uint8_t>& active);

// Solves to relative residual tol (2-norm); returns iterations. s.p holds the result (and the warm start).
int pressure_solve(PressureSolver& s, const std::vector<double>& b, LowRankCoupling* coupling, double tol, int max_iters);

}  // namespace swimkit
