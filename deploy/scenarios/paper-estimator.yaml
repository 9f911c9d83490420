# The estimator's must-show scene (issue 6): the paper's Table 2 run (paper-table2.yaml: the
# 0.2 x 0.35 x 1.2 m, 3 kg box grasped at 0.62 m with 25 N, six primitives about the near
# vertices, then one 50 mm step per foot) with wrist force noise std 1 N. The must-show bounds
# the estimate after the first full pivot cycle (summary estimator.after_first_cycle: the first
# estimate at the first PHASE_STEP sample): mass within 3 %, CoM horizontal within 1 cm, grasp
# offsets within 5 mm of the truth the summary measures; the last estimate (after the step)
# gets the same bounds. These do NOT all hold (exit 1), 24 Dec 2026: after the cycle mass
# +1.42 %, CoM 27.7 mm, grasps 44.8 / 16.0 mm (residual 5.4 sigma: the model does not fit);
# last +1.43 %, 12.0 mm, 27.6 / 1.7 mm. In Bullet the hands carry the box off its vertex, which
# slides, and the pads turn on the faces (estimator/pivot_estimator/README.md, "Accuracy in the
# Bullet paper scene").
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
  estimator.after_first_cycle.mass_error_fraction: {abs_max: 0.03}
  estimator.after_first_cycle.com_horizontal_error_m: {max: 0.01}
  estimator.after_first_cycle.grasp_offset_right_error_m: {max: 0.005}
  estimator.after_first_cycle.grasp_offset_left_error_m: {max: 0.005}
  estimator.mass_error_fraction: {abs_max: 0.03}
  estimator.com_horizontal_error_m: {max: 0.01}
  estimator.grasp_offset_right_error_m: {max: 0.005}
  estimator.grasp_offset_left_error_m: {max: 0.005}
  box.final_tilt_rad: {max: 0.1}
  box.max_body_contact_n: {max: 1.0}   # only the pads touch the box (no unsensed link)
