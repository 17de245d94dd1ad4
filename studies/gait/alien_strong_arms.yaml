# Alien with arms 1.45x thicker (the most the config check's window rule admits) and their joints 1.5x stronger
# (torque limit, kp, kd), the shipped shape otherwise:
# issue 61's item 3 trial of the limb study's strongest alien (docs/results/2026-12-21-limb-thrust-resolution.md,
# "thicker and stronger": its prescribed stroke swims 0.172 m/s at 80² against the shipped arms' 0.132).
# Alien (thesis Fig. 4.7): two long two-segment arms that row and a short tail that steadies it.
# The elbows are mirrored by a gait prior (the left elbow's angle is the right one's negated); the
# shoulders are free, so the arms can row unequally and the swimmer can turn with them.
# Links hang from their joint along their own -x axis: at rest the arms point out and back (2.2 - pi rad
# from the body's axis), and a shoulder rows its arm from out-and-forward (1.2 rad ahead of rest) to
# alongside the body (1.0 rad behind), never across the midline.
name: alien_strong_arms
description: Round body with two long rowing arms and a short tail.
density: 1000.0
links:
  - {name: body, capsule: {from: [0.12, 0.0], to: [-0.12, 0.0], radius: 0.09}}
  - {name: arm_left_upper,  capsule: {from: [0.0, 0.0], to: [-0.28, 0.0], radius: 0.0435}}
  - {name: arm_left_lower,  capsule: {from: [0.0, 0.0], to: [-0.28, 0.0], radius: 0.03625}}
  - {name: arm_right_upper, capsule: {from: [0.0, 0.0], to: [-0.28, 0.0], radius: 0.0435}}
  - {name: arm_right_lower, capsule: {from: [0.0, 0.0], to: [-0.28, 0.0], radius: 0.03625}}
  - {name: tail1, capsule: {from: [0.0, 0.0], to: [-0.13, 0.0], radius: 0.045}}
  - {name: tail2, capsule: {from: [0.0, 0.0], to: [-0.13, 0.0], radius: 0.03}}
joints:
  - {name: shoulder_left,  parent: body, child: arm_left_upper,  anchor: [0.06, 0.1],  rest_angle: -0.9416, limits: [-1.2, 1.0], torque_limit: 90.0, kp: 90.0, kd: 4.5}
  - {name: elbow_left,     parent: arm_left_upper,  child: arm_left_lower,  anchor: [-0.28, 0.0], limits: [-1.2, 1.2], torque_limit: 45.0, kp: 45.0, kd: 2.25}
  - {name: shoulder_right, parent: body, child: arm_right_upper, anchor: [0.06, -0.1], rest_angle: 0.9416,  limits: [-1.0, 1.2], torque_limit: 90.0, kp: 90.0, kd: 4.5}
  - {name: elbow_right,    parent: arm_right_upper, child: arm_right_lower, anchor: [-0.28, 0.0], limits: [-1.2, 1.2], torque_limit: 45.0, kp: 45.0, kd: 2.25}
  - {name: tail_root, parent: body,  child: tail1, anchor: [-0.12, 0.0], limits: [-0.8, 0.8], torque_limit: 30.0, kp: 30.0, kd: 1.5}
  - {name: tail_mid,  parent: tail1, child: tail2, anchor: [-0.13, 0.0], limits: [-0.8, 0.8], torque_limit: 15.0, kp: 15.0, kd: 0.8}
gait_priors:
  mirror:
    - [elbow_left, elbow_right]
