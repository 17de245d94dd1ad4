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
  double cfl = 1.0;            // every sub-step keeps max speed * dt <= cfl * dx (re-checked after each one)
  int max_substeps = 64;       // per control step; the last one takes what is left of it (16 ran out at 160²)
  double min_face_fraction = 0.1;  // water fractions below this count as solid (FaceCoverage::min_fraction)
  Advection advection = Advection::MacCormack;
  double solver_tol = 1e-6;    // relative residual of the coupled pressure solve
  int solver_max_iters = 200;
  int simplified_substeps = 4;
  double drag_normal = 1.0, drag_tangent = 0.05;
  int drag_elements_per_side = 6;
  double divergence_speed = 100.0;  // any speed above this (m/s) ends the run as diverged
  bool simd = true;            // AVX2 advection where the CPU has it; false forces the scalar path (same numbers)
  bool trace = false;          // record a SubstepTrace per sub-step (diagnostics; costs a few % more per step)
};

// What one fluid sub-step did, for finding why a run diverges (SimSettings::trace). Speeds are
// maxima after the sub-step's projection; "water faces" are faces with a positive fluid fraction.
struct SubstepTrace {
  double dt = 0.0;
  double water_speed = 0.0;        // max |u| over water faces
  double water_speed_fraction = 1.0;  // fluid fraction of the face holding that maximum
  double solid_speed = 0.0;        // max |u| over faces fully inside the body (they carry its velocity)
  double surface_speed = 0.0;      // max speed of a capsule end point (the body's fastest material point)
  double cfl = 0.0;                // max fluid or body speed at the sub-step's start * dt / dx: what advection saw
  int solver_iters = 0;
  double solver_residual = 0.0;    // relative residual the pressure solve stopped at
  bool solver_converged = true;    // residual <= solver_tol
  double min_pivot = 0.0;          // smallest pivot of the body block Mt = L L^T (min L_ii^2)
  double mt_condition = 0.0;       // 2-norm condition number of Mt
  double body_energy = 0.0, fluid_energy = 0.0;  // kinetic energies after the sub-step (J per m, 2D)
  double min_fraction = 1.0;       // smallest positive fluid fraction of any face
  int small_faces = 0;             // faces with 0 < w < 0.1 (cut-cell slivers)
  double min_cell_weight = 4.0;    // smallest positive sum of a pressure cell's four face fractions
  int overlap_faces = 0;           // cut faces whose midpoint lies inside two or more capsules
};

struct StepReport {
  int substeps = 0;
  double solver_iters_mean = 0.0;
  double power = 0.0;          // mean actuator power sum(tau_i * qdot_i) over the control step
  bool diverged = false;
  std::string reason;
  std::vector<SubstepTrace> trace;  // one entry per sub-step when SimSettings::trace is set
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
  const std::vector<Hinge>& hinges() const { return body_.hinges; }  // joint order of the spec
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
  SubstepTrace substep_trace(double dt, double start_speed, int iters);
  void update_poses();           // link_rot_ and poses_
  void update_link_rotations();  // link_rot_ only
  void recenter_domain();
  void apply_joint_limits();     // after integrating q: stops at the hinge limits, inelastic
  double surface_speed();        // fastest capsule end point now (m/s)
  double max_speed();            // that or the fastest fluid face, whichever is faster
  int substeps_for(double speed, double duration) const;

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
  std::vector<int> stopped_;     // velocity indices of hinges pressing on a limit this sub-step
  Eigen::LLT<Eigen::MatrixXd> llt_;  // kept so the per-substep factorisation reuses its storage
};

}  // namespace swimkit
