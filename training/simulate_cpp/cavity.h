// Lid-driven cavity (unit box, lid speed 1): the fluid solver's validation scene against
// Ghia, Ghia & Shin (1982). Uses exactly the advection, viscosity and projection of the swimmer scenes.
#pragma once
#include <vector>

#include "fluid_grid.h"

namespace swimkit {

struct CavityResult {
  std::vector<double> y, u_centre;  // u(x = 0.5, y)
  std::vector<double> x, v_centre;  // v(x, y = 0.5)
  int steps = 0;
  double time = 0.0;
  double change_rate = 0.0;  // max |du/dt| at the end: how steady the flow is
  double solver_iters_mean = 0.0;
};

CavityResult cavity_run(int n, double reynolds, double t_end, double cfl, Advection scheme, double tol);

}  // namespace swimkit
