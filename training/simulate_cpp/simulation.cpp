#include "simulation.h"

#include <algorithm>
#include <cmath>

#include <pinocchio/algorithm/joint-configuration.hpp>

namespace swimkit {

Simulation::Simulation(const SwimmerSpec& spec, const SimSettings& settings) : settings_(settings), body_(body_build(spec)) {
  if (settings_.grid < 4) throw std::invalid_argument("grid must have at least 4 cells per side");
  if (!(settings_.extent > 0.0)) throw std::invalid_argument("extent must be positive");
  const double dx = settings_.extent / settings_.grid;
  fluid_init(grid_, settings_.grid, settings_.grid, dx, FluidBoundary::Open);
  grid_.simd = settings_.simd;
  coverage_init(coverage_, grid_);
  hydro_init(hydro_, body_, settings_.fluid_density, settings_.drag_normal, settings_.drag_tangent,
             settings_.drag_elements_per_side);
  poses_.resize(body_.capsules.size());
  link_rot_.resize(body_.capsules.size());
  link_J_.resize(body_.capsules.size());
  reset(Eigen::Vector3d::Zero(), Eigen::VectorXd::Zero(num_hinges()), Eigen::VectorXd::Zero(nv()), true);
}

void Simulation::update_link_rotations() {
  for (size_t k = 0; k < link_rot_.size(); ++k) {
    const auto& R = body_.data.oMi[body_.link_joint[k]].rotation();
    link_rot_[k] = Eigen::Vector2d(R(0, 0), R(1, 0));
  }
}

void Simulation::update_poses() {
  update_link_rotations();
  for (size_t k = 0; k < poses_.size(); ++k) poses_[k] = body_link_pose(body_, (int)k);
}

void Simulation::reset(const Eigen::Vector3d& root_pose, const Eigen::VectorXd& hinge_angles, const Eigen::VectorXd& velocity,
                       bool clear) {
  if (hinge_angles.size() != num_hinges()) throw std::invalid_argument("hinge_angles has the wrong size");
  if (velocity.size() != nv()) throw std::invalid_argument("velocity has the wrong size");
  body_.q[0] = root_pose.x();
  body_.q[1] = root_pose.y();
  body_.q[2] = std::cos(root_pose.z());
  body_.q[3] = std::sin(root_pose.z());
  for (int h = 0; h < num_hinges(); ++h) body_.q[body_.hinges[h].q_index] = hinge_angles[h];
  body_.v = velocity;
  body_update_kinematics(body_);
  update_poses();
  if (clear) clear_fluid();
  recenter_domain();
}

void Simulation::set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  if (q.size() != nq() || v.size() != nv()) throw std::invalid_argument("state has the wrong size");
  body_.q = q;
  const double n = std::hypot(q[2], q[3]);
  if (!(n > 0.0)) throw std::invalid_argument("root rotation (cos, sin) must be non-zero");
  body_.q[2] /= n;
  body_.q[3] /= n;
  body_.v = v;
  body_update_kinematics(body_);
  update_poses();
  recenter_domain();
}

void Simulation::clear_fluid() {
  fluid_clear(grid_);
  std::fill(solver_.p.begin(), solver_.p.end(), 0.0);
}

Eigen::Vector3d Simulation::root_pose() const {
  return Eigen::Vector3d(body_.q[0], body_.q[1], std::atan2(body_.q[3], body_.q[2]));
}

Eigen::Vector2d Simulation::com(Eigen::Vector2d* com_velocity) { return body_com(body_, com_velocity); }

double Simulation::body_energy() { return body_kinetic_energy(body_); }

double Simulation::fluid_energy() const {
  return settings_.hydro == Hydro::Cfd ? fluid_kinetic_energy(grid_, settings_.fluid_density, coverage_.wu, coverage_.wv) : 0.0;
}

