# A straight carry: the Table 2 cycle four times, so the box walks about 0.36 m forward (0.0906 m
# per cycle by the plan's own geometry). No step is written into the sequence: after each cycle
# the controller follows the box (paper Fig. 2) with the step its follow rule works out from the
# box pose, so the robot starts every cycle the paper's 0.38 m behind the box. Fixed
# 90 mm steps left it 5 mm further back and 13 mm to the side, and in the second cycle's turn
# about the near-left vertex the right elbow, already straight, could not reach.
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
  - {type: incline, axis: [3, -1, 0], angle_deg: 5, duration: 1, vertex: near_right}
  - {type: rotate, axis: [0, 0, 1], angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, axis: [3, -1, 0], angle_deg: -5, duration: 1, vertex: near_right}
  - {type: incline, axis: [3, 1, 0], angle_deg: -5, duration: 1, vertex: near_left}
  - {type: rotate, axis: [0, 0, 1], angle_deg: 15, duration: 3, vertex: near_left}
  - {type: incline, axis: [3, 1, 0], angle_deg: 5, duration: 1, vertex: near_left}
  - {type: incline, axis: [3, -1, 0], angle_deg: 5, duration: 1, vertex: near_right}
  - {type: rotate, axis: [0, 0, 1], angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, axis: [3, -1, 0], angle_deg: -5, duration: 1, vertex: near_right}
  - {type: incline, axis: [3, 1, 0], angle_deg: -5, duration: 1, vertex: near_left}
  - {type: rotate, axis: [0, 0, 1], angle_deg: 15, duration: 3, vertex: near_left}
  - {type: incline, axis: [3, 1, 0], angle_deg: 5, duration: 1, vertex: near_left}
  - {type: incline, axis: [3, -1, 0], angle_deg: 5, duration: 1, vertex: near_right}
  - {type: rotate, axis: [0, 0, 1], angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, axis: [3, -1, 0], angle_deg: -5, duration: 1, vertex: near_right}
  - {type: incline, axis: [3, 1, 0], angle_deg: -5, duration: 1, vertex: near_left}
  - {type: rotate, axis: [0, 0, 1], angle_deg: 15, duration: 3, vertex: near_left}
  - {type: incline, axis: [3, 1, 0], angle_deg: 5, duration: 1, vertex: near_left}
mode: lockstep
time_limit: 120
noise: {force_std: 0.5}
expect:
  fell: false
  box.displacement[0]: {min: 0.3}
  box.error_vs_plan_xy_m: {max: 0.02}
  stepping.steps: {min: 4, max: 5}
  box.final_tilt_rad: {max: 0.1}
  # box.max_body_contact_n is not bounded here: the upright head touches the box's top in the
  # step pair (control README, known limits)
