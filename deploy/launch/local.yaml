# The one-machine mesh. It grows as the services land: control loop, estimator and operator
# gateway join here with their issues.
#   ./pivot launch deploy/launch/local.yaml        (Ctrl-C stops everything)
name: local
processes:
  # Robot I/O. Realtime here, so that the robot holds position (deadman) until a controller
  # commands it; tests and scenarios run it in lockstep.
  - name: robot
    command: hrp2_gateway
    args: [--mode, realtime]
    restart: on-failure
    max_restarts: 2
