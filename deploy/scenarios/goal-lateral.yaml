# Issue 7: "move the box 0.3 m ahead and 0.15 m to the left" as a goal over the operator API. The
# planner turns the box towards the goal (about 38 deg in the first cycles), walks it and turns it
# back; the robot follows with turning steps, and every cycle is replanned from the measured pose.
# NOT MET, so not in goal_scenario_test: it ends 3.1 cm / 0.20 rad off and is ABORTED. The
# outcome flips with the stepper's timing: with the CoM shifts slowed to a 0.3 m/s^2 peak (tried
# 2026-12-21, not kept: it made other goals fail) it SUCCEEDED (7.6 mm / 0.018 rad, 25 steps);
# at 0.36 it ended 1.1 cm / 0.11 rad off, 2 cm past the target, and the forward-only planner
# refused the correction (ABORTED). On e1b9bb4 (21 Dec) the gateway even reported SUCCEEDED
# (hands' measurement 0.680, 0.159, 0.002) while in truth, at the end of the last primitive, the
# box was pulled 18 cm back towards the robot and tilted 20 deg; the robot stepped twice,
# released, and the box toppled (truth 11 cm off). Since then the controller faults when the
# hands' vertical load is more than two box weights off the plan (it was 45-56 N down against
# +29 N wanted): the same run now ends ABORTED in its last cycle (truth 18 cm / 0.12 rad off).
# 23 Dec, with the grasp settling on the forces' mean from the start (5a9668d, not kept): ABORTED
# in its second cycle on the same vertical-load check (0.30 m / 0.37 rad off by truth). With that
# rule only after 3 s (6289805): SUCCEEDED by the hands' measurement (7 mm / 0.005 rad), 2.16 cm /
# 0.001 rad off by truth: 1.6 mm outside the bound. On d6441d8 (23 Dec, the object estimate in the
# loop) ABORTED again in cycle 7 on the vertical-load check, 5 mm from the target by the hands but
# 18 cm / 0.12 rad off by truth: the robot faced 0.324 rad while the cycle turned the box from
# 0.228 to 0 rad, the left hand ended 0.45 m ahead and 0.21 m out of the mid-feet frame, the
# waist went 18 cm back to reach it, and the box turned 20 deg in the grasp about the pad line
# (its bottom swung 18 cm towards the robot; the pads, and so the hands' measurement, did not
# move). Tried, not kept: the gateway turning the robot first when a cycle would take the box
# more than 16 deg off its heading (to the middle of the cycle's yaw range): the run took
# another course and ABORTED in cycle 7 on a grasp that never settled, 4.6 cm / 0.03 rad off by
# truth; in cycle 6 the incline back had left the box 6 deg tilted in the grasp, which the
# levelled rest measurement does not see. 23 Dec (7e413a7), three runs of one binary: SUCCEEDED
# 1.41 cm / 0.008 rad, SUCCEEDED 2.16 cm / 0.001 rad (outside the bound) and ABORTED 18 cm: goal
# runs do not repeat exactly (operator_gateway README), these runs part at the first swing of
# the first cycle's step. The pads turn up to 0.26 / 0.32 rad against their targets (summary
# `hands`): the arms are out of reach in the turned stances (control README, known limits).
# Since plans are made from the status at a grid point (operator_gateway README), the run
# repeats: it ABORTED in its second cycle (vertical-load check, 0.317 m / 0.434 rad off by
# truth), the waist dropping 2 cm at the cycle's start and the robot swaying. With the waist
# height target handed over between plans (operator_gateway README, "goal-lateral's second
# cycle") it gets through six cycles; the seventh turns the box -22 deg on the spot, which
# moves it back towards the robot, Bullet pulls it 10 cm back unseen by the hands, and the
# eighth cycle's grasp does not settle: ABORTED, the box turned 92 deg. Tried 23-24 Dec, not
# kept (each ABORTED on another course): no backward rotation about near_left in the planner
# (cycle 6, contact lost at 34 deg of yaw); backward rotations of at most 5 deg (a replan refused:
# target 2 cm behind the near face) or none (no sequence from the fifth cycle's pose); planning
# every cycle but the last to 4 or 6 cm short of the target along its heading (cycle 2-3, grasp
# not settled / contact lost); a step before each cycle that puts the robot back at its stand-off
# when it is 2 or 3 cm off (p_s outside the support polygon / a replan refused). The same -30 deg
# turn in place that cycle 7 needs works from the start stance (0.046 m / 0.048 rad off, like
# the +30 deg of goal-turn-in-place): in cycle 7 the box stood 0.44 m ahead of the waist
# against 0.39 at the start.
name: goal-lateral
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0], friction: 0.5}
grasp: {height: 0.62, force: 25.0}
goals:
  - {target: [0.68, 0.15, 0.0]}
mode: lockstep
time_limit: 300
noise: {force_std: 0.5}
expect:
  fell: false
  goals_succeeded: 1
  goals[0].error_m: {max: 0.02}
  goals[0].error_yaw_rad: {max: 0.05}
  box.final_tilt_rad: {max: 0.1}
