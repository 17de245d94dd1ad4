# Four-legged swimmer (thesis Fig. 4.8), newt-like: a body in two halves joined by a spine, a tail on the
# rear half and four two-segment legs; it swims breaststroke and bends its midline to turn.
# Why the spine and the tail: on the thesis' rigid body (configs/swimmers/four_legged_rigid.yaml) the shipped
# policy faced 3-4 of 16 goals within 4 s (git show b5a8a3c:models/four_legged/gait_eval.md), and the prescribed strokes of
# studies/gait/spine_turn.py turned this body furthest (docs/results/2026-12-18-held-out-directions-e3-
# averages-and-a-bending-midline.md); real four-legged swimmers (newts, crocodiles) bend body and tail too.
# The lower legs are mirrored left/right and move in sync front/back (the thesis' constraint that
# gives the breaststroke); the hips, the spine and the tail are free, so the stroke can be asymmetric and
# the swimmer can turn.
# Every link hangs from its joint along its own -x axis, so at rest the front legs point out and a little
# back (2.0 - pi rad from the body's axis) and the back legs out and further back (2.2 - pi): a hip's
# +-1 rad sweeps its leg from out-and-forward to alongside the body without crossing the midline.
# The back legs hang on the rear half, whose frame sits at the spine (the root's origin), so their anchors
# are where the rigid body had them. Joints are listed depth-first: the spine comes before the joints on
# the rear half. The spine's and the tail's gains follow the torque (kp = torque, kd = torque / 20).
name: four_legged
description: Newt-like body (spine and tail) with four two-segment legs, breaststroke gait.
density: 1000.0
links:
  - {name: body,      capsule: {from: [0.2, 0.0], to: [0.0, 0.0],  radius: 0.07}}
  - {name: body_rear, capsule: {from: [0.0, 0.0], to: [-0.2, 0.0], radius: 0.07}}
  - {name: front_left_upper,  capsule: {from: [0.0, 0.0], to: [-0.18, 0.0], radius: 0.03}}
  - {name: front_left_lower,  capsule: {from: [0.0, 0.0], to: [-0.16, 0.0], radius: 0.025}}
  - {name: front_right_upper, capsule: {from: [0.0, 0.0], to: [-0.18, 0.0], radius: 0.03}}
  - {name: front_right_lower, capsule: {from: [0.0, 0.0], to: [-0.16, 0.0], radius: 0.025}}
  - {name: back_left_upper,   capsule: {from: [0.0, 0.0], to: [-0.18, 0.0], radius: 0.03}}
  - {name: back_left_lower,   capsule: {from: [0.0, 0.0], to: [-0.16, 0.0], radius: 0.025}}
  - {name: back_right_upper,  capsule: {from: [0.0, 0.0], to: [-0.18, 0.0], radius: 0.03}}
  - {name: back_right_lower,  capsule: {from: [0.0, 0.0], to: [-0.16, 0.0], radius: 0.025}}
  - {name: tail,              capsule: {from: [0.0, 0.0], to: [-0.35, 0.0], radius: 0.03}}
joints:
  - {name: front_left_hip,   parent: body, child: front_left_upper,  anchor: [0.14, 0.07],   rest_angle: -1.1416, limits: [-1.0, 1.0], torque_limit: 40.0, kp: 40.0, kd: 2.0}
  - {name: front_left_knee,  parent: front_left_upper,  child: front_left_lower,  anchor: [-0.18, 0.0], limits: [-1.2, 1.2], torque_limit: 20.0, kp: 20.0, kd: 1.0}
  - {name: front_right_hip,  parent: body, child: front_right_upper, anchor: [0.14, -0.07],  rest_angle: 1.1416,  limits: [-1.0, 1.0], torque_limit: 40.0, kp: 40.0, kd: 2.0}
  - {name: front_right_knee, parent: front_right_upper, child: front_right_lower, anchor: [-0.18, 0.0], limits: [-1.2, 1.2], torque_limit: 20.0, kp: 20.0, kd: 1.0}
  - {name: spine,            parent: body, child: body_rear, anchor: [0.0, 0.0], limits: [-1.0, 1.0], torque_limit: 60.0, kp: 60.0, kd: 3.0}
  - {name: back_left_hip,    parent: body_rear, child: back_left_upper,   anchor: [-0.14, 0.07],  rest_angle: -0.9416, limits: [-1.0, 1.0], torque_limit: 40.0, kp: 40.0, kd: 2.0}
  - {name: back_left_knee,   parent: back_left_upper,   child: back_left_lower,   anchor: [-0.18, 0.0], limits: [-1.2, 1.2], torque_limit: 20.0, kp: 20.0, kd: 1.0}
  - {name: back_right_hip,   parent: body_rear, child: back_right_upper,  anchor: [-0.14, -0.07], rest_angle: 0.9416,  limits: [-1.0, 1.0], torque_limit: 40.0, kp: 40.0, kd: 2.0}
  - {name: back_right_knee,  parent: back_right_upper,  child: back_right_lower,  anchor: [-0.18, 0.0], limits: [-1.2, 1.2], torque_limit: 20.0, kp: 20.0, kd: 1.0}
  - {name: tail,             parent: body_rear, child: tail, anchor: [-0.2, 0.0], limits: [-1.0, 1.0], torque_limit: 60.0, kp: 60.0, kd: 3.0}
gait_priors:
  mirror:
    - [front_left_knee, front_right_knee]
    - [back_left_knee, back_right_knee]
  sync:
    - [front_left_knee, back_left_knee]
