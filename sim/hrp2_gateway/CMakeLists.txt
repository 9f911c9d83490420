# hrp2_gateway: robot I/O process over DDS; hold_commander: the simplest controller, for
# tests and benchmarks of the gateway.
add_executable(hrp2_gateway hrp2_gateway.cc)
target_link_libraries(hrp2_gateway PRIVATE pivot_mesh pivot_sim_bullet pivot_sim_replay pivot_robot_msgs)
pivot_strict(hrp2_gateway)

add_executable(hold_commander hold_commander.cc)
target_link_libraries(hold_commander PRIVATE pivot_mesh pivot_robot_backend)
pivot_strict(hold_commander)
