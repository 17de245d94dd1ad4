#include "simulation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <pinocchio/algorithm/joint-configuration.hpp>

namespace swimkit {

Simulation::Simulation(const SwimmerSpec& spec, const SimSettings& settings) : settings_(settings), body_(body_build(spec)) {
  if (settings_.grid < 4 || settings_.grid > 4096) throw std::invalid_argument("grid must have 4 to 4096 cells per side");
  if (!(settings_.extent > 0.0 && std::isfinite(settings_.extent / settings_.grid)))
    throw std::invalid_argument("extent must be positive and finite");
  if (!(settings_.control_dt > 0.0 && std::isfinite(settings_.control_dt)))
    throw std::invalid_argument("control_dt must be positive and finite");
  if (!(settings_.fluid_density > 0.0 && std::isfinite(settings_.fluid_density)))
    throw std::invalid_argument("fluid_density must be positive and finite");
  if (!(settings_.min_face_fraction >= 0.0 && settings_.min_face_fraction < 0.5))
    throw std::invalid_argument("min_face_fraction must be in [0, 0.5)");
  const double dx = settings_.extent / settings_.grid;
  fluid_init(grid_, settings_.grid, settings_.grid, dx, FluidBoundary::Open);
  grid_.simd = settings_.simd;
  coverage_init(coverage_, grid_);
  coverage_.min_fraction = settings_.min_face_fraction;
  hydro_init(hydro_, body_, settings_.fluid_density, settings_.drag_normal, settings_.drag_tangent,
             settings_.drag_elements_per_side);
  poses_.resize(body_.capsules.size());
  link_rot_.resize(body_.capsules.size());
  link_J_.resize(body_.capsules.size());
  reset(Eigen::Vector3d::Zero(), Eigen::VectorXd::Zero(num_hinges()), Eigen::VectorXd::Zero(nv()), true);
  // The rest pose must fit; a later pose that does not ends its step as diverged.
  if (settings_.hydro == Hydro::Cfd && coverage_check(grid_, body_, poses_) != CoverageStatus::Inside)
    throw std::invalid_argument("the swimmer does not fit the fluid window (side " + std::to_string(settings_.extent) +
                                " m) at rest: raise extent");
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
  if (!root_pose.allFinite() || !hinge_angles.allFinite() || !velocity.allFinite())
    throw std::invalid_argument("reset: root pose, hinge angles and velocity must be finite");
  body_.q[kQRootX] = root_pose.x();
  body_.q[kQRootY] = root_pose.y();
  body_.q[kQRootCos] = std::cos(root_pose.z());
  body_.q[kQRootSin] = std::sin(root_pose.z());
  for (int h = 0; h < num_hinges(); ++h) body_.q[body_.hinges[h].q_index] = hinge_angles[h];
  body_.v = velocity;
  body_update_kinematics(body_);
  update_poses();
  if (clear) clear_fluid();
  recenter_domain();
}

void Simulation::set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  if (q.size() != nq() || v.size() != nv()) throw std::invalid_argument("state has the wrong size");
  if (!q.allFinite() || !v.allFinite()) throw std::invalid_argument("state (q, v) must be finite");
  body_.q = q;
  const double n = std::hypot(q[kQRootCos], q[kQRootSin]);
  if (!(n > 0.0)) throw std::invalid_argument("root rotation (cos, sin) must be non-zero");
  body_.q[kQRootCos] /= n;
  body_.q[kQRootSin] /= n;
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
  return Eigen::Vector3d(body_.q[kQRootX], body_.q[kQRootY], std::atan2(body_.q[kQRootSin], body_.q[kQRootCos]));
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

double Simulation::surface_speed() {
  // Between sub-steps the Jacobians are those of the last sub-step's start: close enough for a bound.
  double vmax = 0.0;
  for (size_t k = 0; k < poses_.size(); ++k) {
    body_link_jacobian(body_, (int)k, link_J_[k]);
    const Capsule& c = body_.capsules[k];
    const double cs = std::cos(poses_[k].z()), sn = std::sin(poses_[k].z());
    const Eigen::Vector3d lv = link_J_[k] * body_.v;
    for (const Vec2& e : {c.a, c.b}) {
      const Vec2 r(cs * e.x() - sn * e.y(), sn * e.x() + cs * e.y());
      vmax = std::max(vmax, std::hypot(lv.x() - r.y() * lv.z(), lv.y() + r.x() * lv.z()));
    }
  }
  return vmax;
}

double Simulation::max_speed() { return std::max(fluid_max_speed(grid_), surface_speed()); }

int Simulation::substeps_for(double speed, double duration) const {
  // In double, then clamped: casting a huge (or NaN) count to int is undefined.
  double n = std::ceil(speed * duration / (settings_.cfl * grid_.dx));
  if (settings_.viscosity > 0.0) {
    const double dt_visc = 0.2 * grid_.dx * grid_.dx / settings_.viscosity;
    n = std::max(n, std::ceil(duration / dt_visc));
  }
  if (!(n < 1e6)) return 1000000;  // also NaN; the caller caps the count at max_substeps
  return n > 1.0 ? (int)n : 1;
}

StepReport Simulation::step(const Eigen::VectorXd& targets, double aid_velocity) {
  StepReport report;
  if (targets.size() != num_hinges()) throw std::invalid_argument("targets has the wrong size");
  // A diverged run left non-finite numbers behind: stepping them on would index the grid with NaN.
  if (!body_.q.allFinite() || !body_.v.allFinite() || !targets.allFinite() || !std::isfinite(aid_velocity) ||
      (settings_.hydro == Hydro::Cfd && !std::isfinite(fluid_max_speed(grid_)))) {
    report.diverged = true;
    report.reason = "non-finite state or input at the start of the step";
    return report;
  }
  body_.v[kVRootForward] += aid_velocity;
  double iters = 0.0;
  int n = 0;
  if (settings_.hydro != Hydro::Cfd) {
    n = std::max(1, settings_.simplified_substeps);
    for (int s = 0; s < n && !report.diverged; ++s) {
      substep(targets, settings_.control_dt / n, report);
      if (settings_.trace) report.trace.push_back(substep_trace(settings_.control_dt / n, 0.0, 0));
    }
  } else {
    // The sub-step length is chosen anew before every sub-step from the speeds the last one left:
    // a limb that accelerates within the control step, or water the projection sped up, shortens
    // the rest of the step instead of being advected past CFL. The last allowed sub-step takes
    // what remains (the trace's cfl shows it if max_substeps ran out).
    double remaining = settings_.control_dt;
    while (true) {
      const double speed = max_speed();
      const int m = std::min(substeps_for(speed, remaining), std::max(1, settings_.max_substeps - n));
      const double dt = remaining / m;
      substep(targets, dt, report);
      iters += report.solver_iters_mean;
      ++n;
      if (settings_.trace) report.trace.push_back(substep_trace(dt, speed, (int)report.solver_iters_mean));
      if (report.diverged || m == 1) break;
      remaining -= dt;
    }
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
  if (!M_.allFinite() || !bias_.allFinite()) {
    report.diverged = true;
    report.reason = "non-finite mass matrix or bias forces";
    return;
  }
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
    const CoverageStatus cs = coverage_update(coverage_, grid_, body_, poses_);
    if (cs != CoverageStatus::Inside || llt_.info() != Eigen::Success) {
      report.diverged = true;
      report.reason = llt_.info() != Eigen::Success ? "effective mass matrix not positive definite"
                      : cs == CoverageStatus::NonFinite ? "non-finite body pose" : "body outside the fluid window";
      return;
    }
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
    if (llt_.info() != Eigen::Success) {
      report.diverged = true;
      report.reason = "effective mass matrix not positive definite";
      return;
    }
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
  apply_joint_limits();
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
      report.reason = std::isfinite(f) ? "fluid speed above divergence limit" : "non-finite fluid velocity";
    }
  }
}