void Simulation::recenter_domain() {
  if (settings_.hydro != Hydro::Cfd) return;
  const Eigen::Vector2d c = body_com(body_, nullptr);
  const double cx = grid_.ox + 0.5 * grid_.nx * grid_.dx, cy = grid_.oy + 0.5 * grid_.ny * grid_.dx;
  const double off = std::max(std::abs(c.x() - cx), std::abs(c.y() - cy));
  if (off > 0.25 * grid_.nx * grid_.dx) {
    // Far from the window (a reset, a teleport): start a window centred on the swimmer.
    grid_.ox = grid_.dx * std::round((c.x() - 0.5 * grid_.nx * grid_.dx) / grid_.dx);
    grid_.oy = grid_.dx * std::round((c.y() - 0.5 * grid_.ny * grid_.dx) / grid_.dx);
    clear_fluid();
    coverage_init(coverage_, grid_);
    coverage_update(coverage_, grid_, body_, poses_);
    return;
  }
  const int di = (int)std::lround((c.x() - cx) / grid_.dx), dj = (int)std::lround((c.y() - cy) / grid_.dx);
  if (di || dj) {
    fluid_shift(grid_, di, dj);
    // The pressure warm start moves with the water.
    std::vector<double> p(solver_.p.size(), 0.0);
    const int nx = grid_.nx, ny = grid_.ny;
    for (int j = 0; j < ny && !solver_.p.empty(); ++j)
      for (int i = 0; i < nx; ++i) {
        const int si = i + di, sj = j + dj;
        if (si >= 0 && si < nx && sj >= 0 && sj < ny) p[(size_t)j * nx + i] = solver_.p[(size_t)sj * nx + si];
      }
    solver_.p.swap(p);
    coverage_shift(coverage_, grid_, di, dj);  // fractions are indexed by cell: they move with the window
  }
}

int Simulation::choose_substeps() {
  if (settings_.hydro != Hydro::Cfd) return std::max(1, settings_.simplified_substeps);
  double vmax = fluid_max_speed(grid_);
  for (size_t k = 0; k < poses_.size(); ++k) {
    body_link_jacobian(body_, (int)k, link_J_[k]);
    const Capsule& c = body_.capsules[k];
    const double cs = std::cos(poses_[k].z()), sn = std::sin(poses_[k].z());
    for (const Vec2& e : {c.a, c.b}) {
      const Vec2 r(cs * e.x() - sn * e.y(), sn * e.x() + cs * e.y());
      const double vx = link_J_[k].row(0).dot(body_.v) - r.y() * link_J_[k].row(2).dot(body_.v);
      const double vy = link_J_[k].row(1).dot(body_.v) + r.x() * link_J_[k].row(2).dot(body_.v);
      vmax = std::max(vmax, std::hypot(vx, vy));
    }
  }
  int n = (int)std::ceil(vmax * settings_.control_dt / (settings_.cfl * grid_.dx));
  if (settings_.viscosity > 0.0) {
    const double dt_visc = 0.2 * grid_.dx * grid_.dx / settings_.viscosity;
    n = std::max(n, (int)std::ceil(settings_.control_dt / dt_visc));
  }
  return std::min(std::max(n, 1), settings_.max_substeps);
}

StepReport Simulation::step(const Eigen::VectorXd& targets, double aid_velocity) {
  StepReport report;
  if (targets.size() != num_hinges()) throw std::invalid_argument("targets has the wrong size");
  body_.v[0] += aid_velocity;  // root's local forward axis
  const int n = choose_substeps();
  const double dt = settings_.control_dt / n;
  double iters = 0.0;
  for (int s = 0; s < n; ++s) {
    substep(targets, dt, report);
    iters += report.solver_iters_mean;
    if (report.diverged) break;
  }
  // Sub-steps start from crba's kinematics; the caller reads poses, Jacobians and the COM after the step.
  body_update_kinematics(body_);
  update_poses();
  report.substeps = n;
  report.solver_iters_mean = iters / n;
  report.power /= n;
  if (!report.diverged) recenter_domain();
  return report;
}

