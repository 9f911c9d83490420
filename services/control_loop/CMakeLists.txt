# pivot_control_loop: the robot-I/O side of the 200 Hz loop (force averages, leg odometry,
# status record) around PivotController, without DDS. Used by the pivot_control process and by
# the physics closed-loop test, benchmark and tuning tool.
add_library(pivot_control_loop STATIC src/control_loop.cc)
target_include_directories(pivot_control_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pivot_control_loop PUBLIC pivot_control pivot_robot_backend)
pivot_strict(pivot_control_loop)

add_executable(closed_loop_run tools/closed_loop_run.cc)
# pivot_operator (DDS-free) for --goal: the operator gateway's own cycle slicing.
target_link_libraries(closed_loop_run PRIVATE pivot_control_loop pivot_sim_bullet pivot_operator CLI11::CLI11)
pivot_strict(closed_loop_run)

# Own executable: counts global operator new calls (pivot_allocation_counter).
pivot_test(control_loop_physics_test SOURCES test/physics_loop_test.cc
  LIBS pivot_control_loop pivot_sim_bullet pivot_allocation_counter LABELS control TIMEOUT 300)
