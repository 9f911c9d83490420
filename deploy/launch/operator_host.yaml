# The operator host of a multi-machine mesh (docs/deployment.md): the operator gateway, which
# plans the pivot sequences and serves the public API (DESIGN section 3). Operators send goals
# with `pivot move` from this host or any other (tcp_remote_operator.xml from another network).
#   ./pivot launch deploy/launch/operator_host.yaml --domain 7 --profile deploy/profiles/discovery/client.xml
#   ./pivot move 0.48 0 0 --domain 7 --profile deploy/profiles/discovery/client.xml
# Box flags: what the operator knows of the box at start (as robot_host.yaml's simulator).
name: operator_host
processes:
  - name: operator_gateway
    command: operator_gateway
    args: [--box-size, "0.2", "0.35", "1.2", --box-mass, "3", --box-pose, "0.38", "0", "0",
           --grasp-height, "0.62", --grasp-force, "25", --goal-time-limit, "600"]
    restart: on-failure
    max_restarts: 2
