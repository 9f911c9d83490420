# pivot_control: the control loop process (DDS adapter of services/control_loop).
add_library(pivot_control_plan STATIC plan_messages.cc state_deadman.cc estimate_messages.cc)
target_include_directories(pivot_control_plan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pivot_control_plan PUBLIC pivot_control_loop pivot_idl)
pivot_strict(pivot_control_plan)

add_executable(pivot_control_service pivot_control.cc)
set_target_properties(pivot_control_service PROPERTIES OUTPUT_NAME pivot_control)
target_link_libraries(pivot_control_service PRIVATE pivot_control_plan pivot_mesh pivot_robot_msgs
  pivot_robot_model CLI11::CLI11 spdlog::spdlog)
pivot_strict(pivot_control_service)

# The controller's own deadman on the robot state stream, with an injected clock.
pivot_test(pivot_control_deadman_test SOURCES test/state_deadman_test.cc
  LIBS pivot_control_plan LABELS control TIMEOUT 60)

# The object estimate's conversion and its step schedule (lockstep-repeatable application).
pivot_test(pivot_control_estimate_test SOURCES test/estimate_messages_test.cc
  LIBS pivot_control_plan LABELS control TIMEOUT 60)
