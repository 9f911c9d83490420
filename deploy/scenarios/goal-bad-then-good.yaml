# Issue 7's bad goals through the operator API, then a good one: a NaN target, a target 50 m
# away and a negative tolerance are each REJECTED with a reason and nothing moves; the goal
# after them (0.2 m ahead) still SUCCEEDS, on the simulator's truth. 300 s of sim time: that goal
# usually ends in 60-100 s, but a clean-clone CI run wandered (an unplanned 12 deg turn in one
# cycle) and was 9 mm / 0.051 rad from the target when 200 s ran out.
name: goal-bad-then-good
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0], friction: 0.5}
grasp: {height: 0.62, force: 25.0}
goals:
  - {target: [.nan, 0.0, 0.0]}
  - {target: [50.0, 0.0, 0.0]}
  - {target: [0.58, 0.0, 0.0], position_tolerance: -0.01}
  - {target: [0.58, 0.0, 0.0]}
mode: lockstep
time_limit: 300
noise: {force_std: 0.5}
expect:
  fell: false
  goals_total: 4
  goals_succeeded: 1
  goals[0].status: REJECTED
  goals[1].status: REJECTED
  goals[2].status: REJECTED
  goals[3].status: SUCCEEDED
  goals[3].error_m: {max: 0.02}
  goals[3].error_yaw_rad: {max: 0.05}
  box.final_tilt_rad: {max: 0.1}
  box.max_body_contact_n: {max: 1.0}   # only the pads touch the box (no unsensed link)
