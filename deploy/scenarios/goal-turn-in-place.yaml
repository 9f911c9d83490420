# Issue 7: "+30 deg of yaw in place" as a goal over the operator API, with the default
# tolerances (0.02 m, 0.05 rad). Turns of one sign about the near vertices cannot turn the box
# on the spot: to first order each primitive of beta moves the box centre by beta * dx/2
# sideways in the box frame, so a 30 deg turn of this 0.2 m deep box drifts it 5 cm to the left
# (4 cm with the second order), however the turn is split; near-vertex sequences that end within
# 2 cm park (a yaw swing of 52 deg, a corner swung back into the robot's legs). A turn about the
# far vertex diagonal to a near one drifts the box the other way, so the planner turns
# near_left 7.5 - far_right 15 - near_left 7.5 deg (PlannerOptions::far_vertex_turns; the far
# incline only 3 deg: at 4-5 deg it tilts the box out of the left arm's reach and the box was
# lost; pivot_geometry README, "Turn in place"). The gateway runs it as two cycles (near + far,
# then the finishing near turn, replanned from the measured pose), the controller's follow
# steps turn the robot after each, and the last cycle's step squares it up to the box.
# 25 Dec 2026, seed 1: 0.0159 m / 0.0380 rad by the truth. Over the simulator's noise seeds
# 1-10 (`pivot scenario THIS --out DIR --seeds 1-10 --jobs 2`) it holds on 3; 9 of 10 succeed
# by the hands' measurement, 5 of them 2.6-4.3 cm off by the truth (the box slides in the grasp;
# operator_gateway README).
name: goal-turn-in-place
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0], friction: 0.5}
grasp: {height: 0.62, force: 25.0}
goals:
  - {target: [0.38, 0.0, 0.5236]}
mode: lockstep
time_limit: 120
noise: {force_std: 0.5}
expect:
  fell: false
  goals_succeeded: 1
  goals[0].error_m: {max: 0.02}
  goals[0].error_yaw_rad: {max: 0.05}
  box.final_tilt_rad: {max: 0.1}
  box.max_body_contact_n: {max: 1.0}   # only the pads touch the box (no unsensed link)
