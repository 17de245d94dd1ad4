# The thesis' four-legged body (Fig. 4.8), rigid: four_legged as it was shipped until 2026-12-19, and the
# body that studies/gait/spine_turn.py splits by a spine and hangs a tail on (configs/swimmers/four_legged.yaml
# is that spined, tailed body). Its best policy faced 3 / 4 / 4 of 16 goals within 4 s at slow / cruise /
# fast (git show b5a8a3c:models/four_legged/gait_eval.md). Below: that config, renamed.
# Four-legged swimmer (thesis Fig. 4.8): a body and four two-segment legs; it swims breaststroke.
# The lower legs are mirrored left/right and move in sync front/back (the thesis' constraint that
# gives the breaststroke); the hips are free, so the stroke can be asymmetric and the swimmer can
# turn (with the hips mirrored as well it is left-right symmetric and cannot).
# Every link hangs from its joint along its own -x axis, so at rest the front legs point out and a little
# back (2.0 - pi rad from the body's axis) and the back legs out and further back (2.2 - pi): a hip's
# +-1 rad sweeps its leg from out-and-forward to alongside the body without crossing the midline.
name: four_legged_rigid
description: Body with four two-segment legs, breaststroke gait.
density: 1000.0
links:
  - {name: body, capsule: {from: [0.2, 0.0], to: [-0.2, 0.0], radius: 0.07}}
  - {name: front_left_upper,  capsule: {from: [0.0, 0.0], to: [-0.18, 0.0], radius: 0.03}}
  - {name: front_left_lower,  capsule: {from: [0.0, 0.0], to: [-0.16, 0.0], radius: 0.025}}
  - {name: front_right_upper, capsule: {from: [0.0, 0.0], to: [-0.18, 0.0], radius: 0.03}}
  - {name: front_right_lower, capsule: {from: [0.0, 0.0], to: [-0.16, 0.0], radius: 0.025}}
  - {name: back_left_upper,   capsule: {from: [0.0, 0.0], to: [-0.18, 0.0], radius: 0.03}}
  - {name: back_left_lower,   capsule: {from: [0.0, 0.0], to: [-0.16, 0.0], radius: 0.025}}
  - {name: back_right_upper,  capsule: {from: [0.0, 0.0], to: [-0.18, 0.0], radius: 0.03}}
  - {name: back_right_lower,  capsule: {from: [0.0, 0.0], to: [-0.16, 0.0], radius: 0.025}}
joints:
  - {name: front_left_hip,   parent: body, child: front_left_upper,  anchor: [0.14, 0.07],   rest_angle: -1.1416, limits: [-1.0, 1.0], torque_limit: 40.0, kp: 40.0, kd: 2.0}
  - {name: front_left_knee,  parent: front_left_upper,  child: front_left_lower,  anchor: [-0.18, 0.0], limits: [-1.2, 1.2], torque_limit: 20.0, kp: 20.0, kd: 1.0}
  - {name: front_right_hip,  parent: body, child: front_right_upper, anchor: [0.14, -0.07],  rest_angle: 1.1416,  limits: [-1.0, 1.0], torque_limit: 40.0, kp: 40.0, kd: 2.0}
  - {name: front_right_knee, parent: front_right_upper, child: front_right_lower, anchor: [-0.18, 0.0], limits: [-1.2, 1.2], torque_limit: 20.0, kp: 20.0, kd: 1.0}
  - {name: back_left_hip,    parent: body, child: back_left_upper,   anchor: [-0.14, 0.07],  rest_angle: -0.9416, limits: [-1.0, 1.0], torque_limit: 40.0, kp: 40.0, kd: 2.0}
  - {name: back_left_knee,   parent: back_left_upper,   child: back_left_lower,   anchor: [-0.18, 0.0], limits: [-1.2, 1.2], torque_limit: 20.0, kp: 20.0, kd: 1.0}
  - {name: back_right_hip,   parent: body, child: back_right_upper,  anchor: [-0.14, -0.07], rest_angle: 0.9416,  limits: [-1.0, 1.0], torque_limit: 40.0, kp: 40.0, kd: 2.0}
  - {name: back_right_knee,  parent: back_right_upper,  child: back_right_lower,  anchor: [-0.18, 0.0], limits: [-1.2, 1.2], torque_limit: 20.0, kp: 20.0, kd: 1.0}
gait_priors:
  mirror:
    - [front_left_knee, front_right_knee]
    - [back_left_knee, back_right_knee]
  sync:
    - [front_left_knee, back_left_knee]
