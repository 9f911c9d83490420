# Another box and grasp: 0.18 x 0.32 x 1.1 m, 2 kg, grasped at 0.60 m (not the paper's 0.62 m),
# Table 2 then one 50 mm step pair; the bounds of paper-table2.
name: other-box
box: {size: [0.18, 0.32, 1.1], mass: 2.0, pose: [0.37, 0.0, 0.0], friction: 0.5}
grasp: {height: 0.60, force: 25.0}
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
  box.error_vs_plan[0]: {abs_max: 0.01}
  box.displacement[0]: {min: 0.06}
  box.error_vs_plan[1]: {abs_max: 0.01}
  box.final[2]: {abs_max: 0.01745}
  contact_force.right.settle_time_s: {max: 1.0}
  contact_force.left.settle_time_s: {max: 1.0}
  contact_force.right.min_manip_n: {min: 10}
  contact_force.left.min_manip_n: {min: 10}
  contact_force.right.recover_time_s: {max: 1.0}
  contact_force.left.recover_time_s: {max: 1.0}
  balance.max_ps_error_m: {max: 0.01}
  stepping.steps: 1
  stepping.min_com_margin_m: {min: 0.01}
  stepping.max_hand_error_m: {max: 0.005}
  box.final_tilt_rad: {max: 0.1}
  box.max_body_contact_n: {max: 1.0}   # only the pads touch the box (no unsensed link)
