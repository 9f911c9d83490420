# pivot_robot_backend: plain-C++ robot I/O interface (RobotBackend), sample types and the
# CommandGuard safety filter. No DDS, no physics engine.
add_library(pivot_robot_backend STATIC src/robot_backend.cc src/command_guard.cc)
target_include_directories(pivot_robot_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
pivot_strict(pivot_robot_backend)

pivot_test(sim_robot_backend_test
  SOURCES test/command_guard_test.cc test/robot_backend_test.cc
  LIBS pivot_robot_backend
  LABELS unit TIMEOUT 60)
