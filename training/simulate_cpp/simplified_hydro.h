// Simplified hydrodynamics (thesis §4.3): no grid; each surface element of a capsule feels a
// quadratic pressure drag on its normal velocity (only when pushing into the water) and a weaker
// tangential skin drag. Linearised damping keeps large drag coefficients stable at 30 Hz.
#pragma once
#include <Eigen/Dense>
#include <vector>

#include "swimmer_body.h"

namespace swimkit {

// Surface elements, everything precomputed in their link's frame. For a link twist (vx, vy, w) given
// in that frame, an element's normal speed is g . twist and its tangential speed h . twist, where
// g = (n, p x n) and h = (t, p x t); the link wrench of a force f n + s t is f g + s h. The cross
// products are scalars in 2D and do not change when the link rotates, so nothing here is per step.
//
// Stored as structure of arrays, each link's block padded with zero-drag elements to a multiple of
// kHydroLanes: the drag loop then runs in fixed lanes that vectorise, and its sums are taken in the
// same order whichever SIMD clone runs (a padded element adds exactly zero).
constexpr int kHydroLanes = 4;

struct SimplifiedHydro {
  std::vector<double> gx, gy, gz;  // normal wrench direction g
  std::vector<double> hx, hy, hz;  // tangential wrench direction h
  std::vector<double> k_normal;    // rho * c_normal * surface length (0 for padding)
  std::vector<double> k_tangent;   // rho * c_tangent * surface length (0 for padding)
  std::vector<int> link_first;     // link k owns [link_first[k], link_first[k + 1]), multiples of kHydroLanes
  double rho = 1.0, c_normal = 1.0, c_tangent = 0.05;
};

void hydro_init(SimplifiedHydro& h, const SwimmerBody& body, double rho, double c_normal, double c_tangent, int per_side);

// Generalised drag force Q at the current velocity and B = -dQ/dv (symmetric PSD). link_rot[k] is
// (cos, sin) of link k's world rotation; link_J[k] its (vx, vy, w) Jacobian in world-aligned axes.
void hydro_forces(const SimplifiedHydro& h, const SwimmerBody& body, const std::vector<Eigen::Vector2d>& link_rot,
                  const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& link_J, Eigen::VectorXd& Q, Eigen::MatrixXd& B);

}  // namespace swimkit
