// Pressure projection: A p = b with A = L + C S C^T, where L is the fluid-fraction weighted Laplacian
// (dimensionless, 5-point) and C S C^T the rank-ndof body coupling term. A is SPD, so we run CG
// preconditioned by a geometric multigrid V-cycle on L alone (McAdams et al. 2010), warm-started.
//
// Internally every level is stored with a one-cell ring of zeros around it, and inactive cells have
// zero coefficients, so the smoother and the operator run without a single branch or bounds check.
#pragma once
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace swimkit {

struct PoissonLevel {
  int nx = 0, ny = 0;
  int stride = 0;                    // nx + 2
  // Coefficient to the east and north neighbour, per padded cell; the operator is symmetric, so the
  // west and south ones are ce[k - 1] and cn[k - stride] (zero across an inactive cell or the ring).
  std::vector<double> ce, cn;
  std::vector<double> diag, diag_active, inv_diag;  // the last two are 0 where the cell is inactive (p = 0)
  std::vector<uint8_t> active;         // unpadded, nx * ny
  std::vector<double> x, b, r;         // padded
  std::vector<double> row;             // smoother scratch, nx
  std::vector<double> colour_mask[2];  // 1 on cells i = c, c + 2, ... of a row (even rows start with colour 0)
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
  std::vector<double> xp, bp, r, z, d, q;  // padded CG vectors
  std::vector<int> padded_cells;        // low-rank cells in padded indexing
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
