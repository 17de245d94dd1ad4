# Four equal links in a chain: the thesis' easiest swimmer. Lengths in metres, density in kg/m^2
# (2D: mass per unit area), angles in radians, torques in N*m. The root link (first) is the head;
# forward is the root's +x axis.
name: four_link
description: Four-link chain swimmer that undulates like an eel.
density: 1000.0
links:
  - {name: head,  capsule: {from: [0.125, 0.0], to: [-0.125, 0.0], radius: 0.04}}
  - {name: body1, capsule: {from: [0.0, 0.0], to: [-0.25, 0.0], radius: 0.04}}
  - {name: body2, capsule: {from: [0.0, 0.0], to: [-0.25, 0.0], radius: 0.04}}
  - {name: tail,  capsule: {from: [0.0, 0.0], to: [-0.25, 0.0], radius: 0.04}}
joints:
  - {name: j1, parent: head,  child: body1, anchor: [-0.125, 0.0], limits: [-1.0, 1.0], torque_limit: 60.0, kp: 60.0, kd: 3.0}
  - {name: j2, parent: body1, child: body2, anchor: [-0.25, 0.0],  limits: [-1.0, 1.0], torque_limit: 60.0, kp: 60.0, kd: 3.0}
  - {name: j3, parent: body2, child: tail,  anchor: [-0.25, 0.0],  limits: [-1.0, 1.0], torque_limit: 60.0, kp: 60.0, kd: 3.0}
