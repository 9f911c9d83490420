# pivot_operator: the operator gateway's DDS-free core (goal validation, the goal state machine,
# plan slicing, the closed-loop executive) and the operator_gateway process (issue 7).
add_library(pivot_operator STATIC
  src/goal_validation.cc
  src/goal_tracker.cc
  src/plan_cycle.cc
  src/executive.cc)
target_include_directories(pivot_operator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pivot_operator PUBLIC pivot_pivot_geometry pivot_control pivot_control_phase Eigen3::Eigen)
pivot_strict(pivot_operator)

# DDS adapters (ControlStatus / PlanResult / GoalState <-> the core's structs), shared by the
# process, the `pivot move` command and the tests.
add_library(pivot_operator_idl STATIC src/idl_adapters.cc src/operator_profiles.cc)
target_include_directories(pivot_operator_idl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pivot_operator_idl PUBLIC pivot_operator pivot_idl pivot_mesh)
target_compile_definitions(pivot_operator_idl PRIVATE
  PIVOT_OPERATOR_PROFILE_DEFAULT="${CMAKE_CURRENT_SOURCE_DIR}/profiles/operator_api.xml")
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

# libFuzzer target over the same decode + validate path. The project compiles with GCC, so when
# clang++ is installed the target is built by clang directly from the sources (not part of
# `all`; build it by name: cmake --build <dir> --target operator_goal_fuzzer; run
# <dir>/bin/operator_goal_fuzzer -max_total_time=60).
find_program(PIVOT_CLANGXX NAMES clang++ clang++-16 clang++-15 clang++-14)
if(PIVOT_CLANGXX)
  set(_gen ${CMAKE_BINARY_DIR}/idl/gen)
  set(_fuzz_sources
    ${CMAKE_CURRENT_SOURCE_DIR}/test/goal_fuzzer.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/idl_adapters.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/goal_validation.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/goal_tracker.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/plan_cycle.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/src/executive.cc
    ${CMAKE_SOURCE_DIR}/services/pivot_geometry/src/box_geometry.cc
    ${CMAKE_SOURCE_DIR}/services/pivot_geometry/src/pivot_motion.cc
    ${CMAKE_SOURCE_DIR}/services/pivot_geometry/src/pivot_planner.cc
    ${_gen}/pivot_idl/operator_api.cxx
    ${_gen}/pivot_idl/control.cxx)
  get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  set(_fuzz_out ${CMAKE_BINARY_DIR}/bin/operator_goal_fuzzer)
  add_custom_command(OUTPUT ${_fuzz_out}
    COMMAND ${PIVOT_CLANGXX} -std=c++17 -O1 -g -fsanitize=fuzzer,address -w
            -I${CMAKE_CURRENT_SOURCE_DIR}/include -I${CMAKE_SOURCE_DIR}/services/pivot_geometry/include
            -I${_eigen_inc} -I${_gen} ${_fuzz_sources} -lfastcdr -o ${_fuzz_out}
    DEPENDS ${_fuzz_sources} pivot_idl
    COMMENT "clang++ libFuzzer target operator_goal_fuzzer"
    VERBATIM)
  add_custom_target(operator_goal_fuzzer DEPENDS ${_fuzz_out})
endif()

# Benchmark (not a CTest test): build/bin/bench_operator_gateway
add_executable(bench_operator_gateway bench/bench_operator_gateway.cc)
target_link_libraries(bench_operator_gateway PRIVATE pivot_operator_idl pivot_mesh pivot_test_support benchmark::benchmark)
pivot_strict(bench_operator_gateway)