void Simulation::substep(const Eigen::VectorXd& targets, double dt, StepReport& report) {
  body_dynamics(body_, M_, bias_);
  // The grid coupling needs the link poses; the simplified drag only their rotations (no atan2).
  if (settings_.hydro == Hydro::Cfd) update_poses();
  else update_link_rotations();
  // Stable PD (Tan, Liu, Turk 2011), implicit in the next velocity: tau = -kp (q + dt v' - qbar) - kd v'.
  Mt_ = M_;
  rhs_ = M_ * body_.v - dt * bias_;
  for (int h = 0; h < num_hinges(); ++h) {
    const Hinge& hg = body_.hinges[h];
    Mt_(hg.v_index, hg.v_index) += dt * (hg.kd + dt * hg.kp);
    const double spring = std::clamp(-hg.kp * (body_.q[hg.q_index] - targets[h]), -hg.torque_limit, hg.torque_limit);
    rhs_[hg.v_index] += dt * spring;
  }
  if (settings_.hydro == Hydro::Cfd) {
    fluid_advect(grid_, dt, settings_.advection);
    fluid_diffuse(grid_, settings_.viscosity, dt);
    llt_.compute(Mt_);
    body_.v = llt_.solve(rhs_);  // v*: everything but the water's pressure
    coverage_update(coverage_, grid_, body_, poses_);
    report.solver_iters_mean = coupling_project(grid_, solver_, coverage_, work_, &body_, poses_, Mt_, settings_.fluid_density,
                                                dt, settings_.solver_tol, settings_.solver_max_iters);
  } else {
    for (size_t k = 0; k < poses_.size(); ++k) body_link_jacobian(body_, (int)k, link_J_[k]);
    hydro_forces(hydro_, body_, link_rot_, link_J_, Q_, B_);
    // Drag linearised about the current velocity: (Mt + dt B) v' = rhs + dt (Q + B v).
    rhs_ += dt * Q_;
    rhs_.noalias() += dt * B_ * body_.v;
    Mt_ += dt * B_;
    llt_.compute(Mt_);
    body_.v = llt_.solve(rhs_);
    report.solver_iters_mean = 0.0;
  }
  double power = 0.0;
  for (int h = 0; h < num_hinges(); ++h) {
    const Hinge& hg = body_.hinges[h];
    const double vq = body_.v[hg.v_index];
    const double spring = std::clamp(-hg.kp * (body_.q[hg.q_index] - targets[h]), -hg.torque_limit, hg.torque_limit);
    const double tau = spring - hg.kp * dt * vq - hg.kd * vq;
    power += tau * vq;
  }
  report.power += power;
  q_next_.resize(body_.model.nq);
  pinocchio::integrate(body_.model, body_.q, body_.v * dt, q_next_);
  body_.q = q_next_;
  for (const Hinge& hg : body_.hinges) {
    double& a = body_.q[hg.q_index];
    double& w = body_.v[hg.v_index];
    if (a > hg.upper) { a = hg.upper; w = std::min(w, 0.0); }
    if (a < hg.lower) { a = hg.lower; w = std::max(w, 0.0); }
  }
  bool finite = body_.q.allFinite() && body_.v.allFinite();
  double speed = finite ? body_.v.cwiseAbs().maxCoeff() : 0.0;
  if (!finite) {
    report.diverged = true;
    report.reason = "non-finite body state";
  } else if (speed > settings_.divergence_speed) {
    report.diverged = true;
    report.reason = "body speed above divergence limit";
  } else if (settings_.hydro == Hydro::Cfd) {
    const double f = fluid_max_speed(grid_);
    if (!std::isfinite(f) || f > settings_.divergence_speed) {
      report.diverged = true;
      report.reason = "fluid speed above divergence limit";
    }
  }
}

}  // namespace swimkit
