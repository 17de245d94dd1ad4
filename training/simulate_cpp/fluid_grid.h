// Staggered (MAC) velocity grid: u on vertical faces, v on horizontal faces, pressure at cell centres.
// One ghost layer in the tangential direction makes interpolation and viscosity boundary-agnostic.
#pragma once
#include <cstddef>
#include <vector>

namespace swimkit {

enum class FluidBoundary {
  Open,        // unbounded water: zero-gradient velocity ghosts, pressure 0 outside
  LidCavity,   // closed box, no-slip walls, top wall sliding at lid_speed
};

enum class Advection { SemiLagrangian = 0, MacCormack = 1 };

struct FluidGrid {
  int nx = 0, ny = 0;
  double dx = 1.0;
  double ox = 0.0, oy = 0.0;  // world position of the lower-left corner; moves with the swimmer
  FluidBoundary boundary = FluidBoundary::Open;
  double lid_speed = 0.0;
  // u: (nx+1) x (ny+2), rows j = -1..ny; v: (nx+2) x (ny+1), columns i = -1..nx.
  std::vector<double> u, v;
  std::vector<double> u_scratch, v_scratch, u_back, v_back, u_lo, u_hi, v_lo, v_hi;
  bool simd = true;  // AVX2 advection where the CPU has it (same numbers as the scalar path)

  double& U(int i, int j) { return u[(std::size_t)(j + 1) * (nx + 1) + i]; }
  double U(int i, int j) const { return u[(std::size_t)(j + 1) * (nx + 1) + i]; }
  double& V(int i, int j) { return v[(std::size_t)j * (nx + 2) + (i + 1)]; }
  double V(int i, int j) const { return v[(std::size_t)j * (nx + 2) + (i + 1)]; }
};

void fluid_init(FluidGrid& g, int nx, int ny, double dx, FluidBoundary boundary);
void fluid_clear(FluidGrid& g);
void fluid_fill_ghosts(FluidGrid& g);

// Velocity at a world point (bilinear on each staggered component, clamped to the domain).
double fluid_sample_u(const FluidGrid& g, const std::vector<double>& u, double x, double y);
double fluid_sample_v(const FluidGrid& g, const std::vector<double>& v, double x, double y);

void fluid_advect(FluidGrid& g, double dt, Advection scheme);
// Explicit viscosity; the caller keeps nu * dt / dx^2 below 1/4.
void fluid_diffuse(FluidGrid& g, double nu, double dt);
// Moves the window by whole cells so the grid keeps following the swimmer without resampling.
void fluid_shift(FluidGrid& g, int di, int dj);
// Largest |u| or |v| over the whole grid; NaN if any velocity is NaN or Inf.
double fluid_max_speed(const FluidGrid& g);
// Fluid kinetic energy 0.5 * rho * dx^2 * sum(w_f u_f^2), weights = fluid fraction of each face.
double fluid_kinetic_energy(const FluidGrid& g, double rho, const std::vector<double>& wu, const std::vector<double>& wv);
// Vorticity at the (nx+1) x (ny+1) cell corners.
void fluid_vorticity(const FluidGrid& g, std::vector<double>& out);

}  // namespace swimkit
