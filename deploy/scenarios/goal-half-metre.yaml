# Issue 7: "move the box 0.5 m straight ahead" as a goal over the operator API. The scene runs
# operator_gateway with the mesh and sends the goal with `pivot move`; the gateway plans, runs one
# pivot cycle per plan and replans from the box pose the controller measures through the hands.
name: goal-half-metre
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0], friction: 0.5}
grasp: {height: 0.62, force: 25.0}
goals:
  - {target: [0.88, 0.0, 0.0]}
mode: lockstep
time_limit: 300
noise: {force_std: 0.5}
expect:
  fell: false
  goals_succeeded: 1
  goals[0].error_m: {max: 0.02}
  goals[0].error_yaw_rad: {max: 0.05}
  box.final_tilt_rad: {max: 0.1}
  box.max_body_contact_n: {max: 1.0}   # only the pads touch the box (no unsensed link)
