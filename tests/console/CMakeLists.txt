# operator_console across processes (domains 70-72, and 89 for the page's goal that completes): clients this project did not write, the npm
# package @foxglove/ws-protocol (node) and Debian's chromium driven by playwright-core. Needs node,
# npm and chromium (deploy/install_deps.sh); npm packages come from package-lock.json (npm ci).
# One CTest entry per case, each with its own mesh.
if(NOT TARGET operator_console)
  return()  # gateway/console not built (no Boost): nothing to test
endif()
add_executable(console_process_test console_process_test.cc)
target_link_libraries(console_process_test PRIVATE pivot_test_support pivot_mesh pivot_idl
  nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main Threads::Threads)
pivot_strict(console_process_test)
add_dependencies(console_process_test operator_console hrp2_gateway pivot_control_service)
if(TARGET operator_gateway)
  add_dependencies(console_process_test operator_gateway)
  target_compile_definitions(console_process_test PRIVATE PIVOT_HAVE_OPERATOR_GATEWAY=1)
endif()
foreach(case FoxgloveClientListsDecodesAndPublishesAGoal
             BadInputThroughTheSocketIsAnsweredAndTheServerKeepsRunning
             PageInChromiumShowsTheBoxSendsAGoalAndCancels)
  add_test(NAME console_process_${case}
           COMMAND console_process_test --gtest_color=no --gtest_filter=ConsoleProcess.${case})
  set_tests_properties(console_process_${case} PROPERTIES TIMEOUT 240 LABELS "multiprocess;interop"
    ENVIRONMENT "PIVOT_SOURCE_DIR=${CMAKE_SOURCE_DIR};PIVOT_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
endforeach()
# The page's goal runs two pivot cycles to the end (a few minutes of a loaded machine).
add_test(NAME console_process_PageGoalEnteredInChromiumCompletes
         COMMAND console_process_test --gtest_color=no --gtest_filter=ConsoleProcess.PageGoalEnteredInChromiumCompletes)
set_tests_properties(console_process_PageGoalEnteredInChromiumCompletes PROPERTIES TIMEOUT 900
  LABELS "multiprocess;interop" RUN_SERIAL TRUE
  ENVIRONMENT "PIVOT_SOURCE_DIR=${CMAKE_SOURCE_DIR};PIVOT_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
