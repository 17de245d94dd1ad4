# Goldfish (thesis Fig. 4.6): a tapering four-link body and two side fins that balance it and help it
# turn sharply. Fins hang from the head, pointing backwards and outwards at rest.
name: goldfish
description: Four-link tapering body with two pectoral fins.
density: 1000.0
links:
  - {name: head,  capsule: {from: [0.14, 0.0], to: [-0.1, 0.0], radius: 0.07}}
  - {name: body,  capsule: {from: [0.0, 0.0], to: [-0.22, 0.0], radius: 0.055}}
  - {name: tail1, capsule: {from: [0.0, 0.0], to: [-0.2, 0.0], radius: 0.04}}
  - {name: tail2, capsule: {from: [0.0, 0.0], to: [-0.2, 0.0], radius: 0.025}}
  - {name: fin_left,  capsule: {from: [0.0, 0.0], to: [-0.14, 0.0], radius: 0.015}, density: 800.0}
  - {name: fin_right, capsule: {from: [0.0, 0.0], to: [-0.14, 0.0], radius: 0.015}, density: 800.0}
joints:
  - {name: j1, parent: head,  child: body,  anchor: [-0.1, 0.0], limits: [-0.9, 0.9], torque_limit: 60.0, kp: 60.0, kd: 3.0}
  - {name: j2, parent: body,  child: tail1, anchor: [-0.22, 0.0], limits: [-1.0, 1.0], torque_limit: 40.0, kp: 40.0, kd: 2.0}
  - {name: j3, parent: tail1, child: tail2, anchor: [-0.2, 0.0], limits: [-1.0, 1.0], torque_limit: 25.0, kp: 25.0, kd: 1.2}
  - {name: fin_left_root,  parent: head, child: fin_left,  anchor: [0.0, 0.08],  rest_angle: 2.4,  limits: [-0.7, 0.7], torque_limit: 8.0, kp: 8.0, kd: 0.3}
  - {name: fin_right_root, parent: head, child: fin_right, anchor: [0.0, -0.08], rest_angle: -2.4, limits: [-0.7, 0.7], torque_limit: 8.0, kp: 8.0, kd: 0.3}
