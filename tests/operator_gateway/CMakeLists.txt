# operator_gateway across processes (domains 60-69, tests/README.md): hrp2_gateway (lockstep),
# pivot_control, pivot_estimator and operator_gateway, driven over the public API topics.
# One CTest entry per case (each well under a minute or two of wall time). Whole goals driven
# from here are DISABLED_ cases of the same executable (the must-show goals run as scenes in
# tests/scenarios), run by hand:
#   build-*/bin/operator_gateway_process_test --gtest_also_run_disabled_tests \
#       --gtest_filter='OperatorGatewayProcessSucceeds.*'   (PIVOT_BIN_DIR, PIVOT_SOURCE_DIR set)
add_executable(operator_gateway_process_test operator_gateway_process_test.cc)
target_link_libraries(operator_gateway_process_test PRIVATE pivot_test_support pivot_operator_idl pivot_mesh pivot_idl
  GTest::gtest GTest::gtest_main Threads::Threads)
pivot_strict(operator_gateway_process_test)
add_dependencies(operator_gateway_process_test operator_gateway hrp2_gateway pivot_control_service pivot)
if(TARGET pivot_estimator)
  add_dependencies(operator_gateway_process_test pivot_estimator)
endif()
foreach(case BadGoalsAreRejectedAndNothingMoves RelativeGoalOnAFreshMeshUsesTheGatewaysBoxPose
             CancelMidGoalHoldsTheRobotStanding SecondGoalPreemptsTheFirst)
  add_test(NAME operator_gateway_process_${case}
           COMMAND operator_gateway_process_test --gtest_color=no --gtest_filter=OperatorGatewayProcess.${case})
  set_tests_properties(operator_gateway_process_${case} PROPERTIES TIMEOUT 180 LABELS multiprocess
    ENVIRONMENT "PIVOT_SOURCE_DIR=${CMAKE_SOURCE_DIR};PIVOT_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
endforeach()
