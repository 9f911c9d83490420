# pivot_control: the algorithms of the 200 Hz pivoting control loop (paper §3-§5): force
# averaging, impedance grasp (eqs. 1-2), static balance (eqs. 5-6), whole-body IK, resolved
# momentum stepping, and the pivot state machine. Plain C++ on Eigen; no DDS types.
# The controller's phase enum alone (header only), for processes that follow the controller.
add_library(pivot_control_phase INTERFACE)
target_include_directories(pivot_control_phase INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)

add_library(pivot_control
  src/force_averager.cc
  src/impedance_grasp.cc
  src/support_polygon.cc
  src/static_balance.cc
  src/whole_body_ik.cc
  src/arm_reach.cc
  src/momentum_stepper.cc
  src/pivot_controller.cc)
target_include_directories(pivot_control PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pivot_control PUBLIC pivot_robot_model pivot_pivot_geometry Eigen3::Eigen pivot_control_phase)
pivot_strict(pivot_control)

pivot_test(control_force_impedance_test
  SOURCES test/force_impedance_test.cc
  LIBS pivot_control pivot_allocation_counter LABELS control TIMEOUT 60)
pivot_test(control_balance_test
  SOURCES test/balance_test.cc
  LIBS pivot_control pivot_allocation_counter LABELS control TIMEOUT 60)
pivot_test(control_wbik_stepper_test
  SOURCES test/wbik_stepper_test.cc
  LIBS pivot_control pivot_allocation_counter LABELS control TIMEOUT 60)
pivot_test(control_arm_reach_test
  SOURCES test/arm_reach_test.cc
  LIBS pivot_control LABELS control TIMEOUT 60)
pivot_test(control_controller_test
  SOURCES test/controller_test.cc
  LIBS pivot_control pivot_allocation_counter LABELS control TIMEOUT 60)
# Own executable: replaces the global operator new to count allocations.
pivot_test(control_alloc_test
  SOURCES test/alloc_test.cc
  LIBS pivot_control pivot_allocation_counter LABELS control TIMEOUT 60)

# Benchmark (not a CTest test): build/bin/bench_control
add_executable(bench_control bench/bench_control.cc)
target_link_libraries(bench_control PRIVATE pivot_control benchmark::benchmark)
pivot_strict(bench_control)
