// Pressure projection: A p = b with A = L + C S C^T, where L is the fluid-fraction weighted Laplacian
// (dimensionless, 5-point) and C S C^T the rank-ndof body coupling term. A is SPD, so we run CG
// preconditioned by a geometric multigrid V-cycle on L alone (McAdams et al. 2010), warm-started.
#pragma once
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace swimkit {

struct PoissonLevel {
  int nx = 0, ny = 0;
  std::vector<double> wu, wv;    // face coefficients: (nx+1) x ny and nx x (ny+1)
  std::vector<uint8_t> active;   // 0: p fixed at 0 (solid interior, pinned cell)
  std::vector<double> diag;
  std::vector<double> x, b, r;
};

// Rows of C for the cells the body touches (cells x ndof) and S = rho dx^2 Mtilde^{-1}.
struct LowRankCoupling {
  std::vector<int> cells;
  Eigen::MatrixXd rows;
  Eigen::MatrixXd S;
  Eigen::VectorXd tmp_a, tmp_b;
};

struct PressureSolver {
  std::vector<PoissonLevel> levels;
  std::vector<double> p;                // solution, kept between steps as the warm start
  std::vector<double> r, z, d, q;
  int last_iterations = 0;
  double last_residual = 0.0;
};

// Builds the multigrid hierarchy from level-0 face weights and the active mask.
void pressure_setup(PressureSolver& s, int nx, int ny, const std::vector<double>& wu, const std::vector<double>& wv,
                    const std::vector<uint8_t>& active);

// Solves to relative residual tol (2-norm); returns iterations. p holds the result (and the warm start).
int pressure_solve(PressureSolver& s, const std::vector<double>& b, LowRankCoupling* coupling, double tol, int max_iters);

void pressure_apply(const PressureSolver& s, const std::vector<double>& x, std::vector<double>& y, LowRankCoupling* coupling);

}  // namespace swimkit
