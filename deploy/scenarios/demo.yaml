# `./pivot demo`: the product's job. The operator says "move this box 0.5 m straight ahead"
# (`pivot move 0.88 0 0`, sent over the operator API); operator_gateway plans it as about ten
# pivot cycles (incline onto a near corner, turn, set down, the other corner, step after the
# box), each replanned from the box pose the controller measures through the hands. Runs as
# separate processes, recorded, scored against the simulator's truth and plotted into
# runs/demo/. The paper's own sequence with its full bounds is paper-table2.yaml.
name: demo
box: {size: [0.2, 0.35, 1.2], mass: 3.0, pose: [0.38, 0.0, 0.0], friction: 0.5}
grasp: {height: 0.62, force: 25.0}
impedance: {mass: 10.0, damping: 300.0}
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
