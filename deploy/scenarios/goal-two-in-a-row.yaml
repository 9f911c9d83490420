# Issue 7: two goals in a row over the operator API, each sent with `pivot move` once the one
# before has ended: 0.2 m ahead, then another 0.2 m.
name: goal-two-in-a-row
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0], friction: 0.5}
grasp: {height: 0.62, force: 25.0}
goals:
  - {target: [0.58, 0.0, 0.0]}
  - {target: [0.78, 0.0, 0.0]}
mode: lockstep
time_limit: 300
noise: {force_std: 0.5}
expect:
  fell: false
  goals_succeeded: 2
  goals[0].error_m: {max: 0.02}
  goals[1].error_m: {max: 0.02}
  goals[1].error_yaw_rad: {max: 0.05}
  box.final_tilt_rad: {max: 0.1}
  box.max_body_contact_n: {max: 1.0}   # only the pads touch the box (no unsensed link)
