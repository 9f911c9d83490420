# The lockstep mesh the Cyclone tests run (mesh_fixture.cc builds the same list), for trying
# the Cyclone programs by hand:
#   ./pivot --domain 70 launch tests/cyclone_client/mesh.yaml      (Ctrl-C stops everything)
#   build/bin/cyclone_move_client --domain 70 my-goal-1 0.48 0 0
name: cyclone-interop
processes:
  - name: hrp2_gateway
    command: hrp2_gateway
    args: [--mode, lockstep, --seed, "1", --name, hrp2_gateway]
  - name: pivot_control
    command: pivot_control
    args: [--name, pivot_control]
  - name: pivot_estimator
    command: pivot_estimator
    args: [--name, pivot_estimator]
  - name: operator_gateway
    command: operator_gateway
    args: [--name, operator_gateway]