void Simulation::apply_joint_limits() {
  // The angle is clamped (a position projection, no energy). The velocity into the stop is taken
  // out by the impulse that costs the least kinetic energy: v -= M^-1 E (E^T M^-1 E)^-1 E^T v over
  // the joints E pressing on their stops. Zeroing those coordinates of v alone is no projection in
  // the mass metric: through M's coupling terms it can give the rest of the body energy.
  stopped_.clear();
  for (int h = 0; h < num_hinges(); ++h) {
    const Hinge& hg = body_.hinges[h];
    double& a = body_.q[hg.q_index];
    const double w = body_.v[hg.v_index];
    if (a > hg.upper) { a = hg.upper; if (w > 0.0) stopped_.push_back(hg.v_index); }
    if (a < hg.lower) { a = hg.lower; if (w < 0.0) stopped_.push_back(hg.v_index); }
  }
  if (stopped_.empty()) return;
  const int k = (int)stopped_.size();
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(nv(), k);
  for (int c = 0; c < k; ++c) E(stopped_[c], c) = 1.0;
  const Eigen::MatrixXd MinvE = Eigen::LLT<Eigen::MatrixXd>(M_).solve(E);
  const Eigen::VectorXd lambda = (E.transpose() * MinvE).ldlt().solve(E.transpose() * body_.v);
  body_.v -= MinvE * lambda;
  for (int c = 0; c < k; ++c) body_.v[stopped_[c]] = 0.0;  // exactly at rest against the stop
}

