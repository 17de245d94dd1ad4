#include "swimmer_body.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/joint/joints.hpp>

namespace swimkit {

namespace {

// Mass properties of a capsule of unit thickness: rectangle plus two half discs.
pinocchio::Inertia capsule_inertia(const Capsule& c, double density) {
  const double L = (c.b - c.a).norm();
  const double r = c.radius;
  const double m_rect = density * 2.0 * r * L;
  const double m_caps = density * M_PI * r * r;
  const double m = m_rect + m_caps;
  const Vec2 mid = 0.5 * (c.a + c.b);
  // About the centre: rectangle term plus the two half discs treated as discs at the segment ends.
  const double izz = m_rect * (L * L + 4.0 * r * r) / 12.0 + m_caps * (0.5 * r * r + 0.25 * L * L);
  Eigen::Matrix3d I = Eigen::Matrix3d::Identity() * izz;
  return pinocchio::Inertia(m, Eigen::Vector3d(mid.x(), mid.y(), 0.0), I);
}

pinocchio::SE3 planar_placement(const Vec2& t, double angle) {
  Eigen::Matrix3d R = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return pinocchio::SE3(R, Eigen::Vector3d(t.x(), t.y(), 0.0));
}

// What the dynamics rely on: finite geometry, positive mass and gains that do not add energy.
void check_spec(const SwimmerSpec& spec) {
  auto bad = [](const std::string& what, const std::string& name, const char* rule) {
    throw std::invalid_argument(what + " '" + name + "': " + rule);
  };
  for (const LinkSpec& l : spec.links) {
    const Capsule& c = l.capsule;
    if (!c.a.allFinite() || !c.b.allFinite()) bad("link", l.name, "capsule end points must be finite");
    if (!(c.radius > 0.0 && std::isfinite(c.radius))) bad("link", l.name, "capsule radius must be positive and finite");
    if (!(l.density > 0.0 && std::isfinite(l.density))) bad("link", l.name, "density must be positive and finite");
  }
  for (const JointSpec& j : spec.joints) {
    if (!j.anchor.allFinite() || !std::isfinite(j.rest_angle)) bad("joint", j.name, "anchor and rest angle must be finite");
    if (!(std::isfinite(j.lower) && std::isfinite(j.upper) && j.lower <= j.upper))
      bad("joint", j.name, "limits must be finite with lower <= upper");
    if (!(j.torque_limit >= 0.0 && j.kp >= 0.0 && j.kd >= 0.0 && std::isfinite(j.torque_limit) && std::isfinite(j.kp) &&
          std::isfinite(j.kd)))
      bad("joint", j.name, "torque limit, kp and kd must be finite and >= 0");
  }
}

}  // namespace

SwimmerBody body_build(const SwimmerSpec& spec) {
  if (spec.links.empty()) throw std::invalid_argument("swimmer has no links");
  check_spec(spec);
  SwimmerBody body;
  pinocchio::Model& model = body.model;
  model.gravity.setZero();  // neutrally buoyant swimmers in a horizontal plane
  body.link_joint.assign(spec.links.size(), -1);
  body.capsules.resize(spec.links.size());
  for (size_t i = 0; i < spec.links.size(); ++i) body.capsules[i] = spec.links[i].capsule;

  const auto root_id = model.addJoint(0, pinocchio::JointModelPlanar(), pinocchio::SE3::Identity(), "root");
  model.appendBodyToJoint(root_id, capsule_inertia(spec.links[0].capsule, spec.links[0].density),
                          pinocchio::SE3::Identity());
  body.link_joint[0] = (int)root_id;

  // The links from the root to the child of the joint just added. Pinocchio's algorithms (crba, rnea) take
  // a joint's descendants to be numbered right after it, so a joint must hang on a link of this chain:
  // the joints come depth-first. Parent-first alone would build, with a wrong mass matrix.
  std::vector<int> chain{0};
  for (const JointSpec& js : spec.joints) {
    if (js.parent_link < 0 || js.parent_link >= (int)spec.links.size() || js.child_link <= 0 ||
        js.child_link >= (int)spec.links.size())
      throw std::invalid_argument("joint '" + js.name + "' refers to an unknown link");
    const int parent = body.link_joint[js.parent_link];
    if (parent < 0) throw std::invalid_argument("joint '" + js.name + "' comes before its parent link is attached");
    if (body.link_joint[js.child_link] >= 0) throw std::invalid_argument("link attached twice by joint '" + js.name + "'");
    const auto on_chain = std::find(chain.begin(), chain.end(), js.parent_link);
    if (on_chain == chain.end())
      throw std::invalid_argument("joint '" + js.name + "' hangs on link '" + spec.links[js.parent_link].name +
                                  "', attached before another branch: list the joints depth-first");
    chain.erase(on_chain + 1, chain.end());
    chain.push_back(js.child_link);
    const auto jid = model.addJoint(parent, pinocchio::JointModelRZ(), planar_placement(js.anchor, js.rest_angle), js.name);
    const LinkSpec& link = spec.links[js.child_link];
    model.appendBodyToJoint(jid, capsule_inertia(link.capsule, link.density), pinocchio::SE3::Identity());
    body.link_joint[js.child_link] = (int)jid;
    Hinge h;
    h.q_index = model.joints[jid].idx_q();
    h.v_index = model.joints[jid].idx_v();
    h.lower = js.lower;
    h.upper = js.upper;
    h.torque_limit = js.torque_limit;
    h.kp = js.kp;
    h.kd = js.kd;
    body.hinges.push_back(h);
  }
  for (size_t i = 0; i < body.link_joint.size(); ++i)
    if (body.link_joint[i] < 0) throw std::invalid_argument("link '" + spec.links[i].name + "' is not attached by any joint");

  body.link_columns.resize(spec.links.size());
  for (size_t i = 0; i < spec.links.size(); ++i)
    for (const auto j : model.supports[body.link_joint[i]])
      if (j > 0)  // joint 0 is the universe, not a degree of freedom
        for (int c = 0; c < model.joints[j].nv(); ++c) body.link_columns[i].push_back(model.joints[j].idx_v() + c);
  // Ascending (supports run root to leaf and idx_v grows along them): the drag fills one triangle of B by it.
  body.data = pinocchio::Data(model);
  body.q = pinocchio::neutral(model);
  body.v = Eigen::VectorXd::Zero(model.nv);
  for (const auto& in : model.inertias) body.total_mass += in.mass();
  // The sizes can each be finite and still overflow together (mass ~ density r L, inertia ~ m L^2).
  if (!(body.total_mass > 0.0 && std::isfinite(body.total_mass)))
    throw std::invalid_argument("the body's total mass is not a positive finite number: check link sizes and densities");
  Eigen::MatrixXd M;
  Eigen::VectorXd bias;
  body_dynamics(body, M, bias);
  if (!M.allFinite() || Eigen::LLT<Eigen::MatrixXd>(M).info() != Eigen::Success)
    throw std::invalid_argument("the body's mass matrix is not finite and positive definite: check link sizes, densities and anchors");
  body_update_kinematics(body);
  return body;
}

void body_update_kinematics(SwimmerBody& body) {
  pinocchio::computeJointJacobians(body.model, body.data, body.q);  // also runs forward kinematics
}

Eigen::Vector3d body_link_pose(const SwimmerBody& body, int link) {
  const pinocchio::SE3& M = body.data.oMi[body.link_joint[link]];
  return Eigen::Vector3d(M.translation().x(), M.translation().y(), std::atan2(M.rotation()(1, 0), M.rotation()(0, 0)));
}

void body_link_jacobian(SwimmerBody& body, int link, Eigen::Matrix<double, 3, Eigen::Dynamic>& J) {
  // Read straight off data.J (world frame, at the world origin; only the link's supporting columns
  // are non-zero) and move the linear part to the link origin p: v_p = v_O + w x p. Same result as
  // pinocchio::getJointJacobian(LOCAL_WORLD_ALIGNED) without its 6 x nv work per link.
  const Eigen::Vector3d& p = body.data.oMi[body.link_joint[link]].translation();
  J.setZero(3, body.model.nv);
  for (const int c : body.link_columns[link]) {
    const double w = body.data.J(5, c);
    J(0, c) = body.data.J(0, c) - w * p.y();
    J(1, c) = body.data.J(1, c) + w * p.x();
    J(2, c) = w;
  }
}

void body_dynamics(SwimmerBody& body, Eigen::MatrixXd& M, Eigen::VectorXd& bias) {
  // WORLD convention: besides M, crba then leaves data.oMi and data.J at q, which is all the pose and
  // Jacobian queries of a sub-step need (the default LOCAL convention does not fill data.J).
  pinocchio::crba(body.model, body.data, body.q, pinocchio::Convention::WORLD);
  M = body.data.M;
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
  bias = pinocchio::nonLinearEffects(body.model, body.data, body.q, body.v);
}

double body_capsule_distance(const Capsule& c, const Eigen::Vector3d& pose, const Vec2& p) {
  const double cs = std::cos(pose.z()), sn = std::sin(pose.z());
  const Vec2 a(pose.x() + cs * c.a.x() - sn * c.a.y(), pose.y() + sn * c.a.x() + cs * c.a.y());
  const Vec2 b(pose.x() + cs * c.b.x() - sn * c.b.y(), pose.y() + sn * c.b.x() + cs * c.b.y());
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0.0 ? (p - a).dot(ab) / len2 : 0.0;
  t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  return (p - (a + t * ab)).norm() - c.radius;
}

Eigen::Vector2d body_com(SwimmerBody& body, Eigen::Vector2d* com_velocity) {
  // From the kinematics already at q (data.oMi, data.J), instead of pinocchio::centerOfMass, which
  // reruns the forward kinematics: each body's centre of mass c and velocity v_O + w x c.
  Eigen::Vector2d com = Eigen::Vector2d::Zero(), vcom = Eigen::Vector2d::Zero();
  for (size_t k = 0; k < body.link_joint.size(); ++k) {
    const int j = body.link_joint[k];
    const pinocchio::Inertia& I = body.model.inertias[j];
    const Eigen::Vector3d c = body.data.oMi[j].act(I.lever());
    com += I.mass() * c.head<2>();
    if (!com_velocity) continue;
    double vx = 0.0, vy = 0.0, w = 0.0;
    for (const int col : body.link_columns[k]) {
      vx += body.data.J(0, col) * body.v[col];
      vy += body.data.J(1, col) * body.v[col];
      w += body.data.J(5, col) * body.v[col];
    }
    vcom += I.mass() * Eigen::Vector2d(vx - w * c.y(), vy + w * c.x());
  }
  if (com_velocity) *com_velocity = vcom / body.total_mass;
  return com / body.total_mass;
}

double body_kinetic_energy(SwimmerBody& body) {
  Eigen::MatrixXd M;
  Eigen::VectorXd bias;
  body_dynamics(body, M, bias);
  return 0.5 * body.v.dot(M * body.v);
}

}  // namespace swimkit
