# pivot_estimator: the DDS process around estimator/estimation (DESIGN §6).
# pivot_estimator_core: plain-C++ adapter, step joiner and pipeline (no DDS types);
# pivot_estimator_idl: IDL <-> plain conversions; pivot_estimator: the executable.
add_library(pivot_estimator_core STATIC
  src/sample_adapter.cc
  src/step_joiner.cc
  src/pipeline.cc)
target_include_directories(pivot_estimator_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pivot_estimator_core PUBLIC pivot_estimation pivot_robot_model)
pivot_strict(pivot_estimator_core)

add_library(pivot_estimator_idl STATIC src/idl_conversions.cc)
target_link_libraries(pivot_estimator_idl PUBLIC pivot_estimator_core pivot_idl)
pivot_strict(pivot_estimator_idl)

add_executable(pivot_estimator src/pivot_estimator_main.cc)
target_link_libraries(pivot_estimator PRIVATE pivot_estimator_idl pivot_mesh)
pivot_strict(pivot_estimator)

# Synthetic pivot runs through the robot's kinematics (unit tests, tests/estimator_process).
add_library(pivot_estimator_synth STATIC test/synthetic_run.cc)
target_include_directories(pivot_estimator_synth PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/test>)
target_link_libraries(pivot_estimator_synth PUBLIC pivot_estimator_core pivot_pivot_geometry)
pivot_strict(pivot_estimator_synth)

pivot_test(pivot_estimator_unit_test
  SOURCES test/sample_adapter_test.cc test/pipeline_test.cc
  LIBS pivot_estimator_core pivot_estimator_synth
  LABELS unit TIMEOUT 120)

add_executable(bench_pivot_estimator bench/bench_pivot_estimator.cc)
target_link_libraries(bench_pivot_estimator PRIVATE pivot_estimator_core pivot_estimator_synth benchmark::benchmark)
pivot_strict(bench_pivot_estimator)

# Offline: the pipeline on one recorded run (MCAP), scored against its recorded truth
# (tools/estimator_offline.cc; not a test, not part of the mesh).
add_executable(estimator_offline tools/estimator_offline.cc)
target_link_libraries(estimator_offline PRIVATE pivot_estimator_idl pivot_mcap CLI11::CLI11)
pivot_strict(estimator_offline)
