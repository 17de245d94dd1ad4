// Two-way solid-fluid coupling (Tan et al. 2011 with Batty et al. 2007 face fractions): the fluid
// pressure and the body's next generalized velocity are solved together in one SPD system.
#pragma once
#include <Eigen/Dense>
#include <vector>

#include "fluid_grid.h"
#include "pressure_solver.h"
#include "swimmer_body.h"

namespace swimkit {

// Which part of each face is water, and which link covers the rest.
struct FaceCoverage {
  std::vector<double> wu, wv;       // fluid fraction per u / v face (1 = all water)
  std::vector<int> link_u, link_v;  // covering link, -1 where w == 1
  std::vector<int> touched_u, touched_v;  // faces with w < 1, reset before the next update
  std::vector<double> prev_wu, prev_wv;  // fractions of the previously touched faces, in that order
  std::vector<double> corner_phi;   // signed distance at corners inside the body's box
  std::vector<uint8_t> active;      // cells that carry pressure
  // Faces whose water fraction is below this count as solid (w = 0). A sliver of water between
  // overlapping or touching capsules has a face weight near 0: the solve then pushes whatever flux
  // the moving solid asks of that cell through it at flux / w (hundreds of m/s at w ~ 1e-5), and
  // advection carries that speed into the open water. Kept across coverage_init.
  double min_fraction = 0.0;
};

void coverage_init(FaceCoverage& cov, const FluidGrid& g);
// Where the capsules' bounding box lies: finite and inside the window is what rasterising relies on.
enum class CoverageStatus { Inside, OutsideWindow, NonFinite };
CoverageStatus coverage_check(const FluidGrid& g, const SwimmerBody& body, const std::vector<Eigen::Vector3d>& poses);
// Rasterises the body's capsules at their current poses. Where a face gains water (the body moved
// off it) its velocity is scaled by sqrt(w_old / w_new): the water that appears carries no kinetic
// energy of its own, so re-rasterising never adds energy to the system. Parts outside the window
// are not rasterised; a non-finite pose rasterises nothing. Returns coverage_check's answer.
CoverageStatus coverage_update(FaceCoverage& cov, FluidGrid& g, const SwimmerBody& body,
                               const std::vector<Eigen::Vector3d>& poses);
// Moves the fractions with the fluid window (see fluid_shift).
void coverage_shift(FaceCoverage& cov, const FluidGrid& g, int di, int dj);

struct CouplingWork {
  LowRankCoupling low_rank;
  std::vector<double> rhs;
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> link_J;
  std::vector<int> cell_row;  // row of each cell in low_rank.rows, -1 if none
};

// One coupled projection over dt. On entry body.v holds the predicted velocity v* and Mt the
// effective (stable-PD) mass matrix; on exit both fluid and body velocities are updated.
// body may be null for a fluid-only scene; faces with zero weight (walls) keep their velocity.
int coupling_project(FluidGrid& g, PressureSolver& solver, FaceCoverage& cov, CouplingWork& work, SwimmerBody* body,
                     const std::vector<Eigen::Vector3d>& poses, const Eigen::MatrixXd& Mt, double rho, double dt,
                     double tol, int max_iters);

}  // namespace swimkit