SubstepTrace Simulation::substep_trace(double dt, double start_speed, int iters) {
  // Reads the state the sub-step left: new v, the link poses and Jacobians of the sub-step's start.
  SubstepTrace t;
  t.dt = dt;
  const double dx = grid_.dx;
  const int nx = grid_.nx, ny = grid_.ny;
  const bool cfd = settings_.hydro == Hydro::Cfd;
  if (cfd) {
    auto scan_face = [&](double w, double u) {
      const double s = std::abs(u);
      if (w <= 0.0) { t.solid_speed = std::max(t.solid_speed, s); return; }
      if (s > t.water_speed) { t.water_speed = s; t.water_speed_fraction = w; }
      t.min_fraction = std::min(t.min_fraction, w);
      if (w < 0.1) ++t.small_faces;
    };
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i <= nx; ++i) scan_face(coverage_.wu[(size_t)j * (nx + 1) + i], grid_.U(i, j));
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i < nx; ++i) scan_face(coverage_.wv[(size_t)j * nx + i], grid_.V(i, j));
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double sum = coverage_.wu[(size_t)j * (nx + 1) + i] + coverage_.wu[(size_t)j * (nx + 1) + i + 1] +
                           coverage_.wv[(size_t)j * nx + i] + coverage_.wv[(size_t)(j + 1) * nx + i];
        if (sum > 0.0) t.min_cell_weight = std::min(t.min_cell_weight, sum);
      }
    auto inside_count = [&](const Vec2& p) {
      int c = 0;
      for (size_t k = 0; k < body_.capsules.size(); ++k) c += body_capsule_distance(body_.capsules[k], poses_[k], p) < 0.0;
      return c;
    };
    for (int k : coverage_.touched_u) {
      const int i = k % (nx + 1), j = k / (nx + 1);
      t.overlap_faces += inside_count(Vec2(grid_.ox + i * dx, grid_.oy + (j + 0.5) * dx)) >= 2;
    }
    for (int k : coverage_.touched_v) {
      const int i = k % nx, j = k / nx;
      t.overlap_faces += inside_count(Vec2(grid_.ox + (i + 0.5) * dx, grid_.oy + j * dx)) >= 2;
    }
    t.solver_iters = iters;
    t.solver_residual = solver_.last_residual;
    t.solver_converged = solver_.last_residual <= settings_.solver_tol;
  }
  t.surface_speed = surface_speed();
  t.cfl = start_speed * dt / dx;
  const Eigen::VectorXd L = llt_.matrixLLT().diagonal();
  t.min_pivot = L.size() ? L.cwiseAbs2().minCoeff() : 0.0;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Mt_, Eigen::EigenvaluesOnly);
  t.mt_condition = eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff();
  t.body_energy = body_kinetic_energy(body_);
  t.fluid_energy = fluid_energy();
  return t;
}

}  // namespace swimkit
