# "Move the box 0.1 m straight ahead" over the operator API (the goal of the deployment and
# fault tests): a shorter goal than goal-half-metre.yaml, so that the two robots of
# tests/multi_robot carry out different goals at once (robot `beta` runs this scene while robot
# `alpha` runs goal-half-metre).
name: goal-tenth-metre
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0], friction: 0.5}
grasp: {height: 0.62, force: 25.0}
goals:
  - {target: [0.48, 0.0, 0.0]}
mode: lockstep
time_limit: 180
noise: {force_std: 0.5}
expect:
  fell: false
  goals_succeeded: 1
  goals[0].error_m: {max: 0.02}
  goals[0].error_yaw_rad: {max: 0.05}
  box.final_tilt_rad: {max: 0.1}
  box.max_body_contact_n: {max: 1.0}   # only the pads touch the box (no unsensed link)
