# The robot host of a multi-machine mesh (docs/deployment.md): robot I/O, the 200 Hz control
# loop and the estimator, next to the robot. Pick the discovery with the profile:
#   ./pivot launch deploy/launch/robot_host.yaml --domain 7 --profile deploy/profiles/discovery/client.xml
# (Discovery Server; unicast_peers.xml for fixed peers; a role profile of make_pki.sh for
# DDS Security). The operator host runs deploy/launch/operator_host.yaml on the same domain.
name: robot_host
processes:
  # Robot I/O: the Bullet HRP-2 here (a hardware backend on the real robot). Realtime: the
  # robot holds position (deadman) until a controller commands it. The box where the scenes put
  # it; operator_host.yaml's operator_gateway is told the same.
  - name: robot
    command: hrp2_gateway
    args: [--mode, realtime, --box-size, "0.2", "0.35", "1.2", --box-mass, "3", --box-pose, "0.38", "0", "0"]
    restart: on-failure
    max_restarts: 2
  # The controller keeps its lockstep deadman rule (0.5 s of silence, services/pivot_control)
  # here: the simulated realtime robot at normal priority stalls for 0.2-0.6 s on a loaded
  # 2-core machine, which the realtime rule (3 periods, sticky) would turn into faults. A real
  # robot's host, with a hard real-time robot I/O, passes `args: [--robot-mode, realtime]`.
  - name: control
    command: pivot_control
    restart: on-failure
    max_restarts: 3
    start_delay: 0.5
  # Control goes on with the last estimate if the estimator dies; the launcher restarts it.
  - name: estimator
    command: pivot_estimator
    required: false
    restart: always
    max_restarts: 5
    start_delay: 0.5
