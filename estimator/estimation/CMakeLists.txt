# pivot_estimation: Ceres identification of a pivoted box's mass, CoM and grasp offsets
# (DESIGN §6, paper eqs. (3)-(4)). Eigen + Ceres only; no DDS types. The DDS process
# estimator/pivot_estimator wraps it.
add_library(pivot_estimation
  src/model.cc
  src/estimator.cc)
target_include_directories(pivot_estimation PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pivot_estimation PUBLIC Eigen3::Eigen Ceres::ceres pivot_pivot_geometry)
pivot_strict(pivot_estimation)

# Synthetic pivot data from rigid-body truth (tests and benchmark only).
add_library(pivot_estimation_synthetic STATIC test/synthetic.cc)
target_include_directories(pivot_estimation_synthetic PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/test>)
target_link_libraries(pivot_estimation_synthetic PUBLIC pivot_estimation)
pivot_strict(pivot_estimation_synthetic)

pivot_test(estimation_residuals_test
  SOURCES test/residuals_test.cc
  LIBS pivot_estimation pivot_estimation_synthetic
  LABELS unit TIMEOUT 60)
pivot_test(estimation_estimator_test
  SOURCES test/estimator_test.cc
  LIBS pivot_estimation pivot_estimation_synthetic
  LABELS unit TIMEOUT 120)

add_executable(bench_estimation bench/bench_estimation.cc)
target_link_libraries(bench_estimation PRIVATE pivot_estimation pivot_estimation_synthetic
  benchmark::benchmark)
pivot_strict(bench_estimation)
