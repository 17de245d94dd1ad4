// One swimmer in its water: body dynamics with stable PD actuation, advanced at the control rate
// with sub-steps, either two-way coupled with the grid fluid or with the simplified drag model.
#pragma once
#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "coupling.h"
#include "fluid_grid.h"
#include "pressure_solver.h"
#include "simplified_hydro.h"
#include "swimmer_body.h"

namespace swimkit {

enum class Hydro { Cfd = 0, Simplified = 1 };

struct SimSettings {
  Hydro hydro = Hydro::Cfd;
  int grid = 80;               // cells per side
  double extent = 3.0;         // domain side length (m)
  double fluid_density = 1000.0;
  double viscosity = 1e-6;     // kinematic (m^2/s); 0 disables the viscosity step
  double control_dt = 1.0 / 30.0;
  double cfl = 1.0;            // sub-steps so that max speed * dt <= cfl * dx
  int max_substeps = 16;
  Advection advection = Advection::MacCormack;
  double solver_tol = 1e-6;    // relative residual of the coupled pressure solve
  int solver_max_iters = 200;
  int simplified_substeps = 4;
  double drag_normal = 1.0, drag_tangent = 0.05;
  int drag_elements_per_side = 6;
  double divergence_speed = 100.0;  // any speed above this (m/s) ends the run as diverged
  bool simd = true;            // AVX2 advection where the CPU has it; false forces the scalar path (same numbers)
};

struct StepReport {
  int substeps = 0;
  double solver_iters_mean = 0.0;
  double power = 0.0;          // mean actuator power sum(tau_i * qdot_i) over the control step
  bool diverged = false;
  std::string reason;
};

class Simulation {
 public:
  Simulation(const SwimmerSpec& spec, const SimSettings& settings);

  // Places the swimmer: root pose, hinge angles and generalized velocity (planar root velocity is
  // in the root's local frame, as Pinocchio's planar joint defines it). Clears the fluid if asked.
  void reset(const Eigen::Vector3d& root_pose, const Eigen::VectorXd& hinge_angles, const Eigen::VectorXd& velocity,
             bool clear_fluid);
  void clear_fluid();
  void set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v);

  // Advances one control period towards the hinge targets (radians). aid_velocity is added to the
  // root's forward velocity before the step (the curriculum's assisting velocity).
  StepReport step(const Eigen::VectorXd& hinge_targets, double aid_velocity);

  int nq() const { return body_.model.nq; }
  int nv() const { return body_.model.nv; }
  int num_hinges() const { return (int)body_.hinges.size(); }
  int num_links() const { return (int)body_.capsules.size(); }
  const Eigen::VectorXd& q() const { return body_.q; }
  const Eigen::VectorXd& v() const { return body_.v; }
  Eigen::Vector3d root_pose() const;
  std::vector<Eigen::Vector3d> link_poses() const { return poses_; }
  Eigen::Vector2d com(Eigen::Vector2d* com_velocity);
  double body_energy();
  double fluid_energy() const;
  const FluidGrid& fluid() const { return grid_; }
  FluidGrid& fluid_mut() { return grid_; }
  const FaceCoverage& coverage() const { return coverage_; }
  const SimSettings& settings() const { return settings_; }
  const std::vector<double>& pressure() const { return solver_.p; }
  double total_mass() const { return body_.total_mass; }

 private:
  void substep(const Eigen::VectorXd& targets, double dt, StepReport& report);
  void update_poses();           // link_rot_ and poses_
  void update_link_rotations();  // link_rot_ only
  void recenter_domain();
  int choose_substeps();

  SimSettings settings_;
  SwimmerBody body_;
  FluidGrid grid_;
  PressureSolver solver_;
  FaceCoverage coverage_;
  CouplingWork work_;
  SimplifiedHydro hydro_;
  std::vector<Eigen::Vector3d> poses_;
  std::vector<Eigen::Vector2d> link_rot_;  // (cos, sin) of each link's rotation, read off the kinematics
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> link_J_;
  Eigen::MatrixXd M_, Mt_, B_;
  Eigen::VectorXd bias_, rhs_, Q_, q_next_;
  Eigen::LLT<Eigen::MatrixXd> llt_;  // kept so the per-substep factorisation reuses its storage
};

}  // namespace swimkit
