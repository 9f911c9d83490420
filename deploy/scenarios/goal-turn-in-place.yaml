# Issue 7: "+30 deg of yaw in place" as a goal over the operator API. Turns of one sign about
# the near vertices cannot turn the box on the spot: to first order each primitive of beta
# moves the box centre by beta * dx/2 sideways in the box frame, so a 30 deg turn of this 0.2 m
# deep box drifts it 5 cm to the left (4 cm with the second order), however the turn is split.
# Sequences with turns of both signs that end within 2 cm exist, but they park: a search over
# 4-6 alternating near_right / near_left primitives (|beta| <= 15 deg on a 2.5 deg grid, 24 Dec)
# found the best at 1.2 mm (near_right -12.5, near_left +15, near_right +12.5, near_left +12.5,
# near_right +15, near_left -12.5 deg); of all that end within 6 mm the least yaw swing is
# 52.5 deg (-12.5 ... +40 deg) and the least excursion 8.3 cm out and back, which the
# near-vertex gait can only do by swinging a corner back into the robot's legs. So the goal asks for
# 6 cm: the planner then takes the two-primitive turn (first about near_left, which moves the
# box away from the robot; the other order tipped the robot over at 16 s), and the controller's
# follow step moves the robot after it. With the default 2 cm (tried 23 Dec) the planner's first
# plan parks (forward 9 cm, turn, back 9 cm); after the forward cycle the replan is refused
# (target behind the near face). Letting replans walk back (not kept: pivot_geometry README)
# ended in cycle 2 with the box caught on the robot and toppled. Tried 24 Dec, not kept: turning
# about near_left and the diagonally opposite far_right (first order, their drifts cancel). As an
# explicit sequence (+15 deg each, no step between) the box ended 2.9 cm from its start, 3 cm
# off the plan's 1.4 cm, but the pads were 0.32 / 0.60 rad off their targets and the right force
# fell to 6.5 N; as a planner candidate (4.4 / 10.6 / 10.6 / 4.4 deg, closed_loop_run --goal
# 0.38 0 0.5236) the far_right incline tilted the box away from a left arm at its reach, a
# corner met the floor, the box turned 15 deg in the grasp and was lost in cycle 1.
name: goal-turn-in-place
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0], friction: 0.5}
grasp: {height: 0.62, force: 25.0}
goals:
  - {target: [0.38, 0.0, 0.5236], position_tolerance: 0.06}
mode: lockstep
time_limit: 120
noise: {force_std: 0.5}
expect:
  fell: false
  goals_succeeded: 1
  goals[0].error_m: {max: 0.06}
  goals[0].error_yaw_rad: {max: 0.05}
  box.final_tilt_rad: {max: 0.1}
