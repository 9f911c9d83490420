# pivot_scenario: scenario files (DESIGN §7), the run summary computed from a recording, and the
# check of a scenario's expectations. Plain C++: no DDS entities (the generated types only decode
# recorded payloads).
add_library(pivot_scenario STATIC
  src/scenario.cc
  src/summary.cc
  src/expectations.cc
  src/plan_message.cc)
target_include_directories(pivot_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pivot_scenario
  PUBLIC pivot_pivot_geometry pivot_idl nlohmann_json::nlohmann_json
  PRIVATE pivot_mcap pivot_robot_model pivot_control yaml-cpp Eigen3::Eigen)
pivot_strict(pivot_scenario)

pivot_test(scenario_parse_test SOURCES test/parse_test.cc test/plan_message_test.cc
  LIBS pivot_scenario LABELS scenario TIMEOUT 60)
pivot_test(scenario_summary_test SOURCES test/summary_test.cc
  LIBS pivot_scenario pivot_idl pivot_mcap pivot_robot_model pivot_control Eigen3::Eigen
  LABELS scenario TIMEOUT 60)

# Tool: score an existing recording against a scenario file (no processes started).
add_executable(scenario_summary tools/scenario_summary.cc)
target_link_libraries(scenario_summary PRIVATE pivot_scenario CLI11::CLI11)
pivot_strict(scenario_summary)

# Benchmark (not a CTest test): build/bin/bench_scenario_summary
add_executable(bench_scenario_summary bench/bench_scenario_summary.cc)
target_link_libraries(bench_scenario_summary PRIVATE pivot_scenario pivot_idl pivot_mcap
  pivot_robot_model Eigen3::Eigen benchmark::benchmark)
pivot_strict(bench_scenario_summary)
