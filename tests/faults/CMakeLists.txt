# Fault tests of the deployed mesh (issue 8, "Faults"): real processes on DDS domain 73 (the
# free domain of 70-79, tests/README.md), one case at a time (RESOURCE_LOCK), label `faults`.
add_executable(faults_test faults_test.cc faults_support.cc)
target_link_libraries(faults_test PRIVATE pivot_test_support pivot_operator_idl pivot_mesh pivot_idl
  GTest::gtest GTest::gtest_main Threads::Threads)
pivot_strict(faults_test)
add_dependencies(faults_test operator_gateway hrp2_gateway hold_commander pivot_control_service pivot)
if(TARGET pivot_estimator)
  add_dependencies(faults_test pivot_estimator)
endif()
foreach(case RobotGatewayKilledMidGoalAbortsNamingTheRobot
             RobotGatewayKilledRealtimeControllerHoldsWithinThreePeriods
             EStopHoldsWithinOnePeriodAbortsAndResumesOnlyWhenReleased
             EStopResumeIsAnInterpolatedRecovery
             GarbageOnTheWireDoesNotCrashOrWedgeTheGateways
             OperatorDisconnectMidGoalTheGoalGoesOn
             ObjectEstimatesAreTakenAtTheirStepOnlyWhenPlausible
             EstimatorKilledUnderLaunchIsRestartedAndTheGoalSucceeds
             PacketLossTwentyPercentShortGoalSucceeds)
  # (PacketLossTwentyPercentTheFirstCycleCompletes, the quick part of the last one, is for by hand.)
  add_test(NAME faults_${case} COMMAND faults_test --gtest_color=no --gtest_filter=Faults.${case})
  # The whole lossy goal takes 85-110 s alone, up to a few minutes beside other tests.
  set(_timeout 180)
  if(case STREQUAL "PacketLossTwentyPercentShortGoalSucceeds")
    set(_timeout 600)
  endif()
  set_tests_properties(faults_${case} PROPERTIES TIMEOUT ${_timeout} LABELS "faults;multiprocess"
    RESOURCE_LOCK pivot_dds_domain_73
    ENVIRONMENT "PIVOT_SOURCE_DIR=${CMAKE_SOURCE_DIR};PIVOT_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
endforeach()
