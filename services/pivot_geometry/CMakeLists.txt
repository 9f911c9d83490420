# pivot_pivot_geometry: rigid-body geometry of pivoting a box (paper §3, Table 2) and the
# pivot-sequence planner core. Eigen only; no DDS types.
add_library(pivot_pivot_geometry
  src/box_geometry.cc
  src/pivot_motion.cc
  src/pivot_planner.cc)
target_include_directories(pivot_pivot_geometry PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pivot_pivot_geometry PUBLIC Eigen3::Eigen)
pivot_strict(pivot_pivot_geometry)

pivot_test(pivot_geometry_motion_test
  SOURCES test/pivot_motion_test.cc
  LIBS pivot_pivot_geometry
  LABELS unit TIMEOUT 60)
pivot_test(pivot_geometry_planner_test
  SOURCES test/pivot_planner_test.cc
  LIBS pivot_pivot_geometry
  LABELS unit TIMEOUT 60)

add_executable(bench_pivot_geometry bench/bench_pivot_geometry.cc)
target_link_libraries(bench_pivot_geometry PRIVATE pivot_pivot_geometry benchmark::benchmark)
pivot_strict(bench_pivot_geometry)
