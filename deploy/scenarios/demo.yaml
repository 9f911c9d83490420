# `./pivot demo`: the paper's Table 2 sequence and a 50 mm step, run as separate processes,
# recorded, scored and plotted into runs/demo/. The full bounds of the paper scene are in
# paper-table2.yaml. Issue 7's demo ("move the box 0.5 m forward" as a goal, sent with
# `pivot move`) is goal-half-metre.yaml; it becomes the demo once goals succeed reliably (they
# do not yet: one run of two fell in the last cycle, see docs/PERFORMANCE.md).
name: demo
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0], friction: 0.5}
grasp: {height: 0.62, force: 25.0}
impedance: {mass: 10.0, damping: 300.0}
sequence:
  - {type: incline, axis: [3, -1, 0], angle_deg: 5, duration: 1, vertex: near_right}
  - {type: rotate, axis: [0, 0, 1], angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, axis: [3, -1, 0], angle_deg: -5, duration: 1, vertex: near_right}
  - {type: incline, axis: [3, 1, 0], angle_deg: -5, duration: 1, vertex: near_left}
  - {type: rotate, axis: [0, 0, 1], angle_deg: 15, duration: 3, vertex: near_left}
  - {type: incline, axis: [3, 1, 0], angle_deg: 5, duration: 1, vertex: near_left}
  - {type: step, distance: 0.05}
mode: lockstep
time_limit: 40
noise: {force_std: 0.5}
expect:
  fell: false
  plan.accepted: true
  control.final_phase: DONE
  box.displacement[0]: {min: 0.06}
  stepping.steps: 1
