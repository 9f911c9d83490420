# The estimator's must-show scene (issue 6): the paper's Table 2 run (paper-table2.yaml: the
# 0.2 x 0.35 x 1.2 m, 3 kg box grasped at 0.62 m with 25 N, six primitives about the near
# vertices, then one 50 mm step per foot) with wrist force noise std 1 N. The estimate is the
# last one of the run (after the cycle and the step): mass within 3 %, CoM horizontal within
# 1 cm (the box's CoM is its centre); the grasp offsets should be within 5 mm of the truth the
# summary measures (no absolute bound can say that here). These bounds do NOT all hold yet
# (exit 1): mass +1.5 % holds, the CoM x is -12.8 mm; in Bullet the hands carry the box off its
# vertex, which slides (estimator/pivot_estimator/README.md, "Accuracy in the Bullet paper scene").
name: paper-estimator
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0], friction: 0.5, com_offset: [0, 0, 0]}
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
noise: {force_std: 1.0}
expect:
  fell: false
  estimator.mass.estimate: {min: 2.91, max: 3.09}
  estimator.com.estimate[0]: {abs_max: 0.01}
  estimator.com.estimate[1]: {abs_max: 0.01}
  box.final_tilt_rad: {max: 0.1}
