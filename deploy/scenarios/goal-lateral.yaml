# Issue 7: "move the box 0.3 m ahead and 0.15 m to the left" as a goal over the operator API,
# with the default tolerances (goal_scenario_test, domain 59). The planner turns the box about
# 27 deg towards the target (its waddle sways 20-35 deg), walks it and turns it back; the robot
# follows with turning steps, and every cycle is replanned from the measured pose. Because the
# plan heads the box off the goal's yaw, the gateway runs one primitive per cycle
# (ExecutiveOptions::off_axis_yaw_rad), and its last cycle is the planner's finishing turn about
# the trailing near vertex, which may take the near face back (pivot_geometry README).
# 24 Dec: SUCCEEDED in 13 cycles, 0.0133 m / 0.039 rad off by truth (sim 164 s).
# History, in short (operator_gateway README has the details): with two primitives per cycle it
# never held. Runs SUCCEEDED only by luck of the stepper's timing (7.6 mm, or 2.16 cm by truth
# with the hands' measurement 7 mm off), and otherwise lost the box in a late cycle: the
# hand-measured pose drifted 2-5 cm from the truth in the turned cycles (the box turned in the
# grasp about the pad line, control README "Known limits"), a cycle turned the box on the spot
# and Bullet pulled it 10-18 cm back unseen, and the next grasp did not settle, or the last
# replan was refused (target 2-4 cm behind the near face). Tried and not kept before 24 Dec:
# slower CoM shifts, the grasp settling on the forces' mean, turning the robot first, no or
# shorter backward rotations in the planner, planning short of the target, a realigning step
# per cycle, handing the whole reference robot over between plans. Tried 24 Dec, not kept: pad
# torsional friction in Bullet (0.02 m; closed_loop_run still lost the box in cycle 4), the
# robot stepping to the middle of the next primitive's yaw sweep (faulted in the last or fourth
# cycle), two-primitive cycles with the finishing turn (the box toppled at the end).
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
  box.max_body_contact_n: {max: 1.0}   # only the pads touch the box (no unsensed link)
