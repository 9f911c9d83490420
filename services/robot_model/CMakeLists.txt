add_library(pivot_robot_model
  src/model.cc
  src/kinematics.cc
  src/ik.cc)
target_include_directories(pivot_robot_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pivot_robot_model PUBLIC Eigen3::Eigen PRIVATE PkgConfig::URDFDOM tinyxml2::tinyxml2)
target_compile_definitions(pivot_robot_model PRIVATE
  PIVOT_ROBOT_MODEL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
pivot_strict(pivot_robot_model)

pivot_test(robot_model_test
  SOURCES test/robot_model_test.cc
  LIBS pivot_robot_model
  LABELS robot_model
  TIMEOUT 60)
pivot_test(robot_model_ik_test
  SOURCES test/robot_model_ik_test.cc
  LIBS pivot_robot_model
  LABELS robot_model
  TIMEOUT 60)
# Own executable: it replaces the global operator new to count allocations.
pivot_test(robot_model_alloc_test
  SOURCES test/robot_model_alloc_test.cc
  LIBS pivot_robot_model pivot_allocation_counter
  LABELS robot_model
  TIMEOUT 60)

add_executable(bench_robot_model bench/bench_robot_model.cc)
target_link_libraries(bench_robot_model PRIVATE pivot_robot_model benchmark::benchmark)
pivot_strict(bench_robot_model)
