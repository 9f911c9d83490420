# Bad input: a plan with an unknown vertex. The controller must refuse it with a reason and the robot
# must keep standing and holding; nothing moves.
name: bad-plan-vertex
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0]}
sequence:
  - {type: incline, axis: [3, -1, 0], angle_deg: 5, duration: 1, vertex: middle_right}
  - {type: rotate, axis: [0, 0, 1], angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, axis: [3, -1, 0], angle_deg: -5, duration: 1, vertex: near_right}
mode: lockstep
time_limit: 10
expect:
  plan.accepted: false
  fell: false
  control.final_phase: IDLE
  box.displacement[0]: {abs_max: 0.002}
  box.displacement[1]: {abs_max: 0.002}
