# Five-link chain (thesis Fig. 4.5): swims by undulating its lower body. Units as in four_link.yaml.
name: five_link
description: Five-link chain swimmer.
density: 1000.0
links:
  - {name: head,  capsule: {from: [0.1, 0.0], to: [-0.1, 0.0], radius: 0.04}}
  - {name: body1, capsule: {from: [0.0, 0.0], to: [-0.2, 0.0], radius: 0.04}}
  - {name: body2, capsule: {from: [0.0, 0.0], to: [-0.2, 0.0], radius: 0.04}}
  - {name: body3, capsule: {from: [0.0, 0.0], to: [-0.2, 0.0], radius: 0.04}}
  - {name: tail,  capsule: {from: [0.0, 0.0], to: [-0.2, 0.0], radius: 0.04}}
joints:
  - {name: j1, parent: head,  child: body1, anchor: [-0.1, 0.0], limits: [-1.0, 1.0], torque_limit: 50.0, kp: 50.0, kd: 2.5}
  - {name: j2, parent: body1, child: body2, anchor: [-0.2, 0.0], limits: [-1.0, 1.0], torque_limit: 50.0, kp: 50.0, kd: 2.5}
  - {name: j3, parent: body2, child: body3, anchor: [-0.2, 0.0], limits: [-1.0, 1.0], torque_limit: 50.0, kp: 50.0, kd: 2.5}
  - {name: j4, parent: body3, child: tail,  anchor: [-0.2, 0.0], limits: [-1.0, 1.0], torque_limit: 50.0, kp: 50.0, kd: 2.5}
