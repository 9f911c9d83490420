# pivot_sim_bullet: the Bullet (float64) implementation of pivot::sim::RobotBackend.
add_library(pivot_sim_bullet STATIC src/bullet_backend.cc src/servo_constraint.cc src/urdf_tree.cc)
target_include_directories(pivot_sim_bullet PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(pivot_sim_bullet PUBLIC pivot_robot_backend
                                       PRIVATE PkgConfig::BULLET PkgConfig::URDFDOM Eigen3::Eigen)
target_compile_definitions(pivot_sim_bullet PRIVATE PIVOT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
pivot_strict(pivot_sim_bullet)

set(_sim_bullet_test_libs pivot_sim_bullet Eigen3::Eigen)
set(_sim_bullet_test_defs "")
if(TARGET pivot_robot_model)
  list(APPEND _sim_bullet_test_libs pivot_robot_model)
  set(_sim_bullet_test_defs PIVOT_HAVE_ROBOT_MODEL=1)
endif()

foreach(_t standing box determinism model)
  pivot_test(sim_bullet_${_t}_test SOURCES test/${_t}_test.cc
    LIBS ${_sim_bullet_test_libs} LABELS sim TIMEOUT 120)
  target_compile_definitions(sim_bullet_${_t}_test PRIVATE ${_sim_bullet_test_defs})
endforeach()

add_executable(bench_sim_bullet bench/bench_sim_bullet.cc)
target_link_libraries(bench_sim_bullet PRIVATE pivot_sim_bullet benchmark::benchmark)
pivot_strict(bench_sim_bullet)
