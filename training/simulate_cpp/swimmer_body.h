// Articulated planar swimmer: a free planar root (x, y, heading) and revolute hinges, as a Pinocchio model.
// Geometry is one capsule per link, given in the link frame; mass and inertia follow from it and the density.
#pragma once
#include <Eigen/Dense>
#include <string>
#include <vector>

#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

namespace swimkit {

using Vec2 = Eigen::Vector2d;

// Generalized coordinates of the planar root (Pinocchio's planar joint), ahead of one coordinate per
// hinge (Hinge::q_index, v_index). The Python side names the same slices in swimkit/layouts.py.
constexpr int kQRootX = 0, kQRootY = 1, kQRootCos = 2, kQRootSin = 3;  // q: world position, cos/sin heading
constexpr int kVRootForward = 0;  // v: root velocity along the root's local x axis (then lateral, angular)

struct Capsule {
  Vec2 a, b;      // segment end points in the link frame
  double radius;
};

struct LinkSpec {
  std::string name;
  Capsule capsule;
  double density;  // mass per unit area (2D)
};

struct JointSpec {
  std::string name;
  int parent_link;
  int child_link;
  Vec2 anchor;        // hinge position in the parent link frame
  double rest_angle;  // child orientation relative to parent at q = 0
  double lower, upper;
  double torque_limit, kp, kd;
};

struct SwimmerSpec {
  std::vector<LinkSpec> links;  // links[0] is the root
  std::vector<JointSpec> joints;  // depth-first: each link's joints right after the joint attaching it
};

struct Hinge {
  int q_index, v_index;
  double lower, upper, torque_limit, kp, kd;
};

struct SwimmerBody {
  pinocchio::Model model;
  pinocchio::Data data;
  std::vector<int> link_joint;  // Pinocchio joint id carrying each link
  std::vector<std::vector<int>> link_columns;  // velocity indices that move each link (its joint and ancestors)
  std::vector<Capsule> capsules;
  std::vector<Hinge> hinges;
  Eigen::VectorXd q, v;
  double total_mass = 0.0;
};

// Throws std::invalid_argument on an inconsistent spec (the Python loader validates first).
SwimmerBody body_build(const SwimmerSpec& spec);

// Forward kinematics and joint Jacobians at body.q (call after every change of q).
void body_update_kinematics(SwimmerBody& body);

// World pose (x, y, angle) of a link; valid after body_update_kinematics.
Eigen::Vector3d body_link_pose(const SwimmerBody& body, int link);

// Rows (vx, vy, wz) of a link's Jacobian at its frame origin, world aligned: 3 x nv.
void body_link_jacobian(SwimmerBody& body, int link, Eigen::Matrix<double, 3, Eigen::Dynamic>& J);

// Joint-space mass matrix (full, symmetric) and bias forces at (q, v); also leaves the forward
// kinematics and joint Jacobians at q (as body_update_kinematics does).
void body_dynamics(SwimmerBody& body, Eigen::MatrixXd& M, Eigen::VectorXd& bias);

double body_capsule_distance(const Capsule& c, const Eigen::Vector3d& pose, const Vec2& p);

// Centre of mass and its velocity at (q, v); valid after body_update_kinematics (or body_dynamics).
Eigen::Vector2d body_com(SwimmerBody& body, Eigen::Vector2d* com_velocity);

double body_kinetic_energy(SwimmerBody& body);

}  // namespace swimkit
