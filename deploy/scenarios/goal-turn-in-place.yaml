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
# steps turn the robot after each. 24 Dec 2026, seed 1: 0.0161 m / 0.0392 rad by the truth.
# Over the simulator's noise seeds 1-5 it holds on 2 (seed 2: a balance fault in the last follow
# step with the box 1.8 cm from the target; seeds 4 and 5 end 0.052 rad / 5 cm off by the truth
# while the hands measured the box within the tolerance).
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
