# The estimator's second must-show scene (issue 6), in Bullet: a heavier box with its CoM off
# centre, the paper's Table 2 sequence and step pair, wrist force noise std 1 N. 4 kg (the
# paper's box is 3 kg) with the CoM 2 cm towards the near face and 1 cm to the left; the bounds
# are the must-show's (mass within 3 %, CoM horizontal within 1 cm, grasps within 5 mm of the
# truth) on the estimate after the first pivot cycle (summary estimator.after_first_cycle) and
# on the last one. These bounds do NOT all hold (exit 1), so this scene is not in `./pivot test`.
# 24 Dec 2026: after the first cycle mass +0.97 %, CoM 19.4 mm, grasps 45.6 / 11.3 mm
# (residual 5.7 sigma); last +1.05 %, 4.8 mm, 25.3 / 15.5 mm. The box also ends 3.8 cm beyond the plan in x
# (the controller asks the hands for the load of a centred CoM). The "grasps 3 cm off the nominal points" of the
# must-show cannot be set up in a scene: its keys are fixed (DESIGN §7) and the controller
# grasps at the plan's nominal points, so only the synthetic test has them
# (estimator/pivot_estimator/README.md, "Accuracy in Bullet: a heavier, off-centre box").
# Heavier still, the controller faults (contact force lost): 4.5 kg with (-0.03, 0.01), 5 kg
# with (-0.03, 0.02) or (-0.04, 0.02); a CoM towards the far face faults at 4 kg (0.02, 0.01).
name: heavy-offcentre
box: {size: [0.2, 0.35, 1.2], mass: 4.0, pose: [0.38, 0.0, 0.0], friction: 0.5, com_offset: [-0.02, 0.01, 0.0]}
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
  control.final_phase: DONE
  estimator.after_first_cycle.mass_error_fraction: {abs_max: 0.03}
  estimator.after_first_cycle.com_horizontal_error_m: {max: 0.01}
  estimator.after_first_cycle.grasp_offset_right_error_m: {max: 0.005}
  estimator.after_first_cycle.grasp_offset_left_error_m: {max: 0.005}
  estimator.mass_error_fraction: {abs_max: 0.03}
  estimator.com_horizontal_error_m: {max: 0.01}
  estimator.grasp_offset_right_error_m: {max: 0.005}
  estimator.grasp_offset_left_error_m: {max: 0.005}
  box.final_tilt_rad: {max: 0.1}
  # box.max_body_contact_n is not bounded here: the upright head touches the box's top in the
  # step pair (control README, known limits)
