# The operator gateway (issue 7) on its own host, next to a mesh started elsewhere
# (deploy/launch/local.yaml or a `pivot scenario`). Box flags: what the operator knows of the
# box at start (the paper's box where the scenes put it).
#   ./pivot launch deploy/launch/operator.yaml --domain N
#   ./pivot move 0.88 0 0 --domain N            (0.5 m ahead of the box's start)
name: operator
processes:
  - name: operator_gateway
    command: operator_gateway
    args: [--box-size, "0.2", "0.35", "1.2", --box-mass, "3", --box-pose, "0.38", "0", "0",
           --grasp-height, "0.62", --grasp-force, "25", --goal-time-limit, "600"]
    restart: on-failure
    max_restarts: 2
