# Preemption (DESIGN §3): a goal 0.5 m ahead is running when a second goal (0.2 m ahead) arrives
# at t = 12 s, mid-primitive of its first pivot cycle. The first must end CANCELED, the robot
# hold the box and stand, and the second must run from the box pose measured then and SUCCEED.
name: goal-preempt
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0], friction: 0.5}
grasp: {height: 0.62, force: 25.0}
goals:
  - {target: [0.88, 0.0, 0.0]}
  - {target: [0.58, 0.0, 0.0], preempt_at: 12.0}
mode: lockstep
time_limit: 200
noise: {force_std: 0.5}
expect:
  fell: false
  goals_total: 2
  goals[0].status: CANCELED
  goals[1].status: SUCCEEDED
  goals[1].error_m: {max: 0.02}
  goals[1].error_yaw_rad: {max: 0.05}
  box.final_tilt_rad: {max: 0.1}
  box.max_body_contact_n: {max: 1.0}   # only the pads touch the box (no unsensed link)
