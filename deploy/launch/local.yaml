# The whole mesh on one machine: robot I/O, the 200 Hz control loop, the estimator and the
# operator gateway (the roles of robot_host.yaml and operator_host.yaml together).
#   ./pivot launch deploy/launch/local.yaml --domain 7        (Ctrl-C stops everything)
#   ./pivot move 0.48 0 0 --domain 7                          (0.1 m ahead of the box's start)
# Lockstep, like `./pivot demo` and the scenes: the simulated robot steps when the controller has
# answered its state, so a loaded machine slows the run down instead of changing it. (Realtime,
# with the simulator at normal priority next to the other three on this 2-core machine, the
# `pivot move 0.48 0 0` above ABORTED on 24 Dec: "balance: static balancing point outside the
# support polygon", the box 15 cm to the left; robot_host.yaml is the realtime layout.)
name: local
processes:
  # Robot I/O: the Bullet HRP-2. In lockstep it waits for the controller's command to each state
  # (re-sending the waiting state every 200 ms). The box where the scenes put it; the operator
  # gateway is told the same.
  - name: robot
    command: hrp2_gateway
    args: [--mode, lockstep, --box-size, "0.2", "0.35", "1.2", --box-mass, "3", --box-pose, "0.38", "0", "0"]
    restart: on-failure
    max_restarts: 2
  # Its deadman rule for a lockstep robot (0.5 s of silence: services/pivot_control README).
  - name: control
    command: pivot_control
    restart: on-failure
    max_restarts: 3
    start_delay: 0.5
  - name: estimator
    command: pivot_estimator
    required: false
    restart: always
    max_restarts: 5
    start_delay: 0.5
  - name: operator_gateway
    command: operator_gateway
    args: [--box-size, "0.2", "0.35", "1.2", --box-mass, "3", --box-pose, "0.38", "0", "0",
           --grasp-height, "0.62", --grasp-force, "25", --goal-time-limit, "600"]
    restart: on-failure
    max_restarts: 2
    start_delay: 0.5
