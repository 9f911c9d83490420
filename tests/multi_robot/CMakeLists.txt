# Two simulated robots on one domain (issue 8, "Several robots"): DDS domain 56.
pivot_test(multi_robot_test SOURCES multi_robot_test.cc
  LIBS pivot_test_support pivot_mcap pivot_idl_codec pivot_mesh pivot_idl nlohmann_json::nlohmann_json
  LABELS multiprocess TIMEOUT 1500)
add_dependencies(multi_robot_test pivot hrp2_gateway pivot_control_service operator_gateway)
if(TARGET pivot_estimator)
  add_dependencies(multi_robot_test pivot_estimator)
endif()
# Two whole meshes at once load both cores: alone, so that no other test's timing suffers.
set_tests_properties(multi_robot_test PROPERTIES RUN_SERIAL TRUE)
