// Simplified hydrodynamics (thesis §4.3): no grid; each surface element of a capsule feels a
// quadratic pressure drag on its normal velocity (only when pushing into the water) and a weaker
// tangential skin drag. Linearised damping keeps large drag coefficients stable at 30 Hz.
#pragma once
#include <Eigen/Dense>
#include <vector>

#include "swimmer_body.h"

namespace swimkit {

struct SurfaceElement {
  int link;
  Vec2 p, n;      // position and outward normal in the link frame
  double length;  // surface length it stands for (2D: area per unit depth)
};

struct SimplifiedHydro {
  std::vector<SurfaceElement> elements;
  double rho = 1.0, c_normal = 1.0, c_tangent = 0.05;
};

void hydro_init(SimplifiedHydro& h, const SwimmerBody& body, double rho, double c_normal, double c_tangent, int per_side);

// Generalised drag force Q at the current velocity and B = -dQ/dv (symmetric PSD).
void hydro_forces(const SimplifiedHydro& h, const SwimmerBody& body, const std::vector<Eigen::Vector3d>& poses,
                  const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& link_J, Eigen::VectorXd& Q, Eigen::MatrixXd& B);

}  // namespace swimkit
