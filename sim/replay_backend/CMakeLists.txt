# pivot_sim_replay: RobotBackend playing back a recorded robot-state stream (MCAP).
add_library(pivot_sim_replay STATIC src/replay_backend.cc)
target_include_directories(pivot_sim_replay PUBLIC include)
target_link_libraries(pivot_sim_replay PUBLIC pivot_robot_backend PRIVATE pivot_mcap pivot_idl pivot_robot_model pivot_robot_msgs)
pivot_strict(pivot_sim_replay)

pivot_test(sim_replay_backend_test SOURCES test/replay_backend_test.cc
  LIBS pivot_sim_replay pivot_mcap pivot_idl LABELS sim TIMEOUT 60)
