# A straight carry: the Table 2 cycle four times, each followed by a 90 mm step pair, so the
# box walks about 0.36 m forward (0.0906 m per cycle by the plan's own geometry).
name: straight-carry
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0], friction: 0.5}
grasp: {height: 0.62, force: 25.0}
sequence:
  - {type: incline, axis: [3, -1, 0], angle_deg: 5, duration: 1, vertex: near_right}
  - {type: rotate, axis: [0, 0, 1], angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, axis: [3, -1, 0], angle_deg: -5, duration: 1, vertex: near_right}
  - {type: incline, axis: [3, 1, 0], angle_deg: -5, duration: 1, vertex: near_left}
  - {type: rotate, axis: [0, 0, 1], angle_deg: 15, duration: 3, vertex: near_left}
  - {type: incline, axis: [3, 1, 0], angle_deg: 5, duration: 1, vertex: near_left}
  - {type: step, distance: 0.09}
  - {type: incline, axis: [3, -1, 0], angle_deg: 5, duration: 1, vertex: near_right}
  - {type: rotate, axis: [0, 0, 1], angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, axis: [3, -1, 0], angle_deg: -5, duration: 1, vertex: near_right}
  - {type: incline, axis: [3, 1, 0], angle_deg: -5, duration: 1, vertex: near_left}
  - {type: rotate, axis: [0, 0, 1], angle_deg: 15, duration: 3, vertex: near_left}
  - {type: incline, axis: [3, 1, 0], angle_deg: 5, duration: 1, vertex: near_left}
  - {type: step, distance: 0.09}
  - {type: incline, axis: [3, -1, 0], angle_deg: 5, duration: 1, vertex: near_right}
  - {type: rotate, axis: [0, 0, 1], angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, axis: [3, -1, 0], angle_deg: -5, duration: 1, vertex: near_right}
  - {type: incline, axis: [3, 1, 0], angle_deg: -5, duration: 1, vertex: near_left}
  - {type: rotate, axis: [0, 0, 1], angle_deg: 15, duration: 3, vertex: near_left}
  - {type: incline, axis: [3, 1, 0], angle_deg: 5, duration: 1, vertex: near_left}
  - {type: step, distance: 0.09}
  - {type: incline, axis: [3, -1, 0], angle_deg: 5, duration: 1, vertex: near_right}
  - {type: rotate, axis: [0, 0, 1], angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, axis: [3, -1, 0], angle_deg: -5, duration: 1, vertex: near_right}
  - {type: incline, axis: [3, 1, 0], angle_deg: -5, duration: 1, vertex: near_left}
  - {type: rotate, axis: [0, 0, 1], angle_deg: 15, duration: 3, vertex: near_left}
  - {type: incline, axis: [3, 1, 0], angle_deg: 5, duration: 1, vertex: near_left}
  - {type: step, distance: 0.09}
mode: lockstep
time_limit: 120
noise: {force_std: 0.5}
expect:
  fell: false
  box.displacement[0]: {min: 0.3}
  box.error_vs_plan_xy_m: {max: 0.02}
  stepping.steps: 4
