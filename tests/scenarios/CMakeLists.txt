# Whole scenes through `pivot scenario` (issue "The pivoting control loop service").
pivot_test(scenario_test SOURCES scenario_test.cc LIBS pivot_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess TIMEOUT 900)
add_dependencies(scenario_test pivot hrp2_gateway pivot_control_service)
if(TARGET operator_gateway)
  add_dependencies(scenario_test operator_gateway)
endif()
set_tests_properties(scenario_test PROPERTIES RUN_SERIAL TRUE)
if(TARGET pivot_estimator)
  add_dependencies(scenario_test pivot_estimator)
endif()

# Goal scenes (operator gateway + `pivot move`), a few minutes each: their own executable so
# that the paper scene's test stays short.
pivot_test(goal_scenario_test SOURCES goal_scenario_test.cc LIBS pivot_test_support nlohmann_json::nlohmann_json
  LABELS multiprocess TIMEOUT 1500)
add_dependencies(goal_scenario_test pivot hrp2_gateway pivot_control_service)
set_tests_properties(goal_scenario_test PROPERTIES RUN_SERIAL TRUE)
foreach(dep operator_gateway pivot_estimator)
  if(TARGET ${dep})
    add_dependencies(goal_scenario_test ${dep})
  endif()
endforeach()
