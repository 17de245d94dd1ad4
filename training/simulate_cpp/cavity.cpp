#include "cavity.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "coupling.h"
#include "pressure_solver.h"

namespace swimkit {

CavityResult cavity_run(int n, double reynolds, double t_end, double cfl, Advection scheme, double tol) {
  if (n < 8 || n % 2) throw std::invalid_argument("cavity resolution must be even and >= 8");
  if (!(reynolds > 0.0)) throw std::invalid_argument("Reynolds number must be positive");
  FluidGrid g;
  fluid_init(g, n, n, 1.0 / n, FluidBoundary::LidCavity);
  g.lid_speed = 1.0;
  const double nu = 1.0 / reynolds;
  FaceCoverage cov;
  coverage_init(cov, g);
  // Walls: boundary faces carry no flux. One pinned cell removes the constant pressure mode.
  for (int j = 0; j < n; ++j) { cov.wu[(size_t)j * (n + 1)] = 0.0; cov.wu[(size_t)j * (n + 1) + n] = 0.0; }
  for (int i = 0; i < n; ++i) { cov.wv[i] = 0.0; cov.wv[(size_t)n * n + i] = 0.0; }
  cov.active[0] = 0;
  PressureSolver solver;
  CouplingWork work;
  const double dx = g.dx;
  const double dt = std::min(cfl * dx / 1.0, 0.2 * dx * dx / nu);
  std::vector<Eigen::Vector3d> no_poses;
  Eigen::MatrixXd no_mass;
  std::vector<double> prev;
  CavityResult res;
  double iters = 0.0;
  fluid_fill_ghosts(g);
  while (res.time < t_end - 1e-12) {
    prev = g.u;
    fluid_advect(g, dt, scheme);
    fluid_diffuse(g, nu, dt);
    iters += coupling_project(g, solver, cov, work, nullptr, no_poses, no_mass, 1.0, dt, tol, 500);
    res.time += dt;
    ++res.steps;
    double change = 0.0;
    for (size_t k = 0; k < g.u.size(); ++k) change = std::max(change, std::abs(g.u[k] - prev[k]));
    res.change_rate = change / dt;
    if (res.time > 1.0 && res.change_rate < 1e-5) break;
  }
  res.solver_iters_mean = iters / std::max(1, res.steps);
  const int mid = n / 2;
  for (int j = 0; j < n; ++j) { res.y.push_back((j + 0.5) * dx); res.u_centre.push_back(g.U(mid, j)); }
  for (int i = 0; i < n; ++i) { res.x.push_back((i + 0.5) * dx); res.v_centre.push_back(g.V(i, mid)); }
  // Wall values close the profiles: u = 0 at the bottom, 1 at the lid; v = 0 at both side walls.
  res.y.insert(res.y.begin(), 0.0); res.u_centre.insert(res.u_centre.begin(), 0.0);
  res.y.push_back(1.0); res.u_centre.push_back(1.0);
  res.x.insert(res.x.begin(), 0.0); res.v_centre.insert(res.v_centre.begin(), 0.0);
  res.x.push_back(1.0); res.v_centre.push_back(0.0);
  return res;
}

}  // namespace swimkit
