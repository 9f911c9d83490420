# pivot_operator: the operator gateway's DDS-free core (goal validation, the goal state machine,
# plan slicing, the closed-loop executive) and the operator_gateway process (issue 7).
add_library(pivot_operator STATIC
  src/goal_validation.cc
  src/goal_tracker.cc
  src/plan_cycle.cc
  src/executive.cc)
target_include_directories(pivot_operator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pivot_operator PUBLIC pivot_pivot_geometry Eigen3::Eigen)
pivot_strict(pivot_operator)

# DDS adapters (ControlStatus / PlanResult / GoalState <-> the core's structs), shared by the
# process, the `pivot move` command and the tests.
add_library(pivot_operator_idl STATIC src/idl_adapters.cc)
target_include_directories(pivot_operator_idl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pivot_operator_idl PUBLIC pivot_operator pivot_idl)
pivot_strict(pivot_operator_idl)

add_executable(operator_gateway src/operator_gateway_main.cc)
target_link_libraries(operator_gateway PRIVATE pivot_operator_idl pivot_mesh CLI11::CLI11 spdlog::spdlog)
pivot_strict(operator_gateway)

pivot_test(operator_gateway_core_test
  SOURCES test/goal_validation_test.cc test/goal_tracker_test.cc test/plan_cycle_test.cc
          test/executive_test.cc
  LIBS pivot_operator
  LABELS unit TIMEOUT 60)
# Fuzz-style test: 100k seeded random CDR byte strings decoded as MoveBoxGoal and validated.
pivot_test(operator_gateway_fuzz_test
  SOURCES test/goal_fuzz_test.cc
  LIBS pivot_operator_idl
  LABELS unit TIMEOUT 120)

# libFuzzer target over the same decode + validate path, when the compiler is clang.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(operator_goal_fuzzer test/goal_fuzzer.cc)
  target_compile_options(operator_goal_fuzzer PRIVATE -fsanitize=fuzzer,address)
  target_link_options(operator_goal_fuzzer PRIVATE -fsanitize=fuzzer,address)
  target_link_libraries(operator_goal_fuzzer PRIVATE pivot_operator_idl)
  pivot_strict(operator_goal_fuzzer)
endif()

# Benchmark (not a CTest test): build/bin/bench_operator_gateway
add_executable(bench_operator_gateway bench/bench_operator_gateway.cc)
target_link_libraries(bench_operator_gateway PRIVATE pivot_operator_idl pivot_mesh pivot_test_support benchmark::benchmark)
pivot_strict(bench_operator_gateway)
