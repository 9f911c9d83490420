# The estimator's second must-show scene (issue 6), in Bullet: a heavier box with its CoM off
# centre, the paper's Table 2 sequence and step pair, wrist force noise std 1 N. 4 kg (the
# paper's box is 3 kg) with the CoM 2 cm towards the near face and 1 cm to the left; the bounds
# are the must-show's (mass within 3 %, CoM horizontal within 1 cm, grasps within 5 mm of the
# truth), on the last estimate, which is what summary.json holds. These bounds do NOT all hold
# (exit 1: the grasps), so this scene is not in `./pivot test`. 24 Dec 2026: last estimate mass
# +0.9 %, CoM 4.4 mm, grasps 24.0 / 11.0 mm; after the first pivot cycle (`estimator_offline
# DIR/run.mcap`) +0.9 %, 20.7 mm, 43.7 / 12.9 mm. The box also ends 3.6 cm beyond the plan in x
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
  estimator.mass.estimate: {min: 3.88, max: 4.12}
  estimator.com.estimate[0]: {min: -0.03, max: -0.01}
  estimator.com.estimate[1]: {min: 0.0, max: 0.02}
  # The grasp truth is the nominal point within 0.5 mm along the face and in height (the pads
  # sit 5 mm into the faces across them), so these say "within 5 mm of the truth".
  estimator.grasp_offset_right.estimate[0]: {abs_max: 0.005}
  estimator.grasp_offset_right.estimate[2]: {abs_max: 0.005}
  estimator.grasp_offset_left.estimate[0]: {abs_max: 0.005}
  estimator.grasp_offset_left.estimate[2]: {abs_max: 0.005}
  box.final_tilt_rad: {max: 0.1}
