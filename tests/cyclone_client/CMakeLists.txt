# Vendor-neutral operator client (issue 7): Eclipse Cyclone DDS programs that know only the
# project's IDL and topic names, talking to the Fast DDS mesh over the wire. The types are
# compiled by Cyclone's own idlc from idl/*.idl at build time into this build folder.
find_package(CycloneDDS QUIET CONFIG)
# idlc_generate() needs the idlc program (Debian: cyclonedds-tools) and fails the configure
# without it, so look first.
find_program(PIVOT_CYCLONE_IDLC idlc)
if(NOT CycloneDDS_FOUND OR NOT TARGET CycloneDDS::ddsc OR NOT COMMAND idlc_generate
   OR NOT PIVOT_CYCLONE_IDLC)
  message(STATUS "tests/cyclone_client: Cyclone DDS (cyclonedds-dev, idlc) not found; the "
                 "vendor-neutral client and its tests are skipped")
  return()
endif()

# final: the extensibility fastddsgen 2.x gives every type (plain XCDR1 on the wire).
# NO_TYPE_INFO: match by type name only, as the Fast DDS side (no type objects) does; this
# keeps Cyclone's XTypes TypeInformation out of discovery, where Fast DDS 2.9 has no use for it.
idlc_generate(TARGET cyclone_pivot_types_gen
  FILES ${PROJECT_SOURCE_DIR}/idl/operator_api.idl ${PROJECT_SOURCE_DIR}/idl/control.idl
        ${PROJECT_SOURCE_DIR}/idl/health.idl
  DEFAULT_EXTENSIBILITY final
  NO_TYPE_INFO)

# The generated C is compiled here, once, and not held to the project's -Werror (it is not
# project code); the programs see its headers only.
add_library(cyclone_pivot_types STATIC src/cyclone_common.c)
target_link_libraries(cyclone_pivot_types PRIVATE cyclone_pivot_types_gen)
target_link_libraries(cyclone_pivot_types PUBLIC CycloneDDS::ddsc)
target_include_directories(cyclone_pivot_types PUBLIC ${CMAKE_CURRENT_BINARY_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/src)
add_dependencies(cyclone_pivot_types cyclone_pivot_types_gen_generate)

add_executable(cyclone_move_client src/cyclone_move_client.c)
target_link_libraries(cyclone_move_client PRIVATE cyclone_pivot_types)
pivot_strict(cyclone_move_client)

add_executable(cyclone_mesh_probe src/cyclone_mesh_probe.c)
target_link_libraries(cyclone_mesh_probe PRIVATE cyclone_pivot_types)
pivot_strict(cyclone_mesh_probe)

# Benchmark (not a CTest test): Cyclone goal written -> gateway's answer taken, across vendors.
if(TARGET operator_gateway)
  add_executable(bench_cyclone_goal_answer bench/bench_cyclone_goal_answer.cc)
  target_link_libraries(bench_cyclone_goal_answer PRIVATE cyclone_pivot_types pivot_launch
    benchmark::benchmark)
  pivot_strict(bench_cyclone_goal_answer)
  add_dependencies(bench_cyclone_goal_answer operator_gateway)
endif()

# Wire interop with the project's own processes, both directions, without the operator
# gateway: Cyclone reads heartbeats and control status, sends plans, reads plan results;
# `pivot echo` (Fast DDS) decodes the MoveBoxGoals Cyclone writes.
pivot_test(cyclone_mesh_interop_test SOURCES test/cyclone_mesh_interop_test.cc test/mesh_fixture.cc
  LIBS pivot_test_support pivot_launch LABELS multiprocess TIMEOUT 180)
target_include_directories(cyclone_mesh_interop_test PRIVATE test)
add_dependencies(cyclone_mesh_interop_test cyclone_mesh_probe cyclone_move_client hrp2_gateway
  pivot_control_service pivot)
set_tests_properties(cyclone_mesh_interop_test PROPERTIES RUN_SERIAL TRUE)

# The operator API end to end (issue 7's last must-show): goals from Cyclone to the gateway.
if(TARGET operator_gateway)
  pivot_test(cyclone_operator_test SOURCES test/cyclone_operator_test.cc test/mesh_fixture.cc
    LIBS pivot_test_support pivot_launch pivot_mesh pivot_idl LABELS multiprocess TIMEOUT 900)
  target_include_directories(cyclone_operator_test PRIVATE test)
  add_dependencies(cyclone_operator_test cyclone_move_client hrp2_gateway pivot_control_service
    operator_gateway)
  if(TARGET pivot_estimator)
    add_dependencies(cyclone_operator_test pivot_estimator)
  endif()
  set_tests_properties(cyclone_operator_test PROPERTIES RUN_SERIAL TRUE)
else()
  message(STATUS "tests/cyclone_client: no operator_gateway target yet; cyclone_operator_test "
                 "is left out (cyclone_mesh_interop_test still runs)")
endif()
